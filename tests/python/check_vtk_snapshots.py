"""Reads the VTK snapshots of a run folder back with meshio and compares them with
the run's .npy snapshots and summary (tests/cli_step.rs, tests/three_d.rs).

usage: check_vtk_snapshots.py RUN_DIR

For every <group>.pvd in RUN_DIR: the series lists one data set per snapshot step
(the steps of the group's .npy snapshots), in order, with the time of its field
(E at (n - 1/2) dt, H at n dt, dt from summary.json); every listed .vtu holds the
component's particles as points (2-D: z = 0; 1-D: x = y = 0, the coordinate in z)
equal to coords_<C>.npy bit for bit, one vertex cell per point, and a point array
per component equal to snapshots/<C>_<step>.npy bit for bit. Prints one JSON object
{"groups": {...}, "files": N} and exits 0, or prints the first mismatch and exits 1.
"""

import glob
import json
import os
import re
import sys
import xml.etree.ElementTree as ET

import meshio
import numpy as np


def fail(msg):
    print(msg)
    sys.exit(1)


def main(run):
    summary = json.load(open(os.path.join(run, "summary.json")))
    dt = summary["dt"]
    groups = {}
    checked = 0
    for pvd in sorted(glob.glob(os.path.join(run, "*.pvd"))):
        name = os.path.basename(pvd)[: -len(".pvd")]
        root = ET.parse(pvd).getroot()
        if root.get("type") != "Collection":
            fail(f"{pvd}: VTKFile type {root.get('type')}")
        sets = root.findall("./Collection/DataSet")
        steps = []
        comps = None
        for ds in sets:
            f = ds.get("file")
            m = re.fullmatch(r"snapshots/" + re.escape(name) + r"_(\d{6})\.vtu", f)
            if not m:
                fail(f"{pvd}: unexpected file {f}")
            step = int(m.group(1))
            steps.append(step)
            mesh = meshio.read(os.path.join(run, f))
            n = len(mesh.points)
            if len(mesh.cells) != 1 or mesh.cells[0].type != "vertex":
                fail(f"{f}: cells {mesh.cells}")
            conn = mesh.cells[0].data.ravel()
            if not np.array_equal(conn, np.arange(n)):
                fail(f"{f}: vertex cells are not one per point in order")
            comps = sorted(mesh.point_data)
            electric = comps[0].startswith("E")
            t = float(ds.get("timestep"))
            want = (step - 0.5) * dt if electric else step * dt
            if t != want:
                fail(f"{pvd}: step {step} at t = {t!r}, expected {want!r}")
            for c in comps:
                xyz = np.load(os.path.join(run, f"coords_{c}.npy"))
                dim = xyz.shape[1]
                pts = np.zeros((len(xyz), 3))
                if dim == 1:
                    pts[:, 2] = xyz[:, 0]
                else:
                    pts[:, :dim] = xyz
                if mesh.points.dtype != np.float64 or not np.array_equal(mesh.points, pts):
                    fail(f"{f}: points differ from coords_{c}.npy")
                v = np.load(os.path.join(run, "snapshots", f"{c}_{step:06d}.npy"))
                got = mesh.point_data[c]
                if got.dtype != np.float64 or got.tobytes() != v.tobytes():
                    fail(f"{f}: {c} differs from snapshots/{c}_{step:06d}.npy")
            checked += 1
        npy_steps = sorted(
            int(os.path.basename(p)[len(comps[0]) + 1 : -4])
            for p in glob.glob(os.path.join(run, "snapshots", f"{comps[0]}_*.npy"))
        )
        if steps != npy_steps:
            fail(f"{pvd}: steps {steps}, .npy snapshots at {npy_steps}")
        groups[name] = {"components": comps, "steps": steps}
    print(json.dumps({"groups": groups, "files": checked}))


if __name__ == "__main__":
    main(sys.argv[1])
