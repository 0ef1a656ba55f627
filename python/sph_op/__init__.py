"""Python interface of sph-op, a meshless (SPH) time-domain solver for Maxwell's curl
equations built on precomputed sparse operators.

A thin layer over the Rust library (the compiled module ``sph_op._native``): scenes
are parsed and validated, operators assembled, fields stepped and runs summarised by
the same code as the ``sph-op`` command-line tool. This module adds the Python side:
scene dicts, ``scipy.sparse`` matrices, callbacks and decoded summaries.

Example::

    import sph_op
    sim = sph_op.Simulation("data/scenes/validation_1d_pulse.toml")
    sim.run_until(50e-9, callback=lambda s: print(s.time, s.e.max()), every=100)
    print(sim.summary()["error"])

Errors from the library (a mistyped scene key, a missing file, a non-finite field)
raise :class:`SphOpError`, a subclass of :class:`ValueError`, whose message is the
line ``sph-op`` prints after ``error: ``.
"""

from __future__ import annotations

import json
import os
import warnings
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import scipy.sparse

try:
    from . import _native
except ImportError as e:  # the source folder python/sph_op on sys.path, not the wheel
    raise ImportError(
        f"sph_op: the compiled module sph_op._native is missing next to {__file__} "
        "(install the package with `pip install ./python` and import it from outside "
        "the python/ folder)"
    ) from e
from ._native import DEFAULT_SCENE, SphOpError

__all__ = ["Simulation", "SphOpError", "run", "DEFAULT_SCENE"]

SceneLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]
Callback = Callable[["Simulation"], Any]


def _native_simulation(scene: SceneLike) -> _native.Simulation:
    """The prepared native run of ``scene`` (see :class:`Simulation` for the forms)."""
    if isinstance(scene, os.PathLike):
        return _native.Simulation.from_file(os.fspath(scene))
    if isinstance(scene, Mapping):
        try:
            text = json.dumps(scene, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise SphOpError(f"scene dict: {e}") from None
        return _native.Simulation.from_toml(_native.toml_from_json(text), "<scene dict>")
    if isinstance(scene, str):
        if "\n" in scene or "=" in scene:
            return _native.Simulation.from_toml(scene, "<TOML string>")
        return _native.Simulation.from_file(scene)
    raise TypeError(
        "scene must be a path (str or os.PathLike), TOML text (str) or a dict, "
        f"not {type(scene).__name__}"
    )


def _count(value: int, name: str, minimum: int) -> int:
    """``value`` as an int ≥ ``minimum``, or a ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, not {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be at least {minimum}, got {value}")
    return int(value)


class Simulation:
    """A scene ready to step: particles, operators, sources and probes.

    ``scene`` is one of

    - a path (``os.PathLike``, or a ``str`` without ``=`` and newlines) to a scene
      TOML file, read as ``sph-op step SCENE`` reads it (relative file names inside
      resolve against the file's folder);
    - TOML text (a ``str`` with ``=`` or a newline);
    - a dict of the same keys (nested dicts for tables, lists of dicts for ``[[source]]``
      and ``[[probe]]``), converted to TOML text by the library (JSON → TOML) and then
      parsed like a file, so every error names the TOML key path.

    Relative file names in TOML text or a dict resolve against the current directory.
    The assembly runs without the GIL. Scene warnings (``sph-op step``'s
    ``warning:`` lines) are issued with :func:`warnings.warn`.

    State after ``n`` steps: ``E`` at time (n − ½)·dt, ``H`` at n·dt (leapfrog).
    """

    def __init__(self, scene: SceneLike) -> None:
        self._init(_native_simulation(scene))

    def _init(self, native: _native.Simulation) -> None:
        self._native = native
        self._operators: Dict[str, scipy.sparse.csr_matrix] = {}
        for w in native.warnings:
            warnings.warn(w, stacklevel=3)

    @classmethod
    def default(cls) -> "Simulation":
        """The embedded default scene of ``sph-op step`` (a 2-D TMz scene of 481 601
        unknowns: the assembly takes seconds)."""
        sim = cls.__new__(cls)
        sim._init(_native.Simulation.default_scene())
        return sim

    # -- scene and time ---------------------------------------------------------

    @property
    def name(self) -> str:
        """Scene name."""
        return self._native.name

    @property
    def dt(self) -> float:
        """Time step (s)."""
        return self._native.dt

    @property
    def dt_max(self) -> float:
        """Largest stable time step of the assembled operators (s)."""
        return self._native.dt_max

    @property
    def step_count(self) -> int:
        """Steps taken so far."""
        return self._native.step_count

    @property
    def scene_steps(self) -> int:
        """Steps the scene asks for (``time.steps``, or ``time.duration / dt``)."""
        return self._native.scene_steps

    @property
    def time(self) -> float:
        """Time of H, n·dt (s); E is at :attr:`time_e` = (n − ½)·dt."""
        return self._native.time_h

    @property
    def time_e(self) -> float:
        """Time of E, (n − ½)·dt (s)."""
        return self._native.time_e

    @property
    def e_components(self) -> List[str]:
        """E component names in the order of the E vector (e.g. ``["Ez"]``)."""
        return self._native.e_components

    @property
    def h_components(self) -> List[str]:
        """H component names in the order of the H vector (e.g. ``["Hx", "Hy"]``)."""
        return self._native.h_components

    @property
    def components(self) -> List[str]:
        """All component names, E then H."""
        return self.e_components + self.h_components

    def block(self, component: str) -> Tuple[int, int]:
        """``(offset, length)`` of ``component`` in its field vector (E or H)."""
        blocks = self._native.blocks()
        if component not in blocks:
            raise SphOpError(
                f"component: `{component}` is not a component of this scene "
                f"(it carries {', '.join(blocks)})"
            )
        return blocks[component]

    # -- operators and geometry -------------------------------------------------

    def _operator(self, which: str) -> scipy.sparse.csr_matrix:
        if which not in self._operators:
            indptr, indices, data, shape = self._native.operator_arrays(which)
            # Zero-copy reinterpretation as the signed types scipy uses; scipy then
            # keeps `indices` and `data` as they are and copies `indptr` if it picks
            # a narrower index type (int32 whenever nnz < 2**31).
            fits32 = data.size < 2**31 and max(shape) < 2**31
            m = scipy.sparse.csr_matrix(
                (data, indices.view(np.int32) if fits32 else indices.astype(np.int64),
                 indptr.view(np.int64)),
                shape=shape,
                copy=False,
            )
            # Writing through the shared arrays would change the operators the
            # library steps with.
            for a in (m.data, m.indices, m.indptr):
                if any(np.may_share_memory(a, b) for b in (data, indices, indptr)):
                    a.flags.writeable = False
            self._operators[which] = m
        return self._operators[which]

    @property
    def c_eh(self) -> scipy.sparse.csr_matrix:
        """C_EH, the update operator from H to E with dt folded in:
        ``E^{n+½} = E^{n−½} + C_EH · H^n`` (before sources, PML and losses).

        A read-only ``csr_matrix`` whose ``data`` (float64) and ``indices`` (int32,
        reinterpreted from the library's uint32) share the library's memory; only
        ``indptr`` is copied (to int32 for scipy; int64 and ``indices`` copied instead
        when nnz ≥ 2**31). Use ``.copy()`` for a writable matrix.
        """
        return self._operator("eh")

    @property
    def c_he(self) -> scipy.sparse.csr_matrix:
        """C_HE, the update operator from E to H with dt folded in:
        ``H^{n+1} = H^n + C_HE · E^{n+½}``; memory as for :attr:`c_eh`."""
        return self._operator("he")

    def coords(self, component: str) -> np.ndarray:
        """Particle coordinates ``(len, dim)`` of ``component`` (a copy, m)."""
        return self._native.coords(component)

    @property
    def e_coords(self) -> np.ndarray:
        """Coordinates ``(len(E), dim)`` of every E entry, in E-vector order (a copy)."""
        return self._native.field_coords(True)

    @property
    def h_coords(self) -> np.ndarray:
        """Coordinates ``(len(H), dim)`` of every H entry, in H-vector order (a copy)."""
        return self._native.field_coords(False)

    @property
    def m_e(self) -> np.ndarray:
        """Energy weights ε V of the E entries (a copy): with :attr:`m_h`,
        ``M_E C_EH = −(M_H C_HE)ᵀ`` (skew-adjointness) and the discrete energy is
        ``½ (Hⁿ·M_H Hⁿ + E^{n−½}·M_E E^{n+½})``."""
        return self._native.energy_weights()[0]

    @property
    def m_h(self) -> np.ndarray:
        """Energy weights μ V of the H entries (a copy)."""
        return self._native.energy_weights()[1]

    # -- fields -----------------------------------------------------------------

    @property
    def e(self) -> np.ndarray:
        """A copy of the E vector ``E^{n−½}`` (components in :attr:`e_components`
        order)."""
        return self._native.e()

    @property
    def h(self) -> np.ndarray:
        """A copy of the H vector ``Hⁿ``."""
        return self._native.h()

    def field(self, component: str) -> np.ndarray:
        """A copy of one component's values (in its particles' order)."""
        offset, length = self.block(component)
        whole = self.e if component in self.e_components else self.h
        return whole[offset : offset + length]

    def set_e(self, values: Any) -> None:
        """Overwrites E (converted to float64); ValueError unless its shape is
        ``(len(E),)``."""
        self._native.set_e(np.ascontiguousarray(values, dtype=np.float64))

    def set_h(self, values: Any) -> None:
        """Overwrites H (converted to float64); ValueError unless its shape is
        ``(len(H),)``."""
        self._native.set_h(np.ascontiguousarray(values, dtype=np.float64))

    # -- stepping ---------------------------------------------------------------

    def step(self, n: int = 1, callback: Optional[Callback] = None, every: int = 1) -> None:
        """Takes ``n`` leapfrog steps (the library's stepper, sources included).

        With ``callback``, ``callback(self)`` runs after every ``every``-th step of
        this call (``n // every`` calls); an exception it raises stops the stepping
        and propagates, with the steps taken so far kept. The steps between
        callbacks run without the GIL; Ctrl-C raises ``KeyboardInterrupt`` within
        about 50 ms. Probes are sampled at the scene's ``output.probe_every``.
        """
        n = _count(n, "n", 0)
        every = _count(every, "every", 1)
        if callback is None:
            self._native.step(n)
            return
        done = 0
        while done < n:
            k = min(every, n - done)
            self._native.step(k)
            done += k
            if k == every:
                callback(self)

    def run_until(self, t: float, callback: Optional[Callback] = None, every: int = 1) -> None:
        """Steps until H reaches time ``t`` (s): to the smallest step count n with
        n·dt ≥ t; callbacks as in :meth:`step`. Nothing happens if already there."""
        self.step(self._native.steps_until(float(t)), callback=callback, every=every)

    # -- observers --------------------------------------------------------------

    def probes(self) -> Dict[str, Tuple[np.ndarray, np.ndarray]]:
        """``{name: (times, values)}`` of the scene's probes, sampled by :meth:`step`
        (copies; E probes at (n − ½)·dt, H probes at n·dt)."""
        return self._native.probes()

    def summary(self) -> Dict[str, Any]:
        """The present state as a dict: the keys of the run summary that describe the
        scene, operators and fields (``scene, steps, time, dt, dt_max, courant,
        particles, unknowns, nnz, kernel, b_over_dx, layout, polarization,
        consistency_grad1, error, error_component``; ``error`` is
        ``{rel_l2, max_abs}`` against the scene's exact reference, or None).
        :meth:`run` gives the full summary of ``sph-op step``."""
        return json.loads(self._native.state_json())

    def run(
        self,
        out_dir: Optional[Union[str, "os.PathLike[str]"]] = None,
        steps: Optional[int] = None,
        plots: bool = True,
    ) -> Dict[str, Any]:
        """The library's full run from the present state, as ``sph-op step`` does it:
        ``steps`` more steps (default: the scene's count), probes, energy, snapshots
        and ``summary.json`` written to ``out_dir`` if given; returns the summary
        dict (the keys of ``sph-op step --json``). Ctrl-C stops the run at the next
        step, leaves a failed ``summary.json`` and raises ``KeyboardInterrupt``.
        Probes sampled here go to ``probes.csv``, not to :meth:`probes`. With an
        ``out_dir``, ``plots`` leaves the pictures ``sph-op step`` leaves
        (``plots/*.png``); ``plots=False`` is ``--no-plots``."""
        if steps is not None:
            steps = _count(steps, "steps", 1)
        path = None if out_dir is None else os.fspath(out_dir)
        return json.loads(self._native.run(path, steps, bool(plots)))

    def __repr__(self) -> str:
        return (
            f"<sph_op.Simulation {self.name!r}: {', '.join(self.components)}, "
            f"step {self.step_count}, t = {self.time:.6e} s>"
        )


def run(
    scene: SceneLike,
    out_dir: Optional[Union[str, "os.PathLike[str]"]] = None,
    steps: Optional[int] = None,
    plots: bool = True,
) -> Dict[str, Any]:
    """Runs ``scene`` like ``sph-op step SCENE --out OUT_DIR [--steps N] [--no-plots]``
    and returns its summary dict (``out_dir=None``: nothing written)."""
    return Simulation(scene).run(out_dir, steps, plots)
