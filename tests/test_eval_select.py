"""``resnav eval select``: every checkpoint of a run on held-out validation courses, and the pick."""

from __future__ import annotations

from pathlib import Path

import pytest

from resnav.cli import main
from resnav.eval.select import best_iteration


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    run_dir = tmp_path_factory.mktemp("select") / "nav_tiny"
    assert main(["train", "nav", "--preset", "tiny", "--run-dir", str(run_dir), "--iterations", "2"]) == 0
    return run_dir


def select_args(run_dir: Path, out: Path, *extra: str) -> list[str]:
    base = ["eval", "select", "--run-dir", str(run_dir), "--setting", "tiny", "--robots", "2", "--episode-s", "1"]
    return [*base, "--envs", "Obstacles-50,Pits-50", "--out", str(out), *extra]


def test_select_evaluates_every_checkpoint_on_each_environment(tiny_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "selection"
    assert main(select_args(tiny_run, out)) == 0
    rows = (out / "selection.csv").read_text().splitlines()
    assert rows[0].split(",")[:3] == ["iteration", "env", "success_rate"]
    assert sorted(r.split(",")[0] + "/" + r.split(",")[1] for r in rows[1:]) == [
        "0/Obstacles-50",
        "0/Pits-50",
        "1/Obstacles-50",
        "1/Pits-50",
    ]
    text = (out / "selection.md").read_text()
    assert "layout seed 1" in text and text.count("**best**") == 1
    with pytest.raises(SystemExit, match="not empty"):  # a second run never overwrites the first
        main(select_args(tiny_run, out))


def test_select_refuses_the_test_course_and_a_missing_run(tiny_run: Path, tmp_path: Path) -> None:
    with pytest.raises(SystemExit, match="test course"):
        main(select_args(tiny_run, tmp_path / "a", "--course-seed", "0"))
    with pytest.raises(SystemExit, match="does not exist"):
        main(select_args(tmp_path / "missing", tmp_path / "b"))
    with pytest.raises(SystemExit, match="no model_"):
        main(select_args(tiny_run, tmp_path / "c", "--first", "5"))


def test_best_iteration_takes_the_highest_mean_and_the_earliest_on_a_tie() -> None:
    rows = [
        {"iteration": 10, "success_rate": 0.5},
        {"iteration": 10, "success_rate": 0.9},
        {"iteration": 20, "success_rate": 0.8},
        {"iteration": 20, "success_rate": 0.6},
        {"iteration": 30, "success_rate": 0.6},
        {"iteration": 30, "success_rate": 0.6},
    ]
    assert best_iteration(rows) == (10, pytest.approx(0.7))
