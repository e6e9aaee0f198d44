"""Frames of one simulated episode at a fixed rate of simulated time, for a demonstration.

A tick listener on ``SimRobot`` samples the front camera, the LIBERO-layout state and the
commanded TCP pose every ``1/fps`` s of simulated time. When Algorithm 1 (or TrajGen) restores
a snapshot to refine a subtask, simulated time goes back: the frames of the undone branch are
dropped, so the demonstration is the motion the checker finally scored.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray

from langmp.baselines.openpi.libero import libero_state_of
from langmp.errors import InvalidInputError
from langmp.sim import SimRobot

STATE_NAMES: Final = ("x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad", "finger_m", "-finger_m")
"""``observation.state``: openpi's LIBERO layout (``langmp.baselines.openpi.libero``)."""
ACTION_NAMES: Final = ("x_m", "y_m", "z_m", "yaw_rad", "gripper_closure")
"""``action``: the TCP pose the controller commanded at the next frame (base frame)."""
MAX_FPS: Final = 100.0


@dataclass(frozen=True)
class EpisodeFrames:
    """One episode's samples, row ``i`` at ``times_s[i]`` (simulated, from the first frame).

    ``images``: (N, H, W, 3) uint8 of ``camera``; ``states``: (N, 8) float32 LIBERO state;
    ``actions``: (N, 5) float32, row ``i`` the commanded pose of frame ``i + 1`` (the last
    row repeats the last command: the arm holds).
    """

    camera: str
    fps: int
    times_s: NDArray[np.float64]
    images: NDArray[np.uint8]
    states: NDArray[np.float32]
    actions: NDArray[np.float32]

    def __post_init__(self) -> None:
        n = len(self.times_s)
        shapes = {
            "images": (self.images.ndim == 4 and self.images.shape[3] == 3, self.images.shape),
            "states": (self.states.shape[1:] == (len(STATE_NAMES),), self.states.shape),
            "actions": (self.actions.shape[1:] == (len(ACTION_NAMES),), self.actions.shape),
        }
        bad = [f"{k} {s}" for k, (ok, s) in shapes.items() if not ok]
        lengths = {len(self.images), len(self.states), len(self.actions)}
        if n < 1 or bad or lengths != {n}:
            raise InvalidInputError(
                f"episode frames must share one length >= 1 with images (N, H, W, 3), states "
                f"(N, 8), actions (N, 5); got {n} times, " + ", ".join(bad or [str(lengths)])
            )

    def __len__(self) -> int:
        return len(self.times_s)


class FrameSampler:
    """Samples ``robot`` every ``1/fps`` s of simulated time once attached (``attach``)."""

    def __init__(self, fps: float, camera: str = "front") -> None:
        if not (0 < fps <= MAX_FPS and float(fps).is_integer()):
            raise InvalidInputError(
                f"--fps must be a whole number of frames per second in 1..{MAX_FPS:g} (LeRobot "
                f"stores an integer rate), got {fps}"
            )
        self.fps = int(fps)
        self.camera = camera
        self._times: list[float] = []
        self._images: list[NDArray[np.uint8]] = []
        self._states: list[NDArray[np.float32]] = []
        self._commands: list[NDArray[np.float64]] = []
        self._start_s = 0.0
        self._last_seen_s = 0.0

    def attach(self, robot: SimRobot) -> None:
        """Take the first frame now, then listen at every control tick."""
        if self.camera not in robot.camera_names:
            raise InvalidInputError(
                f"no camera {self.camera!r} on this robot; cameras: {', '.join(robot.camera_names)}"
            )
        self._start_s = self._last_seen_s = robot.ground_truth_time_s()
        self._sample(robot, self._start_s)
        robot.add_tick_listener(self._tick, every_s=1.0 / robot.control_rate_hz)

    def _tick(self, robot: SimRobot) -> None:
        now_s = robot.ground_truth_time_s()
        half_tick_s = 0.5 / robot.control_rate_hz
        if now_s < self._last_seen_s - half_tick_s:  # a snapshot was restored
            while self._times and self._times[-1] > now_s - half_tick_s:
                for column in (self._times, self._images, self._states, self._commands):
                    column.pop()
        self._last_seen_s = now_s
        next_s = self._start_s + len(self._times) / self.fps
        if now_s >= next_s - half_tick_s:
            self._sample(robot, now_s)

    def _sample(self, robot: SimRobot, now_s: float) -> None:
        self._times.append(now_s)
        self._images.append(robot.render_rgb(self.camera))
        self._states.append(libero_state_of(robot.end_effector_state()))
        self._commands.append(robot.commanded_pose())

    def frames(self) -> EpisodeFrames:
        """What was sampled, with each frame's action the next frame's command."""
        commands = np.array(self._commands, dtype=np.float64).reshape(-1, len(ACTION_NAMES))
        actions = np.vstack([commands[1:], commands[-1:]]) if len(commands) else commands
        return EpisodeFrames(
            camera=self.camera,
            fps=self.fps,
            times_s=np.array(self._times) - self._start_s,
            images=np.array(self._images, dtype=np.uint8),
            states=np.array(self._states, dtype=np.float32).reshape(-1, len(STATE_NAMES)),
            actions=actions.astype(np.float32),
        )
