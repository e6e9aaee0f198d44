"""What must not change: objects that must stay standing where they were, and objects nothing may
touch (the paper's "no collisions occur"). A bump too light to move an obstacle still fails."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind
from langmp.checkers.touch import TouchWatch

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot

UPRIGHT_MIN_UP_Z: float = 0.9
"""An object stands when its up axis is within about 25 degrees of vertical."""


def is_upright(up_axis: NDArray[np.float64]) -> bool:
    return float(up_axis[2]) >= UPRIGHT_MIN_UP_Z


@dataclass
class Undisturbed:
    """Every object in ``must_stay`` is upright and moved less than ``max_shift_m``; nothing but
    the table ever touched an object in ``must_not_touch``."""

    must_stay: tuple[str, ...] = ()
    must_not_touch: tuple[str, ...] = ()
    max_shift_m: float = 0.03
    _initial: dict[str, NDArray[np.float64]] = field(default_factory=dict, repr=False)
    _touches: TouchWatch | None = field(default=None, repr=False)

    @property
    def name(self) -> str:
        return "nothing disturbed"

    def attach(self, robot: GroundTruthRobot) -> None:
        poses = robot.ground_truth_object_poses()
        self._initial = {n: poses[n].position_m.copy() for n in self.must_stay}
        self._touches = TouchWatch(self.must_not_touch)
        self._touches.attach(robot)

    def restart(self) -> None:
        """The scene was restored to an earlier snapshot: forget touches it undid."""
        if self._touches is not None:
            self._touches.forget_after_now()

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        poses = robot.ground_truth_object_poses()
        problems: list[str] = []
        found: list[CheckProblem] = []
        metrics: dict[str, float] = {}
        touches = self._touches
        for name in self.must_not_touch:
            metrics[f"{name}_touches"] = float(
                sum(t.watched == name for t in touches.touches) if touches else 0
            )
            summary = touches.summary(name) if touches is not None else None
            if summary and touches is not None:
                problems.append(summary)
                found.append(
                    CheckProblem(ProblemKind.TOUCHED, name, others=touches.touched_by(name))
                )
        for name in self.must_stay:
            pose = poses[name]
            if not is_upright(pose.up_axis):
                problems.append(f"{name} was knocked over")
                found.append(CheckProblem(ProblemKind.KNOCKED_OVER, name))
            if name in self._initial:
                shift_xy = pose.position_m[:2] - self._initial[name][:2]
                shift = float(np.linalg.norm(shift_xy))
                metrics[f"{name}_shift_m"] = shift
                if shift > self.max_shift_m:
                    problems.append(f"{name} was pushed {shift:.3f} m")
                    found.append(
                        CheckProblem(
                            ProblemKind.MOVED,
                            name,
                            offset_xy_m=(float(shift_xy[0]), float(shift_xy[1])),
                        )
                    )
        if problems:
            return CheckResult(False, "; ".join(problems), metrics, tuple(found))
        return CheckResult(True, "nothing that must stay was disturbed", metrics)
