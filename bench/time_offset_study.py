#!/usr/bin/python3
"""sph-op and MEEP on the same line-current problem, errors against shifted exact times.

Interpreter: /usr/bin/python3 (needs meep).

    target/release/sph-op step bench/scenes/line_current_ppw20.toml -q -o /tmp/sph_lc20
    /usr/bin/python3 bench/time_offset_study.py --ppw 20 --sphop-out /tmp/sph_lc20

sph-op stores E at half steps: after n steps its Ez is at (n − 1/2)·dt. MEEP stores E at
whole steps: after n steps Ez is at n·dt. With the same dx, dt and source the two are the
same Yee scheme sampled half a step apart, so their fields cannot be compared point by
point, but each can be compared with the exact solution at its own time plus an offset
s·dt. If both codes treat the source time and the field time the same way, the two error
curves err(s) coincide (up to the half-step difference in the distance travelled).
Prints one JSON line with both curves.
"""
import argparse
import atexit
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import meep_line_current_error as lc  # noqa: E402

MU0 = 1.25663706212e-6
C0 = 299792458.0


def curve(r_lambda, num, t_nominal, dt, shifts, src):
    """rel L2 of num against the exact Ez (MEEP units) at t_nominal + s·dt."""
    keys, inv = np.unique(np.round(r_lambda * 1e9).astype(np.int64), return_inverse=True)
    rad = keys / 1e9
    out = []
    for s in shifts:
        ex = lc.ez_exact_gl(src, rad, t_nominal + s * dt)[inv]
        out.append(float(np.linalg.norm(num - ex) / np.linalg.norm(ex)))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ppw", type=int, required=True)
    ap.add_argument("--sphop-out", required=True, help="output folder of `sph-op step bench/scenes/line_current_ppwP.toml`")
    args = ap.parse_args()
    p = args.ppw
    steps = 9 * p  # as in bench/scenes/line_current_ppwP.toml
    dt = 0.5 / p  # MEEP units (λ = 1, c = 1), Courant 0.5
    shifts = [-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5]
    src = lc.Ricker()

    # sph-op: SI (λ = 2 m, f = c/2, source at (10 m, 10 m)); Ez_SI = μ0 f · Ez_meep-units.
    f_si = C0 / 2.0
    xy = np.load(os.path.join(args.sphop_out, "coords_Ez.npy"))
    ez = np.load(os.path.join(args.sphop_out, "snapshots", f"Ez_{steps:06d}.npy"))
    r = np.hypot(xy[:, 0] - 10.0, xy[:, 1] - 10.0) / 2.0
    m = r >= 0.5 - 1e-9
    sph = curve(r[m], ez[m] / (MU0 * f_si), (steps - 0.5) * dt, dt, shifts, src)

    import meep as mp

    atexit.unregister(mp.report_elapsed_time)
    mp.verbosity(0)
    sim = mp.Simulation(
        cell_size=mp.Vector3(10, 10, 0),
        resolution=p,
        boundary_layers=[],
        dimensions=2,
        sources=[mp.Source(mp.CustomSource(lambda t: complex(src.value(t))), component=mp.Ez, center=mp.Vector3())],
    )
    sim.init_sim()
    for _ in range(steps):
        sim.fields.step()
    idx = np.arange(-5 * p, 5 * p + 1)
    ezm = np.array([[sim.get_field_point(mp.Ez, mp.Vector3(i / p, j / p)).real for j in idx] for i in idx])
    ii, jj = np.meshgrid(idx, idx, indexing="ij")
    rm = np.hypot(ii, jj) / p
    mm = rm >= 0.5 - 1e-9
    mee = curve(rm[mm], ezm[mm], sim.meep_time(), dt, shifts, src)
    print(json.dumps({
        "ppw": p,
        "shifts_dt": shifts,
        "sph_op_t": (steps - 0.5) * dt,
        "meep_t": sim.meep_time(),
        "sph_op_rel_l2": sph,
        "meep_rel_l2": mee,
        "max_rel_difference": max(abs(a - b) / b for a, b in zip(sph, mee)),
    }))


if __name__ == "__main__":
    main()
