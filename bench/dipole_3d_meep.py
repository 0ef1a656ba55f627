#!/usr/bin/python3
"""MEEP 3-D on sph-op's dipole problem: error against the exact Hertzian dipole, and time.

Interpreter: /usr/bin/python3 (Debian's python3-meep 1.25, MPI build). One process or
MPI ranks:

    nice -n 15 /usr/bin/python3 bench/dipole_3d_meep.py --ppw 10 20
    nice -n 15 mpirun --allow-run-as-root -np 2 /usr/bin/python3 bench/dipole_3d_meep.py --ppw 10 20 40

Problem (SI; sph-op's 3-D scene poses the same): vacuum cube [0, 10 m]³, an electric
current element along z at the centre, Ricker current moment I(t) = A (1 − 2a²) e^{−a²},
a = π f (t − t0), f = 149 896 229 Hz (λ = 2 m), A = 1 A·m, t0 = a_c/(π f) with a_c ≈ 5.87
the root of (2a² + 4a³) e^{−a²} = 1e-12 (sph-op's default Ricker delay). E (all three
components) is compared at T = 20 ns with the exact dipole field of
bench/hertzian_dipole.py (the formulas of src/reference/hertzian_dipole.rs) at every
interior Yee point of each E component with r ≥ λ/2 = 1 m from the source:

    rel_l2_e = ‖E_meep − E_exact‖₂ / ‖E_exact‖₂   (equal weights: the grid is uniform).

MEEP units: length unit 1 m, so c = ε0 = μ0 = 1, the time unit is (1 m)/c0 and f = 0.5;
resolution = ppw/2 pixels per m (dx = 2/ppw m), MEEP's default Courant 0.5 (dt = dx/2).
No PML: MEEP's default metallic cell edge. The front of the wavelet travels c·T = 6 m by
T, past the walls 5 m away, but only its leading tail: at the wall's nearest point the
retarded time is T − 5 m/c0 = 3.3 ns, 9.1 ns before the peak of I (a = −4.3, |I| ≈ 3e-7 A,
|İ|/(π f) ≈ 3e-6 A), so what the walls can reflect by T is of order 1e-6 of the field.
The script prints the largest exact |E| on the Yee points next to the walls relative to
the largest exact |E| compared ("wall_rel"; 6.7e-6 at 10 ppw).

Source and sign: `mp.Source(mp.CustomSource(src_func=I), component=mp.Ez, center=...)`,
a zero-size source. In 3-D MEEP puts Ez at (i dx, j dx, (k + ½) dx) from the cell centre
(x, y on the integer grid, z half a cell off), so the centre itself is no Ez point and a
source there would be split over the two Ez points at z = ±dx/2. The source is placed on
the Ez point (0, 0, +dx/2), i.e. at (5, 5, 5 + dx/2) m in the domain's coordinates, and
the exact field uses that x0. MEEP steps dD/dt = ∇×H − J, and a point source at a grid
point gives J = amplitude · I(t) / dx³ on that one point: the script checks it on a small
cell ("point_source_norm": −Ez·dx³/(dt·I) after one step with I = 1, expected 1.0;
"point_source_leak": the same at the Ez point z = −dx/2, expected 0), so J = I δ(x − x0) ẑ
with the sign of the exact solution (a flipped sign would give rel_l2_e ≈ 2;
"scale_fit" is the least-squares factor between MEEP and exact, ≈ 1).

Time: E is at integer steps (t = K dt after K steps, `sim.meep_time()`); the run takes the
K = round(T/dt) steps nearest T and compares at t = K dt ("t_final_ns", within dt/2 of T).

E at MEEP's Yee points: `sim.get_array` returns every component interpolated to the pixel
centres ((i + ½) dx in all three axes), which are the Yee points of a component along
its own axis but the average of two Yee points along each of the other two. The script
undoes that average: along a transverse axis the N pixel values A_i = (E_i + E_{i+1})/2
of the N + 1 Yee points with E_0 = E_N = 0 (tangential E on the metal walls) are solved
for the N − 1 interior values by least squares (an exact, full-rank, overdetermined
system; "inversion_residual" is its relative residual). Spot check: the recovered values
at 64 random Yee points against `sim.get_field_point` there (exact at a Yee point, but
60 µs a call, too slow for every point), "spot_check_rel" relative to max |E|.

Timing: wall time (time.perf_counter; barrier before, slowest rank) of `sim.init_sim()`
and of the K calls of `sim.fields.step()` separately; mcell_steps_per_s = cells · K /
step_seconds / 1e6 (cells = (10 · resolution)³ Yee cells). Each step includes MEEP's
call of the Python source function.

Output: rank 0 prints one JSON line per --ppw with the keys ppw, ranks, cells,
init_seconds, step_seconds, steps, mcell_steps_per_s, rel_l2_e (and details), and
writes the rows to --out (CSV; rows with the same ppw and ranks are replaced, others
kept).
"""
import argparse
import csv
import json
import math
import os
import resource
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hertzian_dipole import Ricker, dipole_fields  # noqa: E402

C0 = 299_792_458.0
FREQUENCY_HZ = 149_896_229.0
CSV_KEYS = ["ppw", "ranks", "cells", "init_seconds", "step_seconds", "steps", "mcell_steps_per_s", "rel_l2_e"]


def point_source_check(mp, res):
    """(norm, leak) of a zero-size Ez source at (0, 0, dx/2) after one step with I = 1 on
    a 10-pixel cell: norm = −Ez(x0) dx³/(dt I) (1.0: J = I/dx³ on that point, entering
    dD/dt = ∇×H − J), leak = the same at the Ez point (0, 0, −dx/2) (0: nothing spread)."""
    dx = 1.0 / res
    size = 10 * dx
    sim = mp.Simulation(
        cell_size=mp.Vector3(size, size, size),
        resolution=res,
        boundary_layers=[],
        sources=[mp.Source(mp.CustomSource(src_func=lambda t: 1.0), component=mp.Ez, center=mp.Vector3(0, 0, dx / 2))],
    )
    sim.init_sim()
    sim.fields.step()
    scale = -(dx**3) / sim.fields.dt
    norm = sim.get_field_point(mp.Ez, mp.Vector3(0, 0, dx / 2)).real * scale
    leak = sim.get_field_point(mp.Ez, mp.Vector3(0, 0, -dx / 2)).real * scale
    sim.reset_meep()
    return norm, leak


def transverse_unaverage(n):
    """Least-squares inverse P ((n − 1) × n) of the pixel average A_i = (E_i + E_{i+1})/2
    over n + 1 Yee points with E_0 = E_n = 0, acting on the n − 1 interior values."""
    s = np.zeros((n, n - 1))
    for i in range(n):
        if i >= 1:
            s[i, i - 1] = 0.5
        if i <= n - 2:
            s[i, i] = 0.5
    return np.linalg.pinv(s), s


def yee_values(pixel, axis, n):
    """E of the component along `axis` at its interior Yee points from its pixel-centre
    array (n, n, n): the average undone along the two other axes. Returns the array
    (shape n along `axis`, n − 1 along the others) and the relative residual."""
    p, s = transverse_unaverage(n)
    out = pixel
    for other in range(3):
        if other != axis:
            out = np.moveaxis(np.tensordot(p, out, axes=([1], [other])), 0, other)
    back = out
    for other in range(3):
        if other != axis:
            back = np.moveaxis(np.tensordot(s, back, axes=([1], [other])), 0, other)
    scale = np.linalg.norm(pixel)
    resid = float(np.linalg.norm(back - pixel) / scale) if scale > 0 else 0.0
    return out, resid


def yee_coordinates(axis, n, dx, half):
    """Coordinates (MEEP, origin at the cell centre) of the interior Yee points of the E
    component along `axis`: (k + ½) dx − half along it, k dx − half (k = 1..n−1) across."""
    axes = []
    for d in range(3):
        if d == axis:
            axes.append((np.arange(n) + 0.5) * dx - half)
        else:
            axes.append(np.arange(1, n) * dx - half)
    return axes


def run_one(mp, ppw, args):
    res = ppw / 2.0  # pixels per m; λ = 2 m
    dx = 1.0 / res
    size = args.size
    n = int(round(size * res))
    if abs(n - size * res) > 1e-9 or n % 2:
        raise SystemExit(f"--ppw {ppw}: size * ppw / 2 must be an even integer (got {size * res})")
    f = FREQUENCY_HZ / C0  # 0.5 per MEEP time unit
    src = Ricker(frequency=f, amplitude=1.0)
    x0 = np.array([0.0, 0.0, dx / 2])  # the Ez Yee point next to the centre
    norm, leak = point_source_check(mp, res)

    source = mp.Source(
        mp.CustomSource(src_func=lambda t: complex(float(src.pd(t))), end_time=src.t_end),
        component=mp.Ez,
        center=mp.Vector3(*x0),
        amplitude=1.0,
    )
    sim = mp.Simulation(
        cell_size=mp.Vector3(size, size, size),
        resolution=res,
        boundary_layers=[],
        sources=[source],
        Courant=args.courant,
    )
    mp.all_wait()
    t_init = time.perf_counter()
    sim.init_sim()
    mp.all_wait()
    init_s = mp.max_to_all(time.perf_counter() - t_init)
    dt = sim.fields.dt
    t_target = args.time_ns * 1e-9 * C0
    steps = int(round(t_target / dt))
    mp.all_wait()
    t_step = time.perf_counter()
    for _ in range(steps):
        sim.fields.step()
    mp.all_wait()
    step_s = mp.max_to_all(time.perf_counter() - t_step)
    t_final = sim.meep_time()

    vol = mp.Volume(center=mp.Vector3(), size=mp.Vector3(size, size, size))
    comps = [mp.Ex, mp.Ey, mp.Ez]
    pixel = [np.asarray(sim.get_array(component=c, vol=vol)) for c in comps]
    # Spot check points (same on every rank: get_field_point is collective).
    rng = np.random.default_rng(12345)
    spots = []
    for _ in range(64):
        axis = int(rng.integers(3))
        idx = [int(rng.integers(n)) if d == axis else int(rng.integers(1, n)) for d in range(3)]
        pos = [(idx[d] + 0.5) * dx - size / 2 if d == axis else idx[d] * dx - size / 2 for d in range(3)]
        spots.append((axis, idx, sim.get_field_point(comps[axis], mp.Vector3(*pos)).real))
    rss = mp.sum_to_all(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
    ranks = mp.count_processors()
    sim.reset_meep()
    if not mp.am_master():
        return None

    half = size / 2
    r_min2 = args.min_radius**2
    err2 = ref2 = cross = 0.0
    points = 0
    max_exact = 0.0
    wall_max = 0.0
    residuals = []
    spot_worst = 0.0
    max_num = 0.0
    for axis in range(3):
        yee, resid = yee_values(pixel[axis], axis, n)
        residuals.append(resid)
        max_num = max(max_num, float(np.abs(yee).max()))
        for a_, idx, val in spots:
            if a_ == axis:
                k = [idx[d] if d == axis else idx[d] - 1 for d in range(3)]
                spot_worst = max(spot_worst, abs(yee[k[0], k[1], k[2]] - val))
        gx, gy, gz = yee_coordinates(axis, n, dx, half)
        for i, xv in enumerate(gx):
            yy, zz = np.meshgrid(gy, gz, indexing="ij")
            pts = np.stack([np.full_like(yy, xv), yy, zz], axis=-1)
            e_exact = dipole_fields(pts, t_final, x0, 2, src, "electric", 1.0, 1.0)[0][..., axis]
            num = yee[i]
            d = pts - x0
            keep = np.sum(d * d, axis=-1) >= r_min2
            ex, nu = e_exact[keep], num[keep]
            err2 += float(np.sum((nu - ex) ** 2))
            ref2 += float(np.sum(ex * ex))
            cross += float(np.sum(nu * ex))
            points += int(keep.sum())
            if ex.size:
                max_exact = max(max_exact, float(np.abs(ex).max()))
            # Yee points next to a wall (first/last interior index across, or first/last
            # along the component's own axis).
            edge = np.zeros_like(keep)
            if i in (0, len(gx) - 1):
                edge[:] = True
            edge[0, :] = edge[-1, :] = True
            edge[:, 0] = edge[:, -1] = True
            wall_max = max(wall_max, float(np.abs(e_exact[edge]).max()))
    rel_l2 = math.sqrt(err2 / ref2)
    cells = n**3
    out = {
        "ppw": ppw,
        "ranks": ranks,
        "cells": cells,
        "init_seconds": init_s,
        "step_seconds": step_s,
        "steps": steps,
        "mcell_steps_per_s": cells * steps / step_s / 1e6,
        "rel_l2_e": rel_l2,
        "scale_fit": cross / ref2,
        "points_compared": points,
        "t_final_ns": t_final / C0 * 1e9,
        "dx_m": dx,
        "dt_ns": dt / C0 * 1e9,
        "courant": args.courant,
        "source_position_m": [5.0 + x0[0], 5.0 + x0[1], 5.0 + x0[2]],
        "point_source_norm": norm,
        "point_source_leak": leak,
        "inversion_residual": max(residuals),
        "spot_check_rel": spot_worst / max_num if max_num > 0 else 0.0,
        "wall_rel": wall_max / max_exact,
        "peak_rss_bytes_sum": int(rss),
        "load_avg_1min": os.getloadavg()[0],
        "meep_version": mp.__version__,
    }
    return out


def write_csv(path, rows):
    """Merge rows into the CSV at `path`: same (ppw, ranks) replaced, others kept."""
    kept = []
    if os.path.exists(path):
        with open(path, newline="") as fh:
            kept = list(csv.DictReader(fh))
    new_keys = {(str(r["ppw"]), str(r["ranks"])) for r in rows}
    kept = [r for r in kept if (r["ppw"], r["ranks"]) not in new_keys]
    merged = kept + [{k: r[k] for k in CSV_KEYS} for r in rows]
    merged.sort(key=lambda r: (int(r["ranks"]), int(r["ppw"])))
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_KEYS)
        w.writeheader()
        w.writerows(merged)


def main():
    ap = argparse.ArgumentParser(description="MEEP 3-D Hertzian dipole: rel. L2 of E against the exact field, timings.")
    ap.add_argument("--ppw", type=int, nargs="+", required=True, help="points per wavelength (λ = 2 m), e.g. 10 20 40")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", "dipole_3d_meep.csv"),
                    help="CSV to merge the rows into (default bench/results/dipole_3d_meep.csv)")
    ap.add_argument("--time-ns", type=float, default=20.0, help="comparison time T (ns, default 20)")
    ap.add_argument("--size", type=float, default=10.0, help="cube side (m, default 10)")
    ap.add_argument("--min-radius", type=float, default=1.0, help="leave out r < this (m, default λ/2 = 1)")
    ap.add_argument("--courant", type=float, default=0.5, help="MEEP Courant number (default 0.5, MEEP's default)")
    args = ap.parse_args()
    for p in args.ppw:
        if p <= 0:
            ap.error(f"--ppw: must be positive, got {p}")

    import atexit

    import meep as mp

    atexit.unregister(mp.report_elapsed_time)
    mp.verbosity(0)
    rows = []
    for ppw in args.ppw:
        out = run_one(mp, ppw, args)
        if out is not None:
            print(json.dumps(out), flush=True)
            rows.append(out)
    if mp.am_master() and rows:
        write_csv(args.out, rows)


if __name__ == "__main__":
    main()
