#!/usr/bin/python3
"""End to end on the TMz 1000² grid: sph-op's whole `step` run (scene, assembly,
dt_max, 1000 steps, outputs) against MEEP's whole script (import, structure,
init_sim, 1000 steps) on 1 process and on 2 MPI ranks, as wall time of the process.

    /usr/bin/python3 bench/end_to_end.py --sph-op target/release/sph-op --repeat 3

sph-op runs `sph-op step bench/scenes/tmz_n1000.toml --steps 1000 --no-plots` (with the
active set, the default, and with `--no-active-set`); MEEP runs `bench/meep_tmz.py --n
1000 --steps 1000 --repeat 1 --warmup 0` (its Courant 0.5; the cost per step does not
depend on it). The runs alternate between the codes, repeat by repeat, so that a change
of load hits both; the medians over the repeats are printed as one JSON line, with
every wall time and the load average before each run.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def wall(cmd):
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0, load


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sph-op", required=True, help="the sph-op binary")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--meep-python", default="/usr/bin/python3")
    args = ap.parse_args()
    scene = os.path.join(HERE, "scenes", "tmz_n1000.toml")
    meep = [args.meep_python, os.path.join(HERE, "meep_tmz.py"), "--n", "1000",
            "--steps", str(args.steps), "--repeat", "1", "--warmup", "0"]
    cases = {
        "sph_op_step": None,
        "sph_op_step_no_active_set": ["--no-active-set"],
        "meep_1_process": meep,
        "meep_2_ranks": ["mpirun", "--allow-run-as-root", "-np", "2"] + meep,
    }
    times = {k: [] for k in cases}
    loads = {k: [] for k in cases}
    with tempfile.TemporaryDirectory() as out:
        for _ in range(args.repeat):
            for name, extra in cases.items():
                if name.startswith("sph_op"):
                    cmd = [args.sph_op, "step", scene, "--steps", str(args.steps),
                           "--no-plots", "-o", os.path.join(out, name)] + (extra or [])
                else:
                    cmd = extra
                t, load = wall(cmd)
                times[name].append(t)
                loads[name].append(load)
    med = {k: statistics.median(v) for k, v in times.items()}
    print(json.dumps({
        "steps": args.steps,
        "median_wall_s": med,
        "sph_op_over_meep_2_ranks": med["sph_op_step"] / med["meep_2_ranks"],
        "sph_op_over_meep_1_process": med["sph_op_step"] / med["meep_1_process"],
        "all_wall_s": times,
        "load_avg_1min_before": loads,
    }))


if __name__ == "__main__":
    sys.exit(main())
