"""``resnav eval select``: every checkpoint of a run on held-out validation courses, and the pick;
``resnav average``: the mean of a run's checkpoints, which select and ship take as a run."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from resnav.cli import main
from resnav.eval.select import best_iteration, check_request
from resnav.rl.averaging import AVERAGED_PARTS, average_checkpoints, average_run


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
    assert "no planar speed floor" in text  # the tiny preset has none
    with pytest.raises(SystemExit, match="not empty"):  # a second run never overwrites the first
        main(select_args(tiny_run, out))


def test_select_on_both_sides_adds_the_mirrored_courses_to_the_pick(tiny_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "both_sides"
    assert main([*select_args(tiny_run, out, "--both-sides", "--speed-floor", "0.3"), "--first", "1"]) == 0
    rows = [r.split(",") for r in (out / "selection.csv").read_text().splitlines()[1:]]
    assert sorted(r[1] for r in rows) == ["Obstacles-50", "Obstacles-50 mirrored", "Pits-50", "Pits-50 mirrored"]
    assert {r[-1] for r in rows} == {"0.3"}  # the floor the runs passed their commands through
    text = (out / "selection.md").read_text()
    assert "| Obstacles-50 | Obstacles-50 mirrored | Pits-50 | Pits-50 mirrored | mean success |" in text
    assert "planar speed floor 0.3 m/s" in text


def test_select_refuses_the_test_course_and_a_missing_run(tiny_run: Path, tmp_path: Path) -> None:
    with pytest.raises(SystemExit, match="test course"):
        main(select_args(tiny_run, tmp_path / "a", "--course-seed", "0"))
    with pytest.raises(SystemExit, match="does not exist"):
        main(select_args(tmp_path / "missing", tmp_path / "b"))
    with pytest.raises(SystemExit, match="no model_"):
        main(select_args(tiny_run, tmp_path / "c", "--first", "5"))
    with pytest.raises(SystemExit, match="before --first"):
        main(select_args(tiny_run, tmp_path / "d", "--first", "1", "--last", "0"))


def test_select_window_keeps_the_checkpoints_from_first_to_last(tiny_run: Path) -> None:
    def iterations(first: int, last: int | None) -> list[int]:
        return [it for it, _ in check_request(tiny_run, "tiny", 1, first, 1, last)]

    assert iterations(0, None) == [0, 1]
    assert iterations(0, 0) == [0]  # one checkpoint alone, without a folder of links
    assert iterations(1, 1) == [1]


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


def test_average_writes_the_mean_checkpoint_that_select_and_ship_take_as_a_run(tiny_run: Path, tmp_path: Path) -> None:
    soup = tmp_path / "soup"
    assert main(["average", "--run-dir", str(tiny_run), "--first", "0", "--out", str(soup)]) == 0
    first, last, mean = (
        torch.load(p, weights_only=False)
        for p in (tiny_run / "model_0.pt", tiny_run / "model_1.pt", soup / "model_1.pt")
    )
    assert mean["infos"]["averaged_iterations"] == [0, 1]
    assert sorted(p.name for p in soup.glob("config*.yaml")) == sorted(p.name for p in tiny_run.glob("config*.yaml"))
    moved = 0
    for part in ("actor_state_dict", "critic_state_dict"):
        for key, value in mean[part].items():
            if key.endswith(".count"):
                assert torch.equal(value, last[part][key])
            elif not key.endswith("._std"):  # checked against the mean variance below
                assert torch.allclose(value, (first[part][key] + last[part][key]) / 2, atol=1e-6), key
                moved += int(not torch.allclose(value, last[part][key]))
        assert torch.allclose(mean[part]["obs_normalizer._std"], mean[part]["obs_normalizer._var"].sqrt())
    assert moved > 0  # the two iterations differ, so the mean is neither of them
    assert main(select_args(soup, tmp_path / "selection")) == 0
    assert "| 1 **best**" in (tmp_path / "selection" / "selection.md").read_text()
    shipped = str(tmp_path / "shipped")
    assert main(["ship", "nav", "--run-dir", str(soup), "--setting", "tiny", "--seed", "0", "--out", shipped]) == 0
    assert (tmp_path / "shipped" / "model_1.pt").is_file()


def test_average_refuses_a_short_window_a_used_folder_and_mismatched_checkpoints(
    tiny_run: Path, tmp_path: Path
) -> None:
    with pytest.raises(ValueError, match="1 checkpoint"):
        average_run(tiny_run, tmp_path / "a", first=1)
    with pytest.raises(FileExistsError, match="already holds"):
        average_run(tiny_run, tiny_run, first=0)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        average_run(tmp_path / "missing", tmp_path / "b", first=0)
    used = tmp_path / "used"  # a folder with a config but no checkpoint: its config must survive
    used.mkdir()
    (used / "config.yaml").write_text("mine")
    with pytest.raises(SystemExit, match=r"resnav average: .*used already holds config\.yaml"):
        main(["average", "--run-dir", str(tiny_run), "--first", "0", "--out", str(used)])
    assert (used / "config.yaml").read_text() == "mine" and sorted(used.iterdir()) == [used / "config.yaml"]
    small = {part: {"w": torch.zeros(2)} for part in AVERAGED_PARTS}
    large = {part: {"w": torch.zeros(3)} for part in AVERAGED_PARTS}
    with pytest.raises(ValueError, match="shape"):
        average_checkpoints([small, large])
    with pytest.raises(ValueError, match="at least 2"):
        average_checkpoints([small])
