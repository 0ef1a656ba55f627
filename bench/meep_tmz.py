#!/usr/bin/python3
"""Time MEEP's 2-D TMz (Ez, Hx, Hy) FDTD stepping on an N x N cell, or (--dim 3) its 3-D
stepping (all six components) on an N x N x N cell, no PML.

Interpreter: MEEP comes from Debian's python3-meep, which is built for the system
interpreter, so run this with /usr/bin/python3 (Debian 12: Python 3.11.2, meep 1.25.0),
not the pyenv `python3` on PATH (no meep there):

    /usr/bin/python3 bench/meep_tmz.py --n 400 --steps 1000 --repeat 3

What is timed: the cell is N x N pixels (resolution `--resolution` pixels per unit, cell
N/resolution units on a side), vacuum, no PML and no symmetries: sph-op's domain has no
absorbing layer either, so MEEP's default boundary (perfect metal at the cell edge) is
used; the benchmark measures the update cost, which an absorbing layer would only
increase. One Ez point source with a GaussianSource (a C++ time profile, so no Python
callback per step) at the centre. After `sim.init_sim()` (structure and field
allocation, not timed) and a warm-up of `--warmup` steps, R blocks of K steps are timed
with time.perf_counter around a loop of `sim.fields.step()` (the C++ step; the Python
call costs about a microsecond, negligible next to an N^2 update) or, with
`--method run`, around `sim.run(until=K*dt)`. MEEP's Courant number is its default 0.5
(dt = 0.5 dx / c); the cost per step does not depend on it.

Output: one JSON line with the median of the R blocks and
cell_steps_per_s = N^2 * K / median_s ("cell_steps_per_s_best" uses the fastest block:
the better estimate when other jobs share the machine; "load_avg_1min" says whether they
did). Each 2-D Yee cell holds three unknowns (Ez, Hx, Hy), a 3-D one six, so the
comparable sph-op figure is its unknown_steps_per_s / 3 (or / 6; also printed here as
unknown_steps_per_s = 3 N^2 K / median_s, or 6 N^3 K / median_s). With --dim 3,
cell_steps_per_s counts N^3 cells per step.

MPI: run under `mpirun -np P` (Debian's python3-meep-mpi-default with openmpi-bin) to
step on P ranks; MEEP splits the cell into P chunks. Each block's wall time is the
slowest rank's (max over ranks), and only rank 0 prints. "peak_rss_bytes" is the sum
over ranks of each process's peak resident memory (ru_maxrss), "ranks" the number of
processes.

Threads: one thread per process. Debian's libmeep 1.25 is built without OpenMP (it neither
needs libgomp nor calls GOMP_*; a libgomp that another library maps into the process is
not used by MEEP), so MEEP steps on one thread. The script scans libmeep for OpenMP
symbols ("libmeep_openmp"), and reports the ratio of process CPU time to wall time
("cpu_over_wall", about 1.0 for one busy thread, less if the core was shared).
"""
import argparse
import json
import os
import platform
import re
import resource
import statistics
import sys
import time


def mapped_libs():
    """Paths of the shared libraries mapped into this process."""
    try:
        with open("/proc/self/maps") as f:
            return sorted({line.split()[-1] for line in f if ".so" in line and "/" in line})
    except OSError:
        return []


def openmp_status():
    """(libmeep uses OpenMP?, OpenMP runtimes mapped by any library).

    libmeep is scanned for the OpenMP runtime's symbols/soname: a build configured
    --with-openmp needs libgomp and calls GOMP_parallel / omp_get_num_threads.
    """
    libs = mapped_libs()
    runtimes = sorted({os.path.basename(p) for p in libs if re.search(r"lib(g|i)?omp", os.path.basename(p))})
    meep_libs = [p for p in libs if os.path.basename(p).startswith("libmeep")]
    uses = None
    for p in meep_libs:
        with open(p, "rb") as f:
            blob = f.read()
        uses = bool(uses) or any(k in blob for k in (b"libgomp.so", b"GOMP_parallel", b"omp_get_num_threads"))
    return uses, runtimes, meep_libs


def main():
    ap = argparse.ArgumentParser(description="Time MEEP 2-D TMz stepping on an N x N cell (no PML).")
    ap.add_argument("--n", type=int, required=True, help="pixels per side")
    ap.add_argument("--dim", type=int, choices=(2, 3), default=2, help="2 (TMz) or 3 (default 2)")
    ap.add_argument("--steps", type=int, required=True, help="time steps per timed block (K)")
    ap.add_argument("--repeat", type=int, default=3, help="timed blocks (R, default 3)")
    ap.add_argument("--warmup", type=int, default=20, help="untimed steps first (default 20)")
    ap.add_argument("--resolution", type=float, default=10.0, help="pixels per MEEP unit (default 10)")
    ap.add_argument("--method", choices=("step", "run"), default="step")
    args = ap.parse_args()

    import atexit

    import meep as mp

    atexit.unregister(mp.report_elapsed_time)  # keep stdout to the one JSON line
    mp.verbosity(0)
    res = args.resolution
    size = args.n / res
    # Peak frequency: 20 pixels per wavelength, as in sph-op's default scene.
    fcen = res / 20.0
    src = mp.Source(mp.GaussianSource(frequency=fcen, fwidth=fcen), component=mp.Ez, center=mp.Vector3())
    sim = mp.Simulation(
        cell_size=mp.Vector3(size, size, size if args.dim == 3 else 0),
        resolution=res,
        sources=[src],
        boundary_layers=[],
        dimensions=args.dim,
    )
    t_init = time.perf_counter()
    sim.init_sim()
    init_s = time.perf_counter() - t_init
    dt = sim.fields.dt
    fields = sim.fields

    def block(k):
        """k steps; returns the number of steps MEEP actually took."""
        t_start = fields.t
        if args.method == "step":
            for _ in range(k):
                fields.step()
        else:
            # `until` is a duration measured from the current time (MEEP's _run_until).
            # Aim half a step short so rounding cannot add a step.
            sim.run(until=(k - 0.5) * dt)
        return fields.t - t_start

    block(args.warmup)
    walls, cpus = [], []
    for _ in range(args.repeat):
        c0 = time.process_time()
        t0 = time.perf_counter()
        done = block(args.steps)
        walls.append(mp.max_to_all(time.perf_counter() - t0))
        cpus.append(time.process_time() - c0)
        if done != args.steps:
            raise SystemExit(f"MEEP took {done} steps in a block, expected {args.steps}")
    med = statistics.median(walls)
    cells = args.n ** args.dim
    components = 6 if args.dim == 3 else 3
    meep_omp, omp_runtimes, meep_libs = openmp_status()
    peak_rss = mp.sum_to_all(float(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024.0)
    init_s = mp.max_to_all(init_s)
    if not mp.am_master():
        return
    out = {
        "n": args.n,
        "dim": args.dim,
        "steps": args.steps,
        "repeat": args.repeat,
        "median_s": med,
        "min_s": min(walls),
        "all_s": walls,
        "cell_steps_per_s": cells * args.steps / med,
        "cell_steps_per_s_best": cells * args.steps / min(walls),
        "unknown_steps_per_s": components * cells * args.steps / med,
        "ns_per_cell_step": med / (cells * args.steps) * 1e9,
        "meep_version": mp.__version__,
        "threads": 1 if meep_omp is False else "libmeep uses OpenMP: OMP_NUM_THREADS or all cores",
        "libmeep_openmp": meep_omp,
        "openmp_runtimes_mapped": omp_runtimes,
        "libmeep": meep_libs,
        "cpu_over_wall": statistics.median(c / w for c, w in zip(cpus, walls)),
        "load_avg_1min": os.getloadavg()[0],
        "mpi": bool(mp.with_mpi()),
        "ranks": mp.count_processors(),
        "peak_rss_bytes": peak_rss,
        "chunks": fields.num_chunks,
        "single_precision": bool(mp.is_single_precision()),
        "method": args.method,
        "resolution": res,
        "cell_size": size,
        "courant": sim.Courant,
        "dt": dt,
        "boundary": "none (MEEP default: metallic cell edge); no PML",
        "init_s": init_s,
        "python": sys.executable,
        "python_version": platform.python_version(),
        "env_OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS"),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
