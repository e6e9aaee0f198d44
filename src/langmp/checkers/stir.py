"""Stirring check: the spoon's bowl went around inside the mug, about the mug's axis.

A tick listener samples the true poses (checker-only ground truth): while the bowl's centre is
inside the cavity (within its radius of the axis, below the rim) the angle it turns about the
axis adds up; leaving the cavity breaks the stroke. Samples are timestamped with the simulated
time, so after ``SimRobot.restore`` ``restart`` drops only the stirring the restore undid (as
``WipeChecker`` does).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind
from langmp.ground_truth import quat_to_matrix

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthPose, GroundTruthRobot


@dataclass(frozen=True)
class StirSample:
    """The bowl inside the cavity at ``time_s``; ``turn_rad`` is the signed angle about the axis
    since the previous sample, if that one was inside too (0 when the stroke just began)."""

    time_s: float
    angle_rad: float
    turn_rad: float


def _in_frame(pose: GroundTruthPose, local_m: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(pose.position_m + quat_to_matrix(pose.quat_wxyz) @ local_m)


@dataclass
class StirChecker:
    """``tool_point_m`` is the bowl's centre in the tool's frame, ``axis_xy_m`` the cavity's
    centre in the container's frame; ``min_turns`` full turns of the bowl about the axis."""

    tool: str
    container: str
    tool_point_m: tuple[float, float, float]
    axis_xy_m: tuple[float, float]
    inner_radius_m: float
    rim_m: float
    min_turns: float = 1.0
    sample_s: float = 0.02
    _samples: list[StirSample] = field(default_factory=list, repr=False)
    _last: float | None = field(default=None, repr=False)
    _robot: GroundTruthRobot | None = field(default=None, repr=False)

    @property
    def name(self) -> str:
        return f"stir the {self.container} with the {self.tool}"

    @property
    def turns(self) -> float:
        """Net turns of the bowl about the axis so far (either way round)."""
        return abs(sum(s.turn_rad for s in self._samples)) / (2 * np.pi)

    def attach(self, robot: GroundTruthRobot) -> None:
        self._robot = robot
        self._last = None
        self._samples = []
        robot.add_tick_listener(self._sample, self.sample_s)

    def _sample(self, robot: GroundTruthRobot) -> None:
        poses = robot.ground_truth_object_poses()
        bowl = _in_frame(poses[self.tool], np.asarray(self.tool_point_m))
        container = poses[self.container]
        axis = _in_frame(container, np.array([*self.axis_xy_m, 0.0]))
        offset = bowl[:2] - axis[:2]
        height = float(bowl[2] - axis[2])
        if float(np.linalg.norm(offset)) > self.inner_radius_m or not 0.0 < height < self.rim_m:
            self._last = None
            return
        angle = float(np.arctan2(offset[1], offset[0]))
        turn = 0.0 if self._last is None else float(np.angle(np.exp(1j * (angle - self._last))))
        self._samples.append(StirSample(robot.ground_truth_time_s(), angle, turn))
        self._last = angle

    def restart(self) -> None:
        """The scene was restored to an earlier snapshot: forget the stirring it undid."""
        self._last = None
        if self._robot is None:
            self._samples = []
            return
        now = self._robot.ground_truth_time_s()
        self._samples = [s for s in self._samples if s.time_s <= now]

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        turns = self.turns
        metrics = {"stir_turns": turns, "stir_samples_inside": float(len(self._samples))}
        if turns < self.min_turns:
            return CheckResult(
                False,
                f"the {self.tool}'s bowl went {turns:.2f} turns around inside the "
                f"{self.container} (needs {self.min_turns:g})",
                metrics,
                (
                    CheckProblem(
                        ProblemKind.TOO_LITTLE_STIRRING, self.tool, self.container, amount_m=turns
                    ),
                ),
            )
        return CheckResult(
            True,
            f"the {self.tool} stirred {turns:.2f} turns around inside the {self.container}",
            metrics,
        )
