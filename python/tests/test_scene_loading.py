"""Scenes from a path, TOML text and a dict; library errors as SphOpError."""

from __future__ import annotations

import pathlib
import subprocess
import tomllib

import numpy as np
import pytest

import sph_op
from conftest import SCENES, small_tmz, sph_op_binary


def test_import_exposes_the_api():
    for name in ("Simulation", "SphOpError", "run", "DEFAULT_SCENE"):
        assert hasattr(sph_op, name)
    assert issubclass(sph_op.SphOpError, ValueError)
    assert "[domain]" in sph_op.DEFAULT_SCENE


def test_path_toml_text_and_dict_give_the_same_run(pulse_1d_path: pathlib.Path):
    text = pulse_1d_path.read_text()
    sims = [
        sph_op.Simulation(pulse_1d_path),
        sph_op.Simulation(str(pulse_1d_path)),
        sph_op.Simulation(text),
        sph_op.Simulation(tomllib.loads(text)),
    ]
    ref = sims[0]
    assert ref.name == "validation_1d_pulse"
    for s in sims[1:]:
        assert s.name == ref.name
        assert s.dt == ref.dt
        assert s.scene_steps == ref.scene_steps
        assert np.array_equal(s.c_eh.data, ref.c_eh.data)
        assert np.array_equal(s.c_he.indices, ref.c_he.indices)
        assert np.array_equal(s.e, ref.e)


def test_a_mistyped_key_raises_the_cli_message(tmp_path: pathlib.Path):
    scene = small_tmz()
    scene["kernel"]["nme"] = "cubic"
    with pytest.raises(sph_op.SphOpError) as info:
        sph_op.Simulation(scene)
    message = str(info.value)
    assert message.startswith("scene key `kernel.nme`: unknown field `nme`, expected one of `name`"), message
    assert "<scene dict>" in message

    # The same scene as a file: the message is the line `sph-op step` prints.
    path = tmp_path / "bad.toml"
    path.write_text((pathlib.Path(SCENES) / "validation_1d_pulse.toml").read_text()
                    .replace('name = "cubic"', 'nme = "cubic"'))
    with pytest.raises(sph_op.SphOpError) as info:
        sph_op.Simulation(path)
    message = str(info.value)
    assert message.startswith("scene key `kernel.nme`: unknown field `nme`, expected one of `name`"), message
    assert str(path) in message
    binary = sph_op_binary()
    if binary is not None:
        cli = subprocess.run([str(binary), "step", str(path), "--out", str(tmp_path / "out")],
                             capture_output=True, text=True)
        assert cli.returncode == 2
        assert cli.stderr.strip() == f"error: {message}"


def test_an_out_of_range_value_names_its_key():
    scene = small_tmz()
    scene["domain"]["dx"] = -0.1
    with pytest.raises(sph_op.SphOpError, match=r"^scene key `domain.dx`"):
        sph_op.Simulation(scene)


def test_a_missing_file_names_the_file(tmp_path: pathlib.Path):
    missing = tmp_path / "none.toml"
    with pytest.raises(sph_op.SphOpError, match="none.toml"):
        sph_op.Simulation(missing)


def test_a_dict_value_toml_cannot_hold_is_refused():
    scene = small_tmz()
    scene["kernel"]["b"] = None
    with pytest.raises(sph_op.SphOpError, match="^scene dict:"):
        sph_op.Simulation(scene)
    with pytest.raises(sph_op.SphOpError, match="^scene dict:"):
        sph_op.Simulation({"name": object()})
    with pytest.raises(TypeError):
        sph_op.Simulation(42)  # type: ignore[arg-type]
