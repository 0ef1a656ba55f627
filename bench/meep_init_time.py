#!/usr/bin/python3
"""Time MEEP's set-up (`sim.init_sim()`) of a 2-D TMz N x N cell, the peer of `sph-op build`.

Run with the system interpreter (Debian's python3-meep is built for it), on one process or
on MPI ranks:

    /usr/bin/python3 bench/meep_init_time.py --n 1000 --repeat 3
    mpirun --allow-run-as-root -np 2 /usr/bin/python3 bench/meep_init_time.py --n 1000 --repeat 3

The cell is the one bench/meep_tmz.py steps: N x N pixels at `--resolution` pixels per
unit, vacuum, no PML, one Ez GaussianSource at the centre (20 pixels per wavelength).
Each repetition builds a fresh `mp.Simulation` and times `sim.init_sim()` with
time.perf_counter (structure, chunking, field allocation and source set-up: what MEEP
does before its first step); the Simulation object's construction itself (Python only,
no allocation) is timed separately as `construct_s`. With MPI the ranks are
synchronised by a barrier before each timing and the time reported is the slowest
rank's. Output (rank 0): one JSON line with the median and all repetitions.
"""
import argparse
import json
import os
import statistics
import time


def main():
    ap = argparse.ArgumentParser(description="Time MEEP's init_sim() on an N x N TMz cell.")
    ap.add_argument("--n", type=int, required=True, help="pixels per side")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions (default 3)")
    ap.add_argument("--resolution", type=float, default=10.0, help="pixels per MEEP unit (default 10)")
    args = ap.parse_args()

    import atexit

    import meep as mp

    atexit.unregister(mp.report_elapsed_time)
    mp.verbosity(0)
    res = args.resolution
    size = args.n / res
    fcen = res / 20.0
    inits, constructs = [], []
    for _ in range(args.repeat):
        mp.all_wait()
        t0 = time.perf_counter()
        src = mp.Source(mp.GaussianSource(frequency=fcen, fwidth=fcen), component=mp.Ez, center=mp.Vector3())
        sim = mp.Simulation(
            cell_size=mp.Vector3(size, size, 0),
            resolution=res,
            sources=[src],
            boundary_layers=[],
            dimensions=2,
        )
        mp.all_wait()
        t1 = time.perf_counter()
        sim.init_sim()
        mp.all_wait()
        t2 = time.perf_counter()
        constructs.append(mp.max_to_all(t1 - t0))
        inits.append(mp.max_to_all(t2 - t1))
        sim.reset_meep()
        del sim
    if mp.am_master():
        out = {
            "n": args.n,
            "ranks": mp.count_processors(),
            "repeat": args.repeat,
            "init_median_s": statistics.median(inits),
            "init_all_s": inits,
            "construct_median_s": statistics.median(constructs),
            "meep_version": mp.__version__,
            "load_avg_1min": os.getloadavg()[0],
        }
        print(json.dumps(out))


if __name__ == "__main__":
    main()
