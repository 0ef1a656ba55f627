"""Shared fixtures of the sph_op tests: paths into the repository and small scenes."""

from __future__ import annotations

import os
import pathlib
import shutil
from typing import Any, Dict, Optional

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENES = REPO / "data" / "scenes"


def sph_op_binary() -> Optional[pathlib.Path]:
    """The `sph-op` command-line tool: $SPH_OP_BIN, the repository's release build,
    or the one on PATH; None if there is none."""
    env = os.environ.get("SPH_OP_BIN")
    if env:
        return pathlib.Path(env)
    built = REPO / "target" / "release" / "sph-op"
    if built.exists():
        return built
    found = shutil.which("sph-op")
    return pathlib.Path(found) if found else None


@pytest.fixture
def pulse_1d_path() -> pathlib.Path:
    """The committed 1-D travelling-pulse scene (source-free, an initial pulse)."""
    return SCENES / "validation_1d_pulse.toml"


def small_tmz(**time: Any) -> Dict[str, Any]:
    """A 4 m × 4 m TMz Yee scene (41² Ez particles), no source, 20 steps."""
    return {
        "name": "small_tmz",
        "domain": {
            "polarization": "tmz",
            "layout": "yee",
            "size": [4.0, 4.0],
            "dx": 0.1,
        },
        "kernel": {"name": "cubic", "b": "auto"},
        "time": {"steps": 20, "courant": 0.9, **time},
    }
