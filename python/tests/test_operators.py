"""The exported operators, coordinates and energy weights."""

from __future__ import annotations

import gc
import pathlib

import numpy as np
import scipy.sparse

import sph_op
from conftest import small_tmz


def test_shapes_follow_the_field_vectors():
    sim = sph_op.Simulation(small_tmz())
    assert sim.e_components == ["Ez"]
    assert sim.h_components == ["Hx", "Hy"]
    ne, nh = sim.e.size, sim.h.size
    assert ne == 41 * 41
    assert isinstance(sim.c_eh, scipy.sparse.csr_matrix)
    assert sim.c_eh.shape == (ne, nh)
    assert sim.c_he.shape == (nh, ne)
    assert sim.e_coords.shape == (ne, 2)
    assert sim.h_coords.shape == (nh, 2)
    assert sim.m_e.shape == (ne,) and sim.m_h.shape == (nh,)
    offset, length = sim.block("Hy")
    assert np.array_equal(sim.coords("Hy"), sim.h_coords[offset:offset + length])
    # Ez sits on the nodes of the 0.1 m lattice.
    assert np.allclose(sim.coords("Ez")[:, 0].min(), 0.0)
    assert np.allclose(sim.coords("Ez")[:, 0].max(), 4.0)


def test_unknown_component_is_an_error():
    sim = sph_op.Simulation(small_tmz())
    try:
        sim.coords("Hz")
    except sph_op.SphOpError as e:
        assert "`Hz` is not a component of this scene (it carries Ez, Hx, Hy)" in str(e)
    else:
        raise AssertionError("coords('Hz') of a TMz scene must fail")


def test_skew_adjointness_to_round_off(pulse_1d_path: pathlib.Path):
    """M_E C_EH = −(M_H C_HE)ᵀ: the discrete curl pair is skew-adjoint in the energy
    inner product (what makes leapfrog conserve the discrete energy)."""
    for sim in (sph_op.Simulation(small_tmz()), sph_op.Simulation(pulse_1d_path)):
        left = scipy.sparse.diags(sim.m_e) @ sim.c_eh
        right = (scipy.sparse.diags(sim.m_h) @ sim.c_he).T
        defect = abs(left + right).max()
        scale = abs(left).max()
        assert scale > 0
        assert defect <= 4 * np.finfo(float).eps * scale, (defect, scale)


def test_matrices_share_the_library_memory_read_only():
    sim = sph_op.Simulation(small_tmz())
    a, b = sim.c_eh, sim.c_eh
    assert a is b
    indptr, indices, data, shape = sim._native.operator_arrays("eh")
    assert np.shares_memory(a.data, data)
    assert np.shares_memory(a.indices, indices)
    assert a.indices.dtype == np.int32
    assert not a.data.flags.writeable
    h = np.random.default_rng(1).standard_normal(sim.h.size)
    before = a @ h
    # The matrix keeps the native object (and so the operators) alive.
    del sim, b, indptr, indices, data
    gc.collect()
    assert np.array_equal(a @ h, before)
