"""Stepping: bitwise agreement with a scipy leapfrog, callbacks, fields, probes and
summaries."""

from __future__ import annotations

import json
import os
import pathlib
import signal
import threading

import numpy as np
import pytest

import sph_op
from conftest import small_tmz

STEPS = 120


def scipy_leapfrog(c_eh, c_he, e, h, steps):
    """E ← E + C_EH·H, then H ← H + C_HE·E, as the library's stepper orders a
    source-free, lossless step (src/stepper/state.rs)."""
    for _ in range(steps):
        e = e + c_eh @ h
        h = h + c_he @ e
    return e, h


def test_scipy_leapfrog_matches_step_bitwise_1d(pulse_1d_path: pathlib.Path):
    sim = sph_op.Simulation(pulse_1d_path)
    e0, h0 = sim.e, sim.h
    assert np.abs(e0).max() > 0.5  # the scene's initial pulse is there
    e, h = scipy_leapfrog(sim.c_eh, sim.c_he, e0, h0, STEPS)
    sim.step(STEPS)
    assert sim.step_count == STEPS
    assert np.array_equal(sim.e, e)
    assert np.array_equal(sim.h, h)


@pytest.mark.parametrize("storage", ["auto", "csr", "stencil"])
def test_scipy_leapfrog_matches_step_bitwise_2d(storage: str):
    sim = sph_op.Simulation(small_tmz(operator_values=storage))
    x = sim.e_coords
    pulse = np.exp(-((x[:, 0] - 2.0) ** 2 + (x[:, 1] - 2.1) ** 2) / 0.3**2)
    sim.set_e(pulse)
    e, h = scipy_leapfrog(sim.c_eh, sim.c_he, sim.e, sim.h, STEPS)
    sim.step(STEPS)
    assert np.abs(sim.h).max() > 1e-4
    assert np.array_equal(sim.e, e)
    assert np.array_equal(sim.h, h)


def test_callback_every_k_steps():
    sim = sph_op.Simulation(small_tmz())
    seen = []
    sim.step(10, callback=lambda s: seen.append(s.step_count), every=3)
    assert seen == [3, 6, 9]
    assert sim.step_count == 10
    seen.clear()
    sim.step(4, callback=lambda s: seen.append(s.step_count))
    assert seen == [11, 12, 13, 14]


def test_a_callback_exception_stops_stepping():
    sim = sph_op.Simulation(small_tmz())

    def stop_at_second(s):
        if s.step_count == 4:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        sim.step(100, callback=stop_at_second, every=2)
    assert sim.step_count == 4


def test_run_until_reaches_the_time():
    sim = sph_op.Simulation(small_tmz())
    seen = []
    sim.run_until(10.5 * sim.dt, callback=lambda s: seen.append(s.time), every=5)
    assert sim.step_count == 11
    assert sim.time >= 10.5 * sim.dt
    assert seen == [5 * sim.dt, 10 * sim.dt]
    sim.run_until(3 * sim.dt)
    assert sim.step_count == 11


def test_set_e_checks_the_shape():
    sim = sph_op.Simulation(small_tmz())
    with pytest.raises(ValueError, match=r"set_e: expected a 1-D array of length 1681 "
                                         r"\(the E vector: Ez\), got shape \[1680\]"):
        sim.set_e(np.zeros(1680))
    with pytest.raises(ValueError, match="set_h: expected a 1-D array of length"):
        sim.set_h(np.zeros((2, sim.h.size // 2)))
    sim.set_h(np.arange(sim.h.size))
    assert np.array_equal(sim.h, np.arange(sim.h.size, dtype=float))


def test_probes_are_sampled_every_step(pulse_1d_path: pathlib.Path):
    scene = small_tmz()
    scene["probe"] = [{"component": "Ez", "position": [2.0, 2.0], "name": "centre"},
                      {"component": "Hy", "position": [2.5, 2.0]}]
    sim = sph_op.Simulation(scene)
    x = sim.e_coords
    sim.set_e(np.exp(-((x[:, 0] - 2.0) ** 2 + (x[:, 1] - 2.0) ** 2) / 0.3**2))
    sim.step(7)
    probes = sim.probes()
    assert list(probes) == ["centre", "Hy@[2.5, 2.0]"]
    t, v = probes["centre"]
    assert np.allclose(t, (np.arange(1, 8) - 0.5) * sim.dt)
    centre = np.argmin(np.hypot(x[:, 0] - 2.0, x[:, 1] - 2.0))
    assert v[-1] == sim.e[centre]
    t, v = probes["Hy@[2.5, 2.0]"]
    assert np.allclose(t, np.arange(1, 8) * sim.dt)
    assert np.abs(v).max() > 0


def test_non_finite_fields_raise_the_library_message(pulse_1d_path: pathlib.Path):
    text = pulse_1d_path.read_text().replace("courant = 0.9",
                                             "courant = 1.5\nallow_unstable = true")
    sim = sph_op.Simulation(text)
    with pytest.raises(sph_op.SphOpError, match=r"^fields became non-finite at step \d+"):
        sim.step(100_000)
    assert sim.step_count < 100_000


SUMMARY_KEYS = {"status", "steps", "dt", "dt_max", "courant", "particles", "unknowns",
                "nnz", "kernel", "b_over_dx", "layout", "polarization",
                "consistency_grad1", "wall_s", "build_s", "step_s", "energy_drift",
                "error", "error_component", "probe_phase", "output_dir", "files",
                "snapshots", "last_snapshot"}


def test_summaries(pulse_1d_path: pathlib.Path, tmp_path: pathlib.Path):
    steps = 80
    sim = sph_op.Simulation(pulse_1d_path)
    sim.step(steps)
    state = sim.summary()
    assert state["scene"] == "validation_1d_pulse"
    assert state["steps"] == steps
    assert state["time"] == sim.time == steps * sim.dt
    assert state["polarization"] == "1d"
    assert state["error"]["rel_l2"] > 0

    # The library's full run of the same steps (`sph-op step --steps 80`): the same
    # scene, operators and fields, so the same error against the exact pulse.
    out = tmp_path / "run"
    summary = sph_op.run(pulse_1d_path, out, steps=steps)
    assert SUMMARY_KEYS <= set(summary)
    assert summary["status"] == "completed"
    for key in set(state) - {"time"}:
        assert summary[key] == state[key], key
    assert summary["output_dir"] == str(out)
    assert json.loads((out / "summary.json").read_text()) == summary
    # Like `sph-op step`, the run leaves its pictures (a 1-D line plot per component);
    # plots=False is `--no-plots`.
    pictures = sorted(p.name for p in (out / "plots").glob("*.png"))
    assert pictures == ["Ex.png", "Hy.png"], pictures
    assert all((out / "plots" / p).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pictures)
    quiet = tmp_path / "quiet"
    sph_op.run(pulse_1d_path, quiet, steps=steps, plots=False)
    assert not list(quiet.glob("plots/*.png"))


def _interrupt_soon(seconds: float = 0.3) -> threading.Timer:
    """SIGINT to this process after `seconds` (Python turns it into KeyboardInterrupt
    in the main thread)."""
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_interrupts_stepping():
    sim = sph_op.Simulation(small_tmz())
    timer = _interrupt_soon()
    with pytest.raises(KeyboardInterrupt):
        sim.step(10**9)
    timer.join()
    assert 0 < sim.step_count < 10**9
    # The state stays usable at a step boundary.
    before = sim.step_count
    sim.step(2)
    assert sim.step_count == before + 2


def test_ctrl_c_stops_a_full_run_with_a_failed_summary(tmp_path: pathlib.Path):
    sim = sph_op.Simulation(small_tmz())
    timer = _interrupt_soon()
    with pytest.raises(KeyboardInterrupt):
        sim.run(tmp_path / "run", steps=10**9)
    timer.join()
    failed = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert failed["status"] == "failed"
    assert failed["reason"].startswith("interrupted by a signal after step ")
    assert failed["last_good_step"] == sim.step_count
    # The interrupt is cleared: the next run completes.
    assert sim.run(steps=3)["status"] == "completed"
