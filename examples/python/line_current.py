"""A 2-D TMz line current from Python: load a committed scene, add probes, step it with
a callback, read the probes, and compare with the exact Green's function.

    pip install ./python
    python3 examples/python/line_current.py [--plot traces.png]

The scene is data/scenes/validation_2d_line_current_tmz.toml (Ricker line current at
the centre of [0, 20 m]², 20 particles per wavelength, 30 ns). The comparison with the
exact solution is the library's own (the scene's `[reference] kind = "line_current"`):
the relative L2 error of Ez at the final time over the particles at r ≥ 1 m, and the
phase error of each probe against the exact field at its position.
"""

from __future__ import annotations

import argparse
import pathlib
import tomllib

import numpy as np

import sph_op

C0 = 299_792_458.0
SCENE = (pathlib.Path(__file__).resolve().parents[2]
         / "data" / "scenes" / "validation_2d_line_current_tmz.toml")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", type=pathlib.Path, help="PNG of the probe traces "
                        "(needs matplotlib)")
    args = parser.parse_args()

    scene = tomllib.loads(SCENE.read_text())
    centre = scene["source"][0]["position"]
    radii = [2.0, 4.0]
    scene["probe"] = [{"component": "Ez", "name": f"Ez at r = {r} m",
                       "position": [centre[0] + r, centre[1]]} for r in radii]

    sim = sph_op.Simulation(scene)
    print(f"{sim.name}: {', '.join(sim.components)}, {sim.e.size + sim.h.size} unknowns, "
          f"nnz {sim.c_eh.nnz + sim.c_he.nnz}, dt = {sim.dt:.4e} s "
          f"({sim.dt / sim.dt_max:.2f} dt_max), {sim.scene_steps} steps")

    def report(s: sph_op.Simulation) -> None:
        ez = s.field("Ez")
        print(f"  step {s.step_count:4d}  t = {s.time * 1e9:6.2f} ns  "
              f"max |Ez| = {np.abs(ez).max():.4e}")

    sim.step(sim.scene_steps, callback=report, every=25)

    state = sim.summary()
    err = state["error"]
    print(f"Ez against the exact Green's function at t = {state['time'] * 1e9:.2f} ns "
          f"(r >= 1 m): rel L2 {err['rel_l2']:.4e}, max abs {err['max_abs']:.4e}")

    probes = sim.probes()
    peaks = []
    for name, (t, v) in probes.items():
        k = int(np.argmax(np.abs(v)))
        peaks.append(t[k])
        print(f"  probe {name}: {t.size} samples, peak {v[k]:+.4e} at {t[k] * 1e9:.2f} ns")
    speed = (radii[1] - radii[0]) / (peaks[1] - peaks[0])
    print(f"  peak-to-peak speed between the probes: {speed / C0:.4f} c0 "
          f"(an estimate to one time step: dt / (peak gap) = "
          f"{sim.dt / (peaks[1] - peaks[0]):.3f})")

    # The library's full run on the same scene: the probes' phase errors against the
    # exact field at their positions (what `sph-op step --json` reports).
    summary = sph_op.run(scene)
    for p in summary["probe_phase"]:
        print(f"  phase error of {p['probe']}: {p['shift_s'] * 1e12:+.2f} ps "
              f"= {p['periods']:+.5f} periods")

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 3.5))
        for name, (t, v) in probes.items():
            ax.plot(t * 1e9, v, label=name)
        ax.set_xlabel("t (ns)")
        ax.set_ylabel("Ez (V/m)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
