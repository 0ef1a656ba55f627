"""Reading a folder written by ``sph-op export FILE --format petsc -o DIR``.

Pure numpy (no PETSc): ``meta.json``, the permutations, sources and probes, and the
halo count of a row block read straight from the binary matrix file (layout in
``src/io/petsc.rs``, as PETSc's ``PetscBinaryIO.py`` reads it).
"""
import json
from pathlib import Path

import numpy as np

MAT_FILE_CLASSID = 1211216


class ExportError(Exception):
    """The folder is not a readable PETSc export."""


class Export:
    """An export folder: metadata, permutations, sources and probes."""

    def __init__(self, folder):
        self.dir = Path(folder)
        meta_path = self.dir / "meta.json"
        try:
            self.meta = json.loads(meta_path.read_text())
        except (OSError, ValueError) as e:
            raise ExportError(f"{meta_path}: {e}") from None
        if self.meta.get("format") != "petsc":
            raise ExportError(f"{meta_path}: not a --format petsc export")
        missing = [f for f in self.meta["files"] if not (self.dir / f).is_file()]
        if missing:
            raise ExportError(f"{self.dir}: missing {', '.join(missing)}")
        self.index_bits = int(self.meta["petsc_index_bits"])
        self.dt = float(self.meta["dt"])
        self.steps = int(self.meta["steps"])
        self.perm_e = np.load(self.dir / "perm_E.npy")
        self.perm_h = np.load(self.dir / "perm_H.npy")
        src = json.loads((self.dir / "sources.json").read_text())["sources"]
        self.sources = []
        for s in src:
            values = np.load(self.dir / s["values"])
            self.sources.append(
                {
                    "on_e": s["field"] == "E",
                    "add": s["mode"] == "add",
                    "rows": np.asarray(s["rows"], dtype=np.int64),
                    "values": values.reshape(int(s["steps"]), len(s["rows"])),
                }
            )
        pr = json.loads((self.dir / "probes.json").read_text())
        self.probe_every = int(pr["every"])
        self.probes = [
            {
                "name": p["name"],
                "on_e": p["field"] == "E",
                "rows": np.asarray(p["rows"], dtype=np.int64),
                "weights": np.asarray(p["weights"], dtype=np.float64),
            }
            for p in pr["probes"]
        ]

    def path(self, name):
        return str(self.dir / name)

    def to_user_order(self, values, on_e):
        """A full vector in file order → sph-op's order."""
        perm = self.perm_e if on_e else self.perm_h
        out = np.empty_like(values)
        out[perm] = values
        return out

    def components(self, on_e):
        """``(component, offset, len)`` of the E or H vector, in sph-op's order."""
        blocks = self.meta["e_blocks" if on_e else "h_blocks"]
        return [(b["component"], b["offset"], b["len"]) for b in blocks]


def halo_entries(path, index_bits, row_range, col_range):
    """Distinct columns outside ``col_range`` referenced by rows ``row_range`` of the
    binary matrix at ``path``: the entries a process owning those rows receives from
    others in every product."""
    it = np.dtype(">i4" if index_bits == 32 else ">i8")
    head = np.fromfile(path, dtype=it, count=4)
    if int(head[0]) != MAT_FILE_CLASSID:
        raise ExportError(f"{path}: not a PETSc binary matrix")
    rows = int(head[1])
    data = np.memmap(path, dtype=it, mode="r", offset=4 * it.itemsize)
    lengths = np.asarray(data[:rows], dtype=np.int64)
    ptr = np.concatenate([[0], np.cumsum(lengths)])
    r0, r1 = row_range
    cols = np.asarray(data[rows + ptr[r0] : rows + ptr[r1]], dtype=np.int64)
    c0, c1 = col_range
    return int(np.unique(cols[(cols < c0) | (cols >= c1)]).size)
