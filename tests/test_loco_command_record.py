"""A nav checkpoint folder records how its actions become locomotion commands (``loco_command.yaml``):
evaluation reads the recorded speed floor, and shipping a run trained with a floor writes it (export
and the runtime: ``test_deploy.py``)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from resnav.eval.settings import PLANNER, env_config
from resnav.rl.runner import LOCO_COMMAND, read_loco_command, write_loco_command
from resnav.rl.ship import ship_navigation


def test_a_recorded_floor_reaches_the_env_config_and_a_bad_record_names_its_file(tmp_path: Path) -> None:
    assert env_config("ours", tmp_path).planar_speed_floor == 0.0  # no record: the preset's
    write_loco_command(tmp_path, 0.45)
    assert read_loco_command(tmp_path) == {"planar_speed_floor": 0.45}
    assert env_config("ours", tmp_path).planar_speed_floor == 0.45
    assert env_config(PLANNER, tmp_path).planar_speed_floor == 0.45  # the Planner's folder records one too
    for text, message in [
        ("speed_floor: 0.45\n", r"loco_command.yaml: unknown fields \['speed_floor'\]"),
        ("planar_speed_floor: -0.1\n", r"loco_command.yaml: values must be numbers >= 0"),
        ("planar_speed_floor: fast\n", r"loco_command.yaml: values must be numbers >= 0"),
        ("- 0.45\n", r"loco_command.yaml: expected a mapping"),
    ]:
        (tmp_path / LOCO_COMMAND).write_text(text)
        with pytest.raises(ValueError, match=message):
            env_config("ours", tmp_path)


@pytest.mark.parametrize("floor", [0.0, 0.45])
def test_shipping_records_the_floor_the_run_was_trained_with(tmp_path: Path, floor: float) -> None:
    run = tmp_path / "run"
    run.mkdir()
    (run / "model_3.pt").write_bytes(b"weights")
    (run / "config.yaml").write_text(yaml.safe_dump({"task": "nav", "env": {"planar_speed_floor": 0.0}}))
    (run / "config_resume_model_2.yaml").write_text(yaml.safe_dump({"env": {"planar_speed_floor": floor}}))
    out = ship_navigation(run, tmp_path / "shipped")
    assert (out / LOCO_COMMAND).is_file() == (floor > 0)  # the latest config counts
    assert env_config("ours", out).planar_speed_floor == floor
