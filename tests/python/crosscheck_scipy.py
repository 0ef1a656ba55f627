"""Step exported sph-op operators with scipy.sparse and compare with sph-op's own run.

Usage: crosscheck_scipy.py EXPORT_DIR SNAPSHOT_DIR FIRST LAST

EXPORT_DIR holds `sph-op export --format npz` output (C_EH.npz, C_HE.npz, meta.json);
SNAPSHOT_DIR holds `sph-op step` snapshots <component>_<step:06>.npy. Starting from the
fields after step FIRST, numpy/scipy take LAST - FIRST leapfrog steps
(E += C_EH @ H; H += C_HE @ E) and the result is compared with the snapshot at LAST.
Prints the largest relative difference and exits non-zero above 1e-12.
"""
import json
import sys
from pathlib import Path

import numpy as np
import scipy.sparse as sp


def load_fields(snap_dir, blocks, step):
    parts = [np.load(Path(snap_dir) / f"{b['component']}_{step:06d}.npy") for b in blocks]
    return np.concatenate(parts)


def main():
    export_dir, snap_dir, first, last = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    meta = json.loads((Path(export_dir) / "meta.json").read_text())
    c_eh = sp.load_npz(Path(export_dir) / "C_EH.npz").tocsr()
    c_he = sp.load_npz(Path(export_dir) / "C_HE.npz").tocsr()
    e = load_fields(snap_dir, meta["e_blocks"], first)
    h = load_fields(snap_dir, meta["h_blocks"], first)
    for _ in range(last - first):
        e = e + c_eh @ h
        h = h + c_he @ e
    e_ref = load_fields(snap_dir, meta["e_blocks"], last)
    h_ref = load_fields(snap_dir, meta["h_blocks"], last)
    rel = max(
        np.linalg.norm(e - e_ref) / np.linalg.norm(e_ref),
        np.linalg.norm(h - h_ref) / np.linalg.norm(h_ref),
    )
    print(f"scipy vs sph-op after {last - first} steps: max relative L2 difference {rel:.3e}")
    sys.exit(0 if rel <= 1e-12 else 1)


if __name__ == "__main__":
    main()
