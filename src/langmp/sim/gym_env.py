"""Gymnasium environment ``langmp/Tabletop-v0``: the tabletop behind the Gymnasium API.

Action (``Box(5)``): in ``"delta"`` mode (default) a change of the end-effector target per step,
(dx, dy, dz) in metres within +-``max_delta_m``, dyaw in radians within +-``max_delta_yaw_rad``,
and the absolute gripper closure in [0, 1]; in ``"absolute"`` mode the target pose itself
(x, y, z, yaw, closure). Each step moves there by a minimum-jerk segment of ``step_s`` seconds,
clamped to the safety envelope (targets first clipped into the workspace with
``safety.clip_to_workspace``; an absolute yaw is taken the short way round from the current
one). Observation: ``ee_pose`` (5,), ``joints`` (7,) and, with
``include_images=True``, the front camera's ``rgb`` and ``depth``. Reward is 0: tasks and their
checkers live in ``langmp.tasks``. ``info["contacts"]`` lists contacts that began during the step.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from langmp.angles import unwrap_near
from langmp.constants import YAW
from langmp.errors import InvalidInputError
from langmp.safety import clip_to_workspace
from langmp.sim.assets.panda import PANDA_TABLETOP_ENVELOPE
from langmp.sim.builtin_scenes import get_scene
from langmp.sim.reference import min_jerk
from langmp.sim.robot import SimRobot

ENV_ID = "langmp/Tabletop-v0"


class TabletopEnv(gym.Env):
    """The Franka tabletop as a Gymnasium environment (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}  # noqa: RUF012

    def __init__(
        self,
        scene: str = "pick-and-place",
        *,
        action_mode: str = "delta",
        step_s: float = 0.05,
        max_delta_m: float = 0.03,
        max_delta_yaw_rad: float = 0.2,
        include_images: bool = False,
        max_episode_steps: int = 400,
        render_mode: str | None = None,
    ) -> None:
        if action_mode not in ("delta", "absolute"):
            raise InvalidInputError(
                f"action_mode must be 'delta' or 'absolute', got {action_mode!r}"
            )
        self.scene_name = scene
        self.action_mode = action_mode
        self.step_s = step_s
        self.render_mode = render_mode
        self.include_images = include_images
        self.max_episode_steps = max_episode_steps
        self.envelope = PANDA_TABLETOP_ENVELOPE
        e = self.envelope
        if action_mode == "delta":
            high = np.array([max_delta_m] * 3 + [max_delta_yaw_rad, 1.0], dtype=np.float32)
            low = -high
            low[4] = 0.0
        else:
            low = np.array(
                [e.x_range_m[0], e.y_range_m[0], e.min_height_m, -np.pi, 0.0], np.float32
            )
            high = np.array([e.x_range_m[1], e.y_range_m[1], e.z_max_m, np.pi, 1.0], np.float32)
        self._low, self._high = low.astype(np.float64), high.astype(np.float64)
        self.action_space = gym.spaces.Box(low, high, dtype=np.float32)
        spaces: dict[str, gym.Space] = {
            "ee_pose": gym.spaces.Box(-np.inf, np.inf, (5,), np.float64),
            "joints": gym.spaces.Box(-np.pi * 1.3, np.pi * 1.3, (7,), np.float64),
        }
        if include_images:
            spaces["rgb"] = gym.spaces.Box(0, 255, (240, 320, 3), np.uint8)
            spaces["depth"] = gym.spaces.Box(0.0, np.inf, (240, 320), np.float32)
        self.observation_space = gym.spaces.Dict(spaces)
        self.robot: SimRobot | None = None
        self._steps = 0

    def _obs(self) -> dict[str, NDArray[Any]]:
        assert self.robot is not None
        state = self.robot.end_effector_state()
        obs: dict[str, NDArray[Any]] = {
            "ee_pose": state.pose.astype(np.float64),
            "joints": self.robot.controller.arm_qpos(self.robot.world.data),
        }
        if self.include_images:
            frame = self.robot.render("front")
            obs["rgb"], obs["depth"] = frame.rgb, frame.depth_m
        return obs

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, NDArray[Any]], dict[str, Any]]:
        super().reset(seed=seed)
        scene_seed = int(self.np_random.integers(0, 2**31 - 1))
        if self.robot is not None:
            self.robot.close()
        self.robot = SimRobot(get_scene(self.scene_name, scene_seed), envelope=self.envelope)
        self._steps = 0
        return self._obs(), {"scene_seed": scene_seed}

    def step(
        self, action: NDArray[Any]
    ) -> tuple[dict[str, NDArray[Any]], float, bool, bool, dict[str, Any]]:
        if self.robot is None:
            raise InvalidInputError("call reset() before step()")
        action = np.clip(np.asarray(action, np.float64), self._low, self._high)
        start = self.robot.commanded_pose()
        if self.action_mode == "delta":
            target = start.copy()
            target[:4] += action[:4]
            target[4] = action[4]
        else:
            target = action.copy()
            target[YAW] = unwrap_near(float(target[YAW]), float(start[YAW]))
        target = clip_to_workspace(target, self.envelope)[0]
        result = self.robot.execute(min_jerk(start, target, self.step_s, dt_s=0.01), clamp=True)
        self._steps += 1
        truncated = self._steps >= self.max_episode_steps
        info = {"contacts": result.contacts, "commanded_target": target}
        return self._obs(), 0.0, False, truncated, info

    def render(self) -> NDArray[np.uint8] | None:
        if self.robot is None or self.render_mode != "rgb_array":
            return None
        return self.robot.render("front").rgb

    def close(self) -> None:
        if self.robot is not None:
            self.robot.close()
        self.robot = None


def register() -> None:
    """Register ``langmp/Tabletop-v0`` with Gymnasium (idempotent)."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="langmp.sim.gym_env:TabletopEnv")
