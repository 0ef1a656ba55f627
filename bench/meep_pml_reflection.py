#!/usr/bin/python3
"""Reflection of MEEP's PML for a TMz line current, at normal incidence and at 60°.

What it measures: R = max_t |Ez_small(t) − Ez_ref(t)| / max_t |Ez_ref(t)| (also in dB,
20 log10 R) at a probe 2 λ from a Gaussian-pulse line current, where "small" has a PML
wall 0.5 λ behind the probe and "ref" has every boundary so far away that nothing
returns to the probe within the time window; PML thickness 5, 10 and 20 cells at 20
points per wavelength at the centre frequency (MEEP's default PML profile, R(0) = 1e-15
design value, quadratic grading).

How to run (MEEP 1.25 from Debian 12, system interpreter /usr/bin/python3; the MPI build
`python3-meep-mpi-default` or the serial `python3-meep`):

    apt-get install -y python3-meep-mpi-default openmpi-bin python3-mpi4py python3-scipy
    /usr/bin/python3 bench/meep_pml_reflection.py
    mpirun --allow-run-as-root -np 2 /usr/bin/python3 bench/meep_pml_reflection.py

Writes results/meep_pml_reflection.json next to this script and prints a table.

Geometry (MEEP units, λ = 1 at f0 = 1, c = 1; source Ez point source at the origin,
GaussianSource(f0, fwidth 0.5 f0), resolution 20). The near wall is the +x wall of the
"small" cell; its other three walls are W = 13 λ away, like all walls of the reference
cell, so that within the window t ≤ T (T = 24: source off at t = 20, plus the 3 λ
reflected path) only the near wall can reflect onto the probe (every other reflected
path is ≥ 2W > T). The difference small − ref is therefore that wall's reflection alone.

    normal: PML inner face at x = 2.5; probe (2, 0): 2 λ from the source, 0.5 λ from
            the wall, reflected ray at normal incidence.
    60°:    PML inner face at x = 0.65; probe (0.15, 2.0): 2.006 λ from the source,
            0.5 λ from the wall; the image-source ray meets the wall at
            atan(2.0 / (0.65 + 0.5)) = 60.1°.

All coordinates are multiples of the grid step and the cell corners lie on grid points,
so both cells have the same grid and Ez is read with get_field_point at an Ez grid
point (exact). Check: before the reflection can arrive (t < reflected path length − 1)
the two traces should agree to round-off ("pre_arrival_rel_diff").
"""
import json
import math
import os
import platform
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RES = 20
F0 = 1.0
FWIDTH = 0.5
W = 13.0
T_END = 24.0
CASES = {
    "normal": {"wall_x": 2.5, "probe": (2.0, 0.0)},
    "60deg": {"wall_x": 0.65, "probe": (0.15, 2.0)},
}
PML_CELLS = (5, 10, 20)
REF_PML_CELLS = 20


def run(mp, x_lo, x_hi, y_half, pml_cells, probe):
    dpml = pml_cells / RES
    sx = (x_hi - x_lo) + 2 * dpml
    sy = 2 * y_half + 2 * dpml
    centre = mp.Vector3(0.5 * (x_lo + x_hi), 0)
    for v in (x_lo - dpml, x_hi + dpml, y_half + dpml):
        if abs(v * RES - round(v * RES)) > 1e-9:
            raise SystemExit("cell edges must lie on grid points")
    sim = mp.Simulation(
        cell_size=mp.Vector3(sx, sy, 0),
        geometry_center=centre,
        resolution=RES,
        sources=[mp.Source(mp.GaussianSource(frequency=F0, fwidth=FWIDTH), component=mp.Ez, center=mp.Vector3())],
        boundary_layers=[mp.PML(dpml)],
        dimensions=2,
    )
    pv = mp.Vector3(*probe)
    ts, vs = [], []

    def rec(s):
        ts.append(s.meep_time())
        vs.append(s.get_field_point(mp.Ez, pv).real)

    t0 = time.perf_counter()
    sim.init_sim()
    t_init = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.run(rec, until=T_END)
    t_step = time.perf_counter() - t0
    dt = sim.fields.dt
    sim.reset_meep()
    return np.array(ts), np.array(vs), {"init_s": t_init, "step_s": t_step, "cells": [round(sx * RES), round(sy * RES)],
                                         "dt": dt}


def main():
    import meep as mp

    mp.verbosity(0)
    master = mp.am_master()
    out_path = os.path.join(HERE, "results", "meep_pml_reflection.json")
    results = []
    t_all = time.perf_counter()
    for name, c in CASES.items():
        probe = c["probe"]
        wall = c["wall_x"]
        t_ref, e_ref, tim_ref = run(mp, -W, W, W, REF_PML_CELLS, probe)
        # Reflected path via the image source at x = 2·wall.
        path = math.hypot(2 * wall - probe[0], probe[1])
        direct = math.hypot(*probe)
        for n in PML_CELLS:
            t_s, e_s, tim = run(mp, -W, wall, W, n, probe)
            if len(t_s) != len(t_ref) or np.max(np.abs(t_s - t_ref)) > 1e-9:
                raise SystemExit("time samples differ between the runs")
            diff = np.abs(e_s - e_ref)
            scale = np.max(np.abs(e_ref))
            r = float(np.max(diff) / scale)
            pre = t_ref < path - 1.0
            row = {
                "case": name, "pml_cells": n, "pml_thickness_lambda": n / RES, "wall_x": wall, "probe": list(probe),
                "probe_distance": direct, "reflected_path": path,
                "incidence_deg": math.degrees(math.atan2(probe[1], 2 * wall - probe[0])),
                "reflection": r, "reflection_db": 20 * math.log10(r) if r > 0 else None,
                "t_of_max_diff": float(t_ref[int(np.argmax(diff))]),
                "pre_arrival_rel_diff": float(np.max(diff[pre]) / scale) if pre.any() else None,
                "small": tim, "ref": tim_ref,
            }
            results.append(row)
            if master:
                print(f"{name:7s} PML {n:2d} cells  R = {r:.3e} ({row['reflection_db']:.1f} dB)"
                      f"  max at t={row['t_of_max_diff']:.2f} (reflected path {path:.2f})"
                      f"  pre-arrival {row['pre_arrival_rel_diff']:.1e}  small step {tim['step_s']:.1f}s", flush=True)
    if not master:
        return
    out = {
        "meta": {
            "meep_version": mp.__version__, "mpi_processes": mp.count_processors(),
            "python_version": platform.python_version(), "resolution": RES, "f0": F0, "fwidth": FWIDTH,
            "source": "Ez point source (line current) at the origin, GaussianSource",
            "far_walls": W, "t_end": T_END, "ref_pml_cells": REF_PML_CELLS,
            "pml": "mp.PML(thickness) defaults: R_asymptotic 1e-15, quadratic profile",
            "measure": "max_t |Ez_small - Ez_ref| / max_t |Ez_ref| at the probe, t <= t_end",
        },
        "runs": results,
        "script_s": time.perf_counter() - t_all,
    }
    os.makedirs(os.path.dirname(out_path), exist_ok=True)
    with open(out_path, "w") as fh:
        json.dump(out, fh, indent=1)
    print()
    print(f"MEEP {mp.__version__}, {mp.count_processors()} MPI process(es), resolution {RES} (20 ppw at f0)")
    print(f"{'case':7s} {'PML cells':>9s} {'R':>10s} {'dB':>7s}")
    for row in results:
        print(f"{row['case']:7s} {row['pml_cells']:9d} {row['reflection']:10.3e} {row['reflection_db']:7.1f}")
    print(f"wrote {os.path.relpath(out_path, HERE)} (relative to bench/)")


if __name__ == "__main__":
    sys.exit(main())
