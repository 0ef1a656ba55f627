"""The distributed leapfrog over PETSc matrices: the stage order of sph-op's Stepper.

One step ``n`` (state ``E^{n-1/2}``, ``H^n``):

1. ``E <- E + C_EH H``   (``MatMultAdd``; the halo of H is gathered inside it);
2. E sources of step n, in list order, on the rank that owns each row;
3. ``H <- H + C_HE E``   (``MatMultAdd``);
4. H sources of step n.

Sources add (current) or assign (imposed field) the values sph-op evaluated for that
step (``source_<n>.npy``), so the numbers added are exactly sph-op's. Probes record,
on the owning rank, the products ``w_i * f[row_i]``; they are summed in sph-op's order
after the run (``probe_values``), so a probe spread over two ranks gives the same sum.
"""
import time

import numpy as np


def load_matrix(PETSc, path, comm):
    viewer = PETSc.Viewer().createBinary(path, mode="r", comm=comm)
    a = PETSc.Mat().create(comm=comm)
    a.setType(PETSc.Mat.Type.AIJ)
    a.load(viewer)
    viewer.destroy()
    return a


def load_vector(PETSc, path, like):
    viewer = PETSc.Viewer().createBinary(path, mode="r", comm=like.getComm())
    v = like.duplicate()
    v.load(viewer)
    viewer.destroy()
    return v


class _Local:
    """The entries of a source or probe that this rank owns."""

    def __init__(self, rows, lo, hi):
        mine = (rows >= lo) & (rows < hi)
        self.cols = np.nonzero(mine)[0]
        self.local = rows[mine] - lo


class Leapfrog:
    """C_EH, C_HE and the fields of an export, distributed over ``comm``."""

    def __init__(self, PETSc, export, comm):
        self.PETSc = PETSc
        self.x = export
        self.comm = comm
        self.c_eh = load_matrix(PETSc, export.path("C_EH.petsc"), comm)
        self.c_he = load_matrix(PETSc, export.path("C_HE.petsc"), comm)
        self.e = load_vector(PETSc, export.path("E0.petsc"), self.c_eh.createVecLeft())
        self.h = load_vector(PETSc, export.path("H0.petsc"), self.c_he.createVecLeft())
        self.e_range = self.e.getOwnershipRange()
        self.h_range = self.h.getOwnershipRange()
        assert self.c_eh.createVecRight().getOwnershipRange() == self.h_range
        assert self.c_he.createVecRight().getOwnershipRange() == self.e_range
        self.sources = []
        for s in export.sources:
            lo, hi = self.e_range if s["on_e"] else self.h_range
            self.sources.append((s, _Local(s["rows"], lo, hi)))
        self.probes = []
        for p in export.probes:
            lo, hi = self.e_range if p["on_e"] else self.h_range
            self.probes.append((p, _Local(p["rows"], lo, hi)))
        self.n = 0
        self.step_seconds = []
        self.records = []  # per record: list of per-probe product arrays (owned entries)
        self.record_steps = []

    def _sources(self, on_e):
        vec = self.e if on_e else self.h
        arr = None
        for s, loc in self.sources:
            if s["on_e"] != on_e or self.n >= s["values"].shape[0] or loc.local.size == 0:
                continue
            if arr is None:
                arr = vec.getArray()
            vals = s["values"][self.n, loc.cols]
            if s["add"]:
                np.add.at(arr, loc.local, vals)
            else:
                arr[loc.local] = vals

    def step(self):
        t0 = time.perf_counter()
        self.c_eh.multAdd(self.h, self.e, self.e)
        self._sources(True)
        self.c_he.multAdd(self.e, self.h, self.h)
        self._sources(False)
        self.n += 1
        self.step_seconds.append(time.perf_counter() - t0)
        if self.probes and self.n % self.x.probe_every == 0:
            e, h = self.e.getArray(readonly=True), self.h.getArray(readonly=True)
            row = []
            for p, loc in self.probes:
                f = e if p["on_e"] else h
                row.append(p["weights"][loc.cols] * f[loc.local])
            self.records.append(row)
            self.record_steps.append(self.n)

    def run(self, steps):
        for _ in range(steps):
            self.step()

    def gather_to_zero(self, vec):
        """The whole vector on rank 0 (file order), None elsewhere."""
        scatter, z = self.PETSc.Scatter.toZero(vec)
        scatter.scatter(vec, z, addv=self.PETSc.InsertMode.INSERT, mode=self.PETSc.ScatterMode.FORWARD)
        out = z.getArray().copy() if self.comm.getRank() == 0 else None
        scatter.destroy()
        z.destroy()
        return out

    def probe_values(self):
        """Per probe the recorded values, on rank 0 (None elsewhere): the owned
        products of every rank are gathered and summed in sph-op's entry order."""
        PETSc = self.PETSc
        sizes = [p["rows"].size for p, _ in self.probes]
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        width = int(offsets[-1])
        nrec = len(self.records)
        total = PETSc.Vec().createMPI(max(nrec * width, 1), comm=self.comm)
        idx, val = [], []
        for r, row in enumerate(self.records):
            for k, (_, loc) in enumerate(self.probes):
                idx.append(r * width + offsets[k] + loc.cols)
                val.append(row[k])
        if idx:
            total.setValues(
                np.concatenate(idx).astype(PETSc.IntType),
                np.concatenate(val),
                addv=PETSc.InsertMode.INSERT_VALUES,
            )
        total.assemblyBegin()
        total.assemblyEnd()
        flat = self.gather_to_zero(total)
        total.destroy()
        if flat is None:
            return None
        out = []
        for k in range(len(self.probes)):
            vals = []
            for r in range(nrec):
                s = -0.0
                for v in flat[r * width + offsets[k] : r * width + offsets[k + 1]]:
                    s += float(v)
                vals.append(s)
            out.append(vals)
        return out
