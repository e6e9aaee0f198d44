"""Gymnasium environment ``langmp/Tabletop-v0``: one tabletop task behind the Gymnasium API.

Made for a scene (a built-in name, drawn from ``reset``'s seed, or a ``SceneSpec`` whose poses are
re-drawn by ``randomize_poses``) and its instruction (the scene's default task unless given). The
model is compiled at the first ``reset``; later resets restore the data in place
(``SimRobot.reset``), so one seed gives the same observation bit for bit after any history.

Action (``Box(5)``, float32): in ``"delta"`` mode (default) a change of the end-effector target per
step, (dx, dy, dz) in metres within +-``max_delta_m``, dyaw in radians within
+-``max_delta_yaw_rad``, and the absolute gripper closure in [0, 1]; in ``"absolute"`` mode the
target pose itself (x, y, z, yaw, closure). Each step moves there by a minimum-jerk segment of
``step_s`` seconds, clamped to the safety envelope (targets first clipped into the workspace with
``safety.clip_to_workspace``; an absolute yaw is taken the short way round from the current one).

Observation (``obs_mode``, as in ManiSkill; every mode includes the state):

- state: ``ee_pose`` (5,) float64, measured TCP x, y, z (m), yaw in [-pi, pi) (rad) and closure;
  ``joints`` (7,) float64, arm joint angles (rad); ``gripper`` (1,) float64, commanded closure.
- images: ``images[camera]`` for each of ``camera_names``, holding per mode ``rgb``
  (H, W, 3) uint8, ``depth`` (H, W) float32 planar depth in metres (0 where nothing is within the
  far plane) and ``segmentation`` (H, W) int32 scene-object index (spec order; -1 robot, table,
  background). Modes: ``OBS_MODES``. ``image_size=(height, width)`` sets every camera's
  resolution; the intrinsics follow it (same vertical field of view).

``info``: ``instruction`` (None when neither given nor a default exists), ``scene``, ``seed``
(``get_scene(scene, seed)`` is the episode's scene for built-in scenes); from ``step`` also
``contacts`` that began during the step and ``commanded_target``. With ``check_success=True``,
``info["success"]`` comes from the scene's checker (``langmp.checkers.checker_for_scene``) after
every step, and success terminates the episode; its ground-truth sampling during the step costs
time (``bench/gym_env.py``). Reward is 0, or 1 on success with ``sparse_reward=True``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from enum import StrEnum
from typing import Any, Final

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from langmp.angles import unwrap_near
from langmp.checkers.base import TaskChecker
from langmp.checkers.registry import checker_for_scene, default_task
from langmp.constants import GRIPPER, YAW
from langmp.errors import InvalidInputError, UnknownNameError
from langmp.ground_truth import GroundTruthContact, GroundTruthPose, TickListener
from langmp.robot import RobotDescription
from langmp.safety import clip_to_workspace
from langmp.sim.assets.panda import PANDA_TABLETOP_ENVELOPE
from langmp.sim.builtin_scenes import get_scene
from langmp.sim.camera import FRONT_CAMERA, WRIST_CAMERA, CameraSpec
from langmp.sim.gym_registration import register
from langmp.sim.reference import min_jerk
from langmp.sim.robot import SimRobot
from langmp.sim.scene_spec import SceneSpec, randomize_poses
from langmp.sim.world import WorldConfig, same_objects

TCP_BOUND_M: Final = 1.5
"""Declared bound of each TCP coordinate: beyond the Panda's reach (0.86 m) plus its hand."""
JOINT_BOUND_RAD: Final = 1.3 * np.pi
"""Declared bound of the arm joint angles: beyond every Panda joint limit (2.9 rad), with room
for the soft limits' penetration."""


class ImageChannel(StrEnum):
    RGB = "rgb"
    DEPTH = "depth"
    SEGMENTATION = "segmentation"


OBS_MODES: Final[Mapping[str, tuple[ImageChannel, ...]]] = {
    "state": (),
    "rgb": (ImageChannel.RGB,),
    "depth": (ImageChannel.DEPTH,),
    "segmentation": (ImageChannel.SEGMENTATION,),
    "rgbd": (ImageChannel.RGB, ImageChannel.DEPTH),
    "rgb+segmentation": (ImageChannel.RGB, ImageChannel.SEGMENTATION),
    "rgbd+segmentation": (ImageChannel.RGB, ImageChannel.DEPTH, ImageChannel.SEGMENTATION),
}
"""Each ``obs_mode`` and the image channels it adds to the state, per camera."""

CAMERAS: Final[Mapping[str, CameraSpec]] = {c.name: c for c in (FRONT_CAMERA, WRIST_CAMERA)}
"""Cameras the environment can observe through, by name."""


class _EpisodeView:
    """The checker's view of the robot for one episode; ``detach`` removes the tick listeners the
    checker added, so a reused robot does not keep feeding the last episode's checker."""

    def __init__(self, robot: SimRobot) -> None:
        self._robot = robot
        self._listeners: list[TickListener] = []

    @property
    def description(self) -> RobotDescription:
        return self._robot.description

    def ground_truth_object_poses(self) -> Mapping[str, GroundTruthPose]:
        return self._robot.ground_truth_object_poses()

    def ground_truth_contacts(self) -> tuple[GroundTruthContact, ...]:
        return self._robot.ground_truth_contacts()

    def ground_truth_time_s(self) -> float:
        return self._robot.ground_truth_time_s()

    def add_tick_listener(self, listener: TickListener, every_s: float) -> None:
        self._listeners.append(listener)
        self._robot.add_tick_listener(listener, every_s)

    def remove_tick_listener(self, listener: TickListener) -> None:
        self._listeners = [entry for entry in self._listeners if entry != listener]
        self._robot.remove_tick_listener(listener)

    def detach(self) -> None:
        for listener in self._listeners:
            self._robot.remove_tick_listener(listener)
        self._listeners = []


def _image_size(image_size: Sequence[int]) -> tuple[int, int]:
    size = tuple(image_size)
    if len(size) != 2 or not all(isinstance(n, int | np.integer) and n > 0 for n in size):
        raise InvalidInputError(
            f"image_size must be (height, width) in positive pixels, got {image_size!r}"
        )
    return int(size[0]), int(size[1])


class TabletopEnv(gym.Env):
    """The Franka tabletop as a Gymnasium environment (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}  # noqa: RUF012

    def __init__(
        self,
        scene: str | SceneSpec = "pick-and-place",
        *,
        instruction: str | None = None,
        obs_mode: str = "state",
        camera_names: Sequence[str] = ("front",),
        image_size: Sequence[int] = (240, 320),
        check_success: bool = False,
        sparse_reward: bool = False,
        action_mode: str = "delta",
        step_s: float = 0.05,
        max_delta_m: float = 0.03,
        max_delta_yaw_rad: float = 0.2,
        max_episode_steps: int = 400,
        render_mode: str | None = None,
    ) -> None:
        if action_mode not in ("delta", "absolute"):
            raise InvalidInputError(
                f"action_mode must be 'delta' or 'absolute', got {action_mode!r}"
            )
        if obs_mode not in OBS_MODES:
            raise UnknownNameError(
                f"unknown obs_mode {obs_mode!r}; obs modes: {', '.join(OBS_MODES)}"
            )
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise InvalidInputError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        unknown = [c for c in camera_names if c not in CAMERAS]
        if unknown or not camera_names:
            raise UnknownNameError(
                f"camera_names must name at least one of {', '.join(CAMERAS)}; "
                f"got {list(camera_names)!r}"
            )
        if sparse_reward and not check_success:
            raise InvalidInputError("sparse_reward=True needs check_success=True")
        self._template = scene if isinstance(scene, SceneSpec) else get_scene(scene, 0)
        self.scene_name = self._template.name
        self.instruction = instruction if instruction is not None else default_task(self.scene_name)
        if check_success and checker_for_scene(self.scene_name) is None:
            raise InvalidInputError(
                f"check_success=True, but scene {self.scene_name!r} has no checker; "
                "see langmp.checkers.SCENE_TASKS for the scenes that have one"
            )
        self._builtin = not isinstance(scene, SceneSpec)
        self.check_success = check_success
        self.sparse_reward = sparse_reward
        self.obs_mode = obs_mode
        self._channels = OBS_MODES[obs_mode]
        height, width = _image_size(image_size)
        self.camera_names = tuple(camera_names)
        self.config = WorldConfig(
            cameras=tuple(
                replace(CAMERAS[name], height_px=height, width_px=width)
                for name in self.camera_names
            )
        )
        self.action_mode = action_mode
        self.step_s = step_s
        self.render_mode = render_mode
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
        self.observation_space = self._observation_space(height, width)
        self.robot: SimRobot | None = None
        self._checker: TaskChecker | None = None
        self._view: _EpisodeView | None = None
        self._seed = 0
        self._steps = 0

    def _observation_space(self, height: int, width: int) -> gym.spaces.Dict:
        spaces: dict[str, gym.Space[Any]] = {
            "ee_pose": gym.spaces.Box(
                np.array([-TCP_BOUND_M] * 3 + [-np.pi, 0.0]),
                np.array([TCP_BOUND_M] * 3 + [np.pi, 1.0]),
                dtype=np.float64,
            ),
            "joints": gym.spaces.Box(-JOINT_BOUND_RAD, JOINT_BOUND_RAD, (7,), np.float64),
            "gripper": gym.spaces.Box(0.0, 1.0, (1,), np.float64),
        }
        if self._channels:
            last_object = len(self._template.objects) - 1
            channel_spaces: dict[ImageChannel, gym.Space[Any]] = {
                ImageChannel.RGB: gym.spaces.Box(0, 255, (height, width, 3), np.uint8),
                ImageChannel.DEPTH: gym.spaces.Box(0.0, np.inf, (height, width), np.float32),
                ImageChannel.SEGMENTATION: gym.spaces.Box(
                    -1, last_object, (height, width), np.int32
                ),
            }
            per_camera = gym.spaces.Dict({str(c): channel_spaces[c] for c in self._channels})
            spaces["images"] = gym.spaces.Dict({name: per_camera for name in self.camera_names})
        return gym.spaces.Dict(spaces)

    def _obs(self) -> dict[str, Any]:
        assert self.robot is not None
        pose = self.robot.end_effector_state().pose
        # a function of the state alone: yaw wrapped, closure inside the fingers' soft limits
        pose[YAW] = unwrap_near(float(pose[YAW]), 0.0)
        pose[GRIPPER] = np.clip(pose[GRIPPER], 0.0, 1.0)
        obs: dict[str, Any] = {
            "ee_pose": pose,
            "joints": self.robot.controller.arm_qpos(self.robot.world.data),
            "gripper": np.array([self.robot.commanded_pose()[GRIPPER]]),
        }
        if self._channels:
            obs["images"] = {name: self._images(name) for name in self.camera_names}
        return obs

    def _images(self, camera: str) -> dict[str, NDArray[Any]]:
        assert self.robot is not None
        if self._channels == (ImageChannel.RGB,):
            return {ImageChannel.RGB: self.robot.render_rgb(camera)}
        frame = self.robot.render(camera)
        images: dict[str, NDArray[Any]] = {}
        for channel in self._channels:
            if channel is ImageChannel.RGB:
                images[channel] = frame.rgb
            elif channel is ImageChannel.DEPTH:
                images[channel] = frame.depth_m
            else:
                assert frame.segmentation is not None
                images[channel] = frame.segmentation
        return images

    def _scene(self, seed: int) -> SceneSpec:
        if self._builtin:
            return get_scene(self.scene_name, seed)
        return randomize_poses(self._template, seed)

    def _task_info(self) -> dict[str, Any]:
        return {"instruction": self.instruction, "scene": self.scene_name, "seed": self._seed}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """A new episode: the scene drawn from ``seed`` (else from the environment's generator)."""
        super().reset(seed=seed)
        self._seed = seed if seed is not None else int(self.np_random.integers(0, 2**31 - 1))
        scene = self._scene(self._seed)
        if self._view is not None:
            self._view.detach()
        if self.robot is not None and same_objects(self.robot.world.scene, scene):
            self.robot.reset(scene)
        else:
            if self.robot is not None:
                self.robot.close()
            self.robot = SimRobot(scene, config=self.config, envelope=self.envelope)
        if self.check_success:
            self._view = _EpisodeView(self.robot)
            self._checker = checker_for_scene(self.scene_name)
            assert self._checker is not None
            self._checker.attach(self._view)
        self._steps = 0
        return self._obs(), self._task_info()

    def step(
        self, action: NDArray[Any]
    ) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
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
        info = {**self._task_info(), "contacts": result.contacts, "commanded_target": target}
        terminated, reward = False, 0.0
        if self._checker is not None and self._view is not None:
            check = self._checker.check(self._view)
            info["success"], info["check"] = check.success, check
            terminated = check.success
            reward = float(check.success) if self.sparse_reward else 0.0
        return self._obs(), reward, terminated, truncated, info

    def render(self) -> NDArray[np.uint8] | None:
        """The first camera's RGB image (``render_mode="rgb_array"``)."""
        if self.robot is None or self.render_mode != "rgb_array":
            return None
        return self.robot.render_rgb(self.camera_names[0])

    def close(self) -> None:
        """Release the robot's GL contexts; a later ``reset`` builds a new one."""
        if self.robot is not None:
            self.robot.close()
        self.robot = None
        self._view = None
        self._checker = None


# Registered here too, for ``gymnasium.make(ENV_ID)`` after ``langmp.sim`` was imported before
# Gymnasium (when it did not register).
register()
