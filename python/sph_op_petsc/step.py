"""Step an sph-op PETSc export on one or more MPI ranks.

Usage::

    mpiexec -n P /usr/bin/python3 python/sph_op_petsc/step.py EXPORT_DIR -o OUT [--steps N] [--json]

EXPORT_DIR is ``sph-op export FILE --format petsc -o EXPORT_DIR``. The matrices are
loaded with ``MatLoad`` across the ranks (contiguous row blocks of the locality-ordered
rows), stepped with ``MatMultAdd``, and the run's sources and probes are applied on the
ranks that own their rows. OUT receives, in sph-op's own order and file names,
``probes.csv`` and ``snapshots/<component>_<steps:06>.npy`` (the final fields), so they
compare directly with ``sph-op step --ops FILE -o DIR``; and ``ranks.json`` with per
rank: rows, nonzeros, halo entries per step and the median time per step.

``/usr/bin/python3`` because Debian's python3-petsc4py is installed for the system
Python. Errors are one line ``error: ...`` and exit code 2.
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import numpy as np  # noqa: E402

from export_dir import Export, ExportError, halo_entries  # noqa: E402
from petsc_import import PetscUnavailable, import_petsc  # noqa: E402


def fail(msg):
    print(f"error: {msg}", file=sys.stderr)
    sys.exit(2)


def write_atomic(path, text_or_array):
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    if isinstance(text_or_array, str):
        tmp.write_text(text_or_array)
    else:
        with open(tmp, "wb") as f:
            np.save(f, text_or_array)
    os.replace(tmp, path)


def rank_report(PETSc, lf, x):
    """Rows, nonzeros, halo entries and median step time of this rank."""
    info = PETSc.Mat.InfoType.LOCAL
    nnz = int(lf.c_eh.getInfo(info)["nz_used"] + lf.c_he.getInfo(info)["nz_used"])
    halo_h = halo_entries(x.path("C_EH.petsc"), x.index_bits, lf.e_range, lf.h_range)
    halo_e = halo_entries(x.path("C_HE.petsc"), x.index_bits, lf.h_range, lf.e_range)
    times = np.asarray(lf.step_seconds)
    return {
        "rank": lf.comm.getRank(),
        "rows_E": lf.e_range[1] - lf.e_range[0],
        "rows_H": lf.h_range[1] - lf.h_range[0],
        "nnz": nnz,
        "halo_entries_per_step": halo_h + halo_e,
        "median_step_s": float(np.median(times)) if times.size else None,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("export_dir")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--json", action="store_true", help="print ranks.json to stdout")
    a = ap.parse_args()
    try:
        x = Export(a.export_dir)
    except ExportError as e:
        fail(e)
    steps = x.steps if a.steps is None else a.steps
    if steps < 1:
        fail(f"--steps: must be at least 1, got {steps}")
    longest = max([s["values"].shape[0] for s in x.sources] + [0])
    if steps > x.steps and longest >= x.steps:
        fail(f"--steps: {steps} is beyond the {x.steps} steps the export carries source values for")
    try:
        PETSc = import_petsc(x.index_bits)
    except PetscUnavailable as e:
        fail(e)
    from stepper import Leapfrog

    comm = PETSc.COMM_WORLD
    rank = comm.getRank()
    out = Path(a.out)
    if rank == 0:
        try:
            (out / "snapshots").mkdir(parents=True, exist_ok=True)
        except OSError as e:
            fail(f"-o {out}: {e}")
    lf = Leapfrog(PETSc, x, comm)
    comm.barrier()
    t0 = time.perf_counter()
    lf.run(steps)
    comm.barrier()
    wall = time.perf_counter() - t0

    e_all = lf.gather_to_zero(lf.e)
    h_all = lf.gather_to_zero(lf.h)
    probes = lf.probe_values()
    report = rank_report(PETSc, lf, x)
    # Gather the per-rank reports through a PETSc vector (no mpi4py needed).
    keys = ["rows_E", "rows_H", "nnz", "halo_entries_per_step", "median_step_s"]
    size = comm.getSize()
    v = PETSc.Vec().createMPI((len(keys), len(keys) * size), comm=comm)
    v.setValues(
        np.arange(rank * len(keys), (rank + 1) * len(keys), dtype=PETSc.IntType),
        np.asarray([float(report[k] or 0.0) for k in keys]),
    )
    v.assemblyBegin()
    v.assemblyEnd()
    table = lf.gather_to_zero(v)
    if rank != 0:
        return
    reports = []
    for r in range(size):
        row = table[r * len(keys) : (r + 1) * len(keys)]
        d = {"rank": r}
        for k, val in zip(keys, row):
            d[k] = float(val) if k == "median_step_s" else int(val)
        reports.append(d)
    for on_e, full in ((True, e_all), (False, h_all)):
        user = x.to_user_order(full, on_e)
        for comp, off, n in x.components(on_e):
            write_atomic(out / "snapshots" / f"{comp}_{steps:06d}.npy", user[off : off + n])
    if lf.probes:
        lines = ["step" + "".join(f",t_{p['name']},{p['name']}" for p in x.probes)]
        for r, n in enumerate(lf.record_steps):
            cells = [str(n)]
            for k, p in enumerate(x.probes):
                t = (n - 0.5) * x.dt if p["on_e"] else n * x.dt
                cells += [repr(t), repr(probes[k][r])]
            lines.append(",".join(cells))
        write_atomic(out / "probes.csv", "\n".join(lines) + "\n")
    summary = {
        "ranks": size,
        "steps": steps,
        "unknowns": int(x.meta["e_len"] + x.meta["h_len"]),
        "nnz": int(x.meta["nnz_C_EH"] + x.meta["nnz_C_HE"]),
        "ms_per_step": 1e3 * max(r["median_step_s"] for r in reports),
        "ms_per_step_mean": 1e3 * wall / steps,
        "per_rank": reports,
    }
    write_atomic(out / "ranks.json", json.dumps(summary, indent=2))
    if a.json:
        print(json.dumps(summary, indent=2))
    else:
        print(
            f"{size} rank(s), {steps} steps, {summary['unknowns']} unknowns: "
            f"{summary['ms_per_step']:.3f} ms/step (median, slowest rank), "
            f"{summary['ms_per_step_mean']:.3f} ms/step (mean wall)"
        )
        for r in reports:
            print(
                f"  rank {r['rank']}: rows E {r['rows_E']} H {r['rows_H']}, nnz {r['nnz']}, "
                f"halo {r['halo_entries_per_step']} entries/step, {1e3 * r['median_step_s']:.3f} ms/step"
            )


if __name__ == "__main__":
    main()
