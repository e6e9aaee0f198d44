"""pi-0.5 (or any openpi policy) driving the robot: observe, query, execute a chunk, repeat.

Every chunk becomes a ``CartesianTrajectory`` that the robot admits through its safety envelope
and tracks under its watchdog, as a DMP's would. The loop runs until ``time_limit_s`` of robot
time; the task's checker, not the policy, then says whether the task was done.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from langmp.baselines.openpi.client import PolicyClient
from langmp.baselines.openpi.libero import (
    REPLAN_STEPS,
    action_chunk,
    chunk_poses,
    chunk_trajectory,
    libero_observation,
)
from langmp.constants import GRIPPER
from langmp.errors import InvalidInputError
from langmp.robot import ExecutionResult, Robot
from langmp.safety import EnvelopeViolationError


@dataclass(frozen=True)
class OpenpiConfig:
    """``camera`` and ``wrist_camera`` feed the two LIBERO views; ``replan_steps`` actions run
    from each chunk; the episode ends after ``time_limit_s`` of robot time."""

    time_limit_s: float = 60.0
    replan_steps: int = REPLAN_STEPS
    camera: str = "front"
    wrist_camera: str | None = "wrist"

    def __post_init__(self) -> None:
        if not self.time_limit_s > 0:
            raise InvalidInputError(f"time_limit_s must be > 0, got {self.time_limit_s}")
        if self.replan_steps < 1:
            raise InvalidInputError(f"replan_steps must be >= 1, got {self.replan_steps}")


@dataclass(frozen=True)
class OpenpiOutcome:
    """What ran: one ``ExecutionResult`` per executed chunk; ``error`` says why the loop stopped
    before the time limit (an envelope refusal, an abort), else None."""

    results: tuple[ExecutionResult, ...] = field(repr=False)
    chunks_received: int
    error: str | None
    time_s: float


def run_openpi(
    robot: Robot[Any], instruction: str, client: PolicyClient, config: OpenpiConfig
) -> OpenpiOutcome:
    """Drive ``robot`` with ``client``'s chunks until the time limit, a refusal or an abort.

    ``PolicyServerError`` (server down, slow, malformed chunk) propagates: the robot has not
    moved on that chunk.
    """
    results: list[ExecutionResult] = []
    start_s = robot.observe().time_s
    received = 0
    while True:
        observation = robot.observe()
        if observation.time_s - start_s >= config.time_limit_s:
            return OpenpiOutcome(tuple(results), received, None, observation.time_s)
        request = libero_observation(
            observation, instruction, camera=config.camera, wrist_camera=config.wrist_camera
        )
        actions = action_chunk(client.infer(request))
        received += 1
        start = observation.end_effector.pose.copy()
        start[GRIPPER] = observation.end_effector.gripper_command
        poses = chunk_poses(actions[: config.replan_steps], start)
        trajectory = chunk_trajectory(
            poses, robot.control_rate_hz, observation.end_effector.velocity
        )
        try:
            result = robot.execute(trajectory)
        except EnvelopeViolationError as error:
            return OpenpiOutcome(
                tuple(results), received, f"chunk {received} refused: {error}", observation.time_s
            )
        results.append(result)
        if not result.completed:
            return OpenpiOutcome(
                tuple(results),
                received,
                f"chunk {received} aborted: {result.aborted_reason}",
                robot.observe().time_s,
            )
