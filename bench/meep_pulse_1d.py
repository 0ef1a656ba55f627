#!/usr/bin/python3
"""MEEP's error on sph-op's 1-D validation problem: a travelling Gaussian pulse.

Interpreter: /usr/bin/python3 (Debian's python3-meep, meep 1.25.0, with python3-numpy).

    /usr/bin/python3 bench/meep_pulse_1d.py --ppw 31.4159 --courant 0.9
    /usr/bin/python3 bench/meep_pulse_1d.py --ppw 20 --check-staggering

Problem (data/scenes/validation_1d_pulse.toml, in MEEP units: length unit 1 m, c = 1,
eps = mu = 1, eta = 1): Ex(z, t) = exp(-((z - z0 - t)/w)^2), Hy = Ex/eta (a right-going
wave), w = 1, z0 = 15 on a line of length 60, run for t = 30. "Particles per wavelength"
is pi*w/dx, as in sph-op's sweep (the wavelength at which the pulse spectrum
exp(-k^2 w^2/4) has fallen to 1/e); dx = pi*w/ppw and the line has round(60/dx) cells,
as sph-op's lattice, plus one if that is odd (MEEP puts Ex on integer coordinates of a
cell centred at 0, which are whole pixels from the edge only for an even count). No PML: MEEP's default metallic ends, which the pulse never
reaches (it stays more than 10 w inside).

MEEP conventions used, checked by this script (`--check-staggering`): in 1-D MEEP puts
Ex on the integer grid points z = i dx and Hy on the half-integer points (checked with
initialize_field(z^2) read back by get_field_point, exact only at a component's own
points); one fields.step() advances H from t - dt/2 to t + dt/2 with E(t), then E to
t + dt, so after K steps E is at K dt = sim.meep_time() and H at (K - 1/2) dt. The
initial state is therefore Ex(z, 0) and Hy(z, -dt/2). initialize_field(Ex) does not
set D, from which MEEP recomputes E each step, so D is initialised too (eps = 1). `--check-staggering` runs both
H-time conventions and prints the amplitude of the spurious left-going pulse each
leaves behind (the right convention gives the smaller one by orders of magnitude).

Output: one JSON line with rel_l2 = ||Ex_meep - Ex_exact|| / ||Ex_exact|| over every Ex
grid point at the final time, and wall_s, the time of the fields.step() loop.
"""
import argparse
import atexit
import json
import math
import platform
import sys
import time

import numpy as np


def run(ppw, courant, h_time_sign=-1.0, length=60.0, z0=15.0, w=1.0, duration=30.0):
    import meep as mp

    atexit.unregister(mp.report_elapsed_time)
    mp.verbosity(0)
    dx = math.pi * w / ppw
    cells = int(round(length / dx))
    # MEEP works here in units of dx (resolution 1, the cell `cells` pixels long), so
    # that the cell is an exact number of pixels: with resolution 1/dx MEEP rounds a
    # cell of cells*dx that is a hair off an integer number of pixels, which moved the
    # grid against the initial condition by a fraction of a pixel at some ppw.
    # MEEP centres the cell at 0 and puts Ex on integer coordinates: only with an even
    # number of pixels do those sit at whole pixels from the left edge (sph-op's E
    # nodes i dx). An odd count gets one more pixel (the pulse never reaches the ends).
    cells += cells % 2
    size = float(cells)
    sim = mp.Simulation(
        cell_size=mp.Vector3(0, 0, size),
        resolution=1,
        dimensions=1,
        boundary_layers=[],
        Courant=courant,
    )
    sim.init_sim()
    dt = sim.fields.dt * dx  # back to metres (c = 1)
    lo = -size / 2  # MEEP's cell is centred at 0; sph-op's line starts at 0.

    def g(zp, t):
        # zp in pixels (MEEP coordinates), t in metres of light travel.
        return math.exp(-(((zp - lo) * dx - z0 - t) / w) ** 2)

    # initialize_field(Ex) leaves D = 0, and E is recomputed from D in the first step:
    # D is set as well (eps = 1). For H MEEP 1.25 sets the B array too (with mu = 1 H
    # and B share storage); checked, and B set explicitly if they differ.
    ex0 = lambda p: g(p.z, 0.0)
    hy0 = lambda p: g(p.z, h_time_sign * 0.5 * dt)
    sim.initialize_field(mp.Ex, ex0)
    sim.initialize_field(mp.Dx, ex0)
    sim.initialize_field(mp.Hy, hy0)
    probe = mp.Vector3(0, 0, lo + z0 / dx + 0.5)
    if abs(sim.get_field_point(mp.By, probe) - sim.get_field_point(mp.Hy, probe)) > 1e-12:
        sim.initialize_field(mp.By, hy0)
    steps = int(round(duration / dt))
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.fields.step()
    wall = time.perf_counter() - t0
    t_final = sim.meep_time() * dx
    zs = lo + np.arange(cells + 1)
    ex = np.array([sim.get_field_point(mp.Ex, mp.Vector3(0, 0, z)).real for z in zs])
    exact = np.array([g(z, t_final) for z in zs])
    rel_l2 = float(np.linalg.norm(ex - exact) / np.linalg.norm(exact))
    # A left-going pulse would sit near z0 - t.
    left = np.abs((zs - lo) * dx - (z0 - t_final)) < 3 * w
    left_amp = float(np.max(np.abs(ex[left]))) if left.any() else 0.0
    return {
        "ppw": ppw,
        "rel_l2": rel_l2,
        "wall_s": wall,
        "steps": steps,
        "dt": dt,
        "dx": dx,
        "courant": courant,
        "cells": cells,
        "t_final": t_final,
        "left_going_amplitude": left_amp,
        "meep_version": mp.__version__,
        "python": sys.executable,
        "python_version": platform.python_version(),
    }


def main():
    ap = argparse.ArgumentParser(description="MEEP error on the 1-D Gaussian pulse.")
    ap.add_argument("--ppw", type=float, required=True, help="pi*w/dx")
    ap.add_argument("--courant", type=float, default=0.9, help="MEEP Courant number c dt/dx (1-D limit 1)")
    ap.add_argument("--check-staggering", action="store_true", help="compare the two H-time conventions")
    args = ap.parse_args()
    if args.check_staggering:
        # Pulse from the middle for 10 m: a spurious left-going pulse stays inside.
        a = run(args.ppw, args.courant, -1.0, z0=30.0, duration=10.0)
        b = run(args.ppw, args.courant, +1.0, z0=30.0, duration=10.0)
        print(json.dumps({
            "h_at_minus_half_dt": {"rel_l2": a["rel_l2"], "left_going_amplitude": a["left_going_amplitude"]},
            "h_at_plus_half_dt": {"rel_l2": b["rel_l2"], "left_going_amplitude": b["left_going_amplitude"]},
        }))
        return
    print(json.dumps(run(args.ppw, args.courant)))


if __name__ == "__main__":
    main()
