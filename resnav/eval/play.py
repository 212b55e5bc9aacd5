"""``resnav play loco --video out.mp4``: render the locomotion policy offscreen to MP4 (EGL or OSMesa)."""

from __future__ import annotations

import math
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import imageio.v2 as imageio
import mujoco
import numpy as np
import torch
from tqdm import trange

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.locomotion import LocomotionEnv
from resnav.eval.loco import eval_env_cfg
from resnav.sim import build_world
from resnav.sim.pit_walls import pit_wall_geoms
from resnav.terrain.terrain import Terrain

_FULL = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)


def render_world(
    terrain: Terrain, center: tuple[float, float], crop_half_size: float, pit_walls: bool
) -> mujoco.MjModel:
    """The world on a ``crop`` of ``terrain.true`` around ``center``, with the pit walls inside the
    crop if the simulated world has them (``PhysicsConfig.pit_walls``)."""
    grid = terrain.true.crop(center, crop_half_size)
    (x0, y0), (sx, sy) = grid.origin, grid.size
    x1, y1 = x0 + sx, y0 + sy
    walls = pit_wall_geoms(terrain) if pit_walls else []
    inside = [w for w in walls if x0 <= w["pos"][0] <= x1 and y0 <= w["pos"][1] <= y1]
    return build_world(terrain=grid, props=inside)


class EnvRenderer:
    """Renders envs of a batched sim with a camera that follows the base.

    The renderer gets its own copy of the world with only a ``crop`` of the terrain around
    ``center`` (``render_world``): software GL draws every heightfield triangle, and the full
    training grid has four million.
    """

    def __init__(
        self,
        sim,
        terrain: Terrain,
        center: tuple[float, float],
        pit_walls: bool,
        crop_half_size: float = 12.0,
        width: int = 640,
        height: int = 480,
        distance: float = 3.0,
    ) -> None:
        self.sim = sim
        model = render_world(terrain, center, crop_half_size, pit_walls)
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self.model = model
        self.renderer = mujoco.Renderer(model, height, width)
        self.data = mujoco.MjData(model)
        self.camera = mujoco.MjvCamera()
        self.camera.distance, self.camera.elevation = distance, -20.0

    def render(self, env_id: int, azimuth: float) -> np.ndarray:
        _, state = self.sim.physics_state(env_id)
        mujoco.mj_setState(self.model, self.data, state, _FULL)
        mujoco.mj_forward(self.model, self.data)
        self.camera.lookat[:] = self.data.qpos[:3]
        self.camera.azimuth = azimuth
        self.renderer.update_scene(self.data, self.camera)
        return self.renderer.render()


@torch.inference_mode()
def main(video: Path, checkpoint: Path | None = None, seconds: float = 12.0, seed: int = 0, level: int = 5) -> int:
    video = Path(video)
    if video.suffix.lower() != ".mp4":
        raise SystemExit(f"--video must end in .mp4, got {video}")
    if video.exists():
        raise SystemExit(f"{video} exists; refusing to overwrite it")
    path = Path(checkpoint) if checkpoint else SHIPPED_POLICY_DIR / "policy.pt"
    if not path.exists():
        raise SystemExit(f"no locomotion policy at {path}")
    policy = torch.jit.load(str(path)).eval()
    cfg = eval_env_cfg(num_envs=4, seed=seed, level=level, duration_s=seconds)
    env = LocomotionEnv(cfg, verbose=False)
    renderer = EnvRenderer(
        env.sim, env.training_terrain.terrain, tuple(env.spawn_xy[0].tolist()), cfg.physics.pit_walls
    )
    fps = 25
    every = max(1, round(1.0 / (fps * env.step_dt)))
    obs = env.get_observations()
    video.parent.mkdir(parents=True, exist_ok=True)
    with imageio.get_writer(video, fps=fps, codec="libx264", quality=7, macro_block_size=8) as writer:
        for step in trange(math.ceil(seconds / env.step_dt), desc="play loco"):
            obs, *_ = env.step(policy(obs["actor"]))
            if step % every == 0:
                writer.append_data(renderer.render(0, azimuth=90.0 + 10.0 * step * env.step_dt))
    print(f"wrote {video}")
    return 0
