"""``resnav average``: one checkpoint whose weights are the mean of a run's saved checkpoints.

Successive checkpoints of a navigation run differ far more on the validation courses than their
training statistics do (Ours, iterations 290-460 saved every 10: Pits-50 22-60 %, Obstacles-50
60-97 %). The mean of a window of them (a "model soup" or stochastic weight average of one run) is
steadier than its members. The averaged checkpoint is an ordinary rsl-rl checkpoint, written
with the run's configs into a fresh folder, so ``resnav eval select`` and ``resnav ship nav`` take
that folder as a run directory.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import torch

from resnav.rl.runner import checkpoints_in

AVERAGED_PARTS = ("actor_state_dict", "critic_state_dict")


def average_checkpoints(checkpoints: list[dict]) -> dict:
    """The last of ``checkpoints`` with its actor and critic floating-point tensors replaced by
    their mean over all of them (observation normalisers included; sample counts stay the last's).

    rsl-rl's ``EmpiricalNormalization`` keeps ``_std = sqrt(_var)``; that is restored after the
    mean. The optimiser state, iteration and env state are the last checkpoint's, so the result
    also resumes training."""
    if len(checkpoints) < 2:
        raise ValueError(f"need at least 2 checkpoints to average, got {len(checkpoints)}")
    averaged = dict(checkpoints[-1])
    for part in AVERAGED_PARTS:
        reference = checkpoints[-1][part]
        for index, checkpoint in enumerate(checkpoints):
            state = checkpoint[part]
            if state.keys() != reference.keys():
                raise ValueError(
                    f"checkpoint {index} has other {part} keys than the last: {set(state) ^ set(reference)}"
                )
            for key, value in state.items():
                if value.shape != reference[key].shape:
                    raise ValueError(
                        f"checkpoint {index}: {part}[{key!r}] has shape {tuple(value.shape)}, "
                        f"the last has {tuple(reference[key].shape)}"
                    )
        mean = {}
        for key, value in reference.items():
            if value.is_floating_point():
                mean[key] = torch.stack([c[part][key] for c in checkpoints]).mean(0)
            else:
                mean[key] = value
        for key in mean:
            if key.endswith("._std") and (var := key.removesuffix("._std") + "._var") in mean:
                mean[key] = mean[var].sqrt()
        averaged[part] = mean
    return averaged


def average_run(run_dir: Path, out_dir: Path, first: int, last: int | None = None, every: int = 1) -> Path:
    """Average ``run_dir``'s ``model_<it>.pt`` with ``first <= it <= last`` (every ``every``-th saved
    one) into ``out_dir/model_<last it>.pt``, beside copies of the run's configs; refuses an
    ``out_dir`` that exists and is not empty and a window with fewer than 2 checkpoints."""
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    if not run_dir.is_dir():
        raise FileNotFoundError(f"run dir {run_dir} does not exist")
    if every < 1:
        raise ValueError(f"every must be >= 1, got {every}")
    window = checkpoints_in(run_dir, first, last, every)
    if len(window) < 2:
        found = [it for it, _ in checkpoints_in(run_dir)]
        raise ValueError(f"{run_dir} has {len(window)} checkpoint(s) in [{first}, {last}]; saved: {found}")
    if out_dir.exists() and any(out_dir.iterdir()):
        held = sorted(p.name for p in out_dir.iterdir())
        shown = ", ".join(held[:3]) + (", ..." if len(held) > 3 else "")
        raise FileExistsError(f"{out_dir} already holds {shown}; choose a fresh folder")
    averaged = average_checkpoints([torch.load(p, map_location="cpu", weights_only=False) for _, p in window])
    averaged["infos"] = {**(averaged.get("infos") or {}), "averaged_iterations": [it for it, _ in window]}
    out_dir.mkdir(parents=True, exist_ok=True)
    for config in sorted(run_dir.glob("config*.yaml")):
        shutil.copy2(config, out_dir / config.name)
    target = out_dir / f"model_{window[-1][0]}.pt"
    torch.save(averaged, target)
    return target
