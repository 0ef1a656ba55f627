#!/usr/bin/env python3
"""Time sph-op's leapfrog with scipy.sparse on exported operators.

Usage:
    python3 bench/scipy_step.py EXPORT_DIR [--steps N] [--repeat R] [--seed S]

EXPORT_DIR is the output of `sph-op export FILE --format npz -o EXPORT_DIR`
(C_EH.npz, C_HE.npz, meta.json). E and H are filled with random numbers (the values do
not matter for timing; the operators are scaled by dt/eps, dt/mu so the fields stay
bounded for the few hundred steps timed here, and even if they grew the cost per step is
the same), then N leapfrog steps

    E += C_EH @ H;  H += C_HE @ E

are timed, R times (the JSON reports the median; "unknown_steps_per_s_best" uses the
fastest repeat, the better estimate when other jobs share the machine), with two
implementations:

  * "operator": `e += c_eh @ h` -- scipy allocates a temporary result vector for each
    product, then numpy adds it in place (one extra write + read of a vector per product);
  * "csr_matvec": `scipy.sparse._sparsetools.csr_matvec(m, n, indptr, indices, data, x, y)`
    which computes y += A x directly into y (no temporary). This is a private scipy
    function (present in scipy 1.x); the script falls back to "operator" only if it is
    missing.

Both are checked to give the same fields (relative difference printed). The JSON line
reports the faster of the two as the headline numbers and both medians under "methods".

Interpreter: any python3 with numpy and scipy (the pyenv `python3` on PATH works; so does
/usr/bin/python3 with Debian's python3-numpy / python3-scipy).

Threads: scipy.sparse's CSR matvec is a serial C++ loop; it uses exactly one thread
whatever OMP_NUM_THREADS / OPENBLAS_NUM_THREADS say (BLAS is not involved). threadpoolctl
info is printed under "threadpool_info" if threadpoolctl is importable, only to document
the environment.
"""
import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import scipy
import scipy.sparse as sp

try:
    from scipy.sparse import _sparsetools

    CSR_MATVEC = getattr(_sparsetools, "csr_matvec", None)
except ImportError:  # pragma: no cover
    CSR_MATVEC = None


def load(export_dir):
    d = Path(export_dir)
    c_eh = sp.load_npz(d / "C_EH.npz").tocsr()
    c_he = sp.load_npz(d / "C_HE.npz").tocsr()
    meta_path = d / "meta.json"
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    for name, m in (("C_EH", c_eh), ("C_HE", c_he)):
        m.sum_duplicates()
        m.sort_indices()
        if m.indices.dtype != m.indptr.dtype:
            raise SystemExit(f"{name}: index dtypes differ ({m.indices.dtype}, {m.indptr.dtype})")
    if c_eh.shape != (c_he.shape[1], c_he.shape[0]):
        raise SystemExit(f"shape mismatch: C_EH {c_eh.shape}, C_HE {c_he.shape}")
    return c_eh, c_he, meta


def run_operator(c_eh, c_he, e, h, steps):
    for _ in range(steps):
        e += c_eh @ h
        h += c_he @ e


def run_csr_matvec(c_eh, c_he, e, h, steps):
    m_e, n_e = c_eh.shape
    m_h, n_h = c_he.shape
    a_p, a_i, a_x = c_eh.indptr, c_eh.indices, c_eh.data
    b_p, b_i, b_x = c_he.indptr, c_he.indices, c_he.data
    mv = CSR_MATVEC
    for _ in range(steps):
        mv(m_e, n_e, a_p, a_i, a_x, h, e)  # e += C_EH h
        mv(m_h, n_h, b_p, b_i, b_x, e, h)  # h += C_HE e


METHODS = {"operator": run_operator}
if CSR_MATVEC is not None:
    METHODS["csr_matvec"] = run_csr_matvec


def threadpool_info():
    try:
        import threadpoolctl
    except ImportError:
        return "threadpoolctl not installed"
    return [
        {k: v for k, v in d.items() if k in ("user_api", "internal_api", "num_threads", "version", "filepath")}
        for d in threadpoolctl.threadpool_info()
    ]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("export_dir")
    ap.add_argument("--steps", type=int, default=200, help="leapfrog steps per repeat (default 200)")
    ap.add_argument("--repeat", type=int, default=5, help="timed repeats (default 5)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    c_eh, c_he, meta = load(args.export_dir)
    n_e, n_h = c_eh.shape[0], c_he.shape[0]
    nnz = c_eh.nnz + c_he.nnz
    rng = np.random.default_rng(args.seed)
    e0 = rng.standard_normal(n_e)
    h0 = rng.standard_normal(n_h)

    # Same results from both methods (a short run).
    finals = {}
    for name, fn in METHODS.items():
        e, h = e0.copy(), h0.copy()
        fn(c_eh, c_he, e, h, 10)
        finals[name] = (e, h)
    agree = None
    if len(finals) == 2:
        (ea, ha), (eb, hb) = finals.values()
        agree = max(
            np.linalg.norm(ea - eb) / np.linalg.norm(ea),
            np.linalg.norm(ha - hb) / np.linalg.norm(ha),
        )

    times = {name: [] for name in METHODS}
    # Warm-up once per method, then interleave the repeats so drift hits both equally.
    for name, fn in METHODS.items():
        e, h = e0.copy(), h0.copy()
        fn(c_eh, c_he, e, h, min(args.steps, 20))
    for _ in range(args.repeat):
        for name, fn in METHODS.items():
            e, h = e0.copy(), h0.copy()
            t0 = time.perf_counter()
            fn(c_eh, c_he, e, h, args.steps)
            times[name].append(time.perf_counter() - t0)
            if not (np.isfinite(e).all() and np.isfinite(h).all()):
                print(f"warning: non-finite fields after {name}", file=sys.stderr)

    medians = {name: statistics.median(ts) for name, ts in times.items()}
    best = min(medians, key=medians.get)
    med = medians[best]
    # Traffic model of DESIGN.md: CSR f64 values + 32-bit indices = 12 B per nonzero,
    # plus row pointers, plus each vector read once and written once per product.
    idx_b = c_eh.indices.dtype.itemsize
    bytes_per_step = (
        nnz * (8 + idx_b)
        + (n_e + 1 + n_h + 1) * c_eh.indptr.dtype.itemsize
        + 8 * (n_h + 2 * n_e)  # product 1: read h, read+write e
        + 8 * (n_e + 2 * n_h)  # product 2: read e, read+write h
    )
    out = {
        "steps": args.steps,
        "repeat": args.repeat,
        "median_s": med,
        "method": best,
        "unknown_steps_per_s": (n_e + n_h) * args.steps / med,
        "nnz_per_s": nnz * args.steps / med,
        "unknown_steps_per_s_best": (n_e + n_h) * args.steps / min(times[best]),
        "load_avg_1min": os.getloadavg()[0],
        "model_GB_per_s": bytes_per_step * args.steps / med / 1e9,
        "methods": {
            name: {"median_s": medians[name], "min_s": min(times[name]), "all_s": times[name]}
            for name in METHODS
        },
        "methods_rel_diff": agree,
        "n_e": n_e,
        "n_h": n_h,
        "nnz_c_eh": int(c_eh.nnz),
        "nnz_c_he": int(c_he.nnz),
        "index_dtype": str(c_eh.indices.dtype),
        "kernel": meta.get("kernel"),
        "b_over_dx": meta.get("b_over_dx"),
        "threads_note": (
            "scipy.sparse CSR matvec is single-threaded C++ (no BLAS, no OpenMP); "
            "OMP_NUM_THREADS/OPENBLAS_NUM_THREADS have no effect on it"
        ),
        "threadpool_info": threadpool_info(),
        "env_threads": {k: os.environ.get(k) for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")},
        "python": sys.executable,
        "python_version": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "cpu_count": os.cpu_count(),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
