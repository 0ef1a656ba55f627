"""Runs `sph-op step --json` on a scene given as TOML text (a variant of a committed
scene), for the bench scripts. The binary is `target/release/sph-op` of this tree,
or the one named by the SPH_OP environment variable."""
import json
import os
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.environ.get("SPH_OP", os.path.join(ROOT, "target", "release", "sph-op"))


def step_json(scene_text):
    """(summary dict or None, the error line if the run was refused, wall seconds)."""
    with tempfile.TemporaryDirectory() as tmp:
        scene = os.path.join(tmp, "scene.toml")
        with open(scene, "w") as f:
            f.write(scene_text)
        t0 = time.perf_counter()
        p = subprocess.run([BIN, "step", scene, "-o", os.path.join(tmp, "out"), "-q", "--json"],
                           capture_output=True, text=True)
        wall = time.perf_counter() - t0
    if p.returncode != 0:
        return None, (p.stderr.strip().splitlines() or ["?"])[-1], wall
    return json.loads(p.stdout), None, wall
