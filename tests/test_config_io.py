"""Run configs are records: writing one never replaces a different file."""

from __future__ import annotations

from pathlib import Path

from resnav.utils.config_io import dump_yaml


def test_identical_config_is_kept_and_a_different_one_goes_to_a_numbered_sibling(tmp_path: Path) -> None:
    path = tmp_path / "config_resume_model_290.yaml"
    assert dump_yaml(path, train={"lr": 1e-3}) == path
    first = path.read_text()

    assert dump_yaml(path, train={"lr": 1e-3}) == path
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]

    changed = dump_yaml(path, train={"lr": 5e-4})
    assert changed == tmp_path / "config_resume_model_290_2.yaml"
    assert path.read_text() == first, "the earlier config was overwritten"
    assert "0.0005" in changed.read_text()
    assert dump_yaml(path, train={"lr": 1e-4}).name == "config_resume_model_290_3.yaml"
