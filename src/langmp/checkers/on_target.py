"""Pick and place checks: an object rests on a target, released, and obstacles stayed put.

Obstacles in ``must_not_touch`` must also never be touched, by the arm or by anything it
carries: the paper's "no collisions occur". A bump too light to move the obstacle still fails.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind
from langmp.checkers.touch import TouchWatch

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot


@dataclass
class ObjectOnTargetChecker:
    """``obj`` rests on ``target``: its center within ``target_radius_m`` of the target's center
    horizontally, no higher than ``max_height_m`` above the table (resting, not held), every
    object in ``must_stay`` upright and moved less than ``max_obstacle_shift_m``, and nothing but
    the table ever touched an object in ``must_not_touch``."""

    obj: str
    target: str
    target_radius_m: float
    max_height_m: float = 0.06
    must_stay: tuple[str, ...] = ()
    max_obstacle_shift_m: float = 0.03
    must_not_touch: tuple[str, ...] = ()
    _initial: dict[str, NDArray[np.float64]] = field(default_factory=dict, repr=False)
    _touches: TouchWatch | None = field(default=None, repr=False)

    @property
    def name(self) -> str:
        return f"{self.obj} on {self.target}"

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
        moved, target = poses[self.obj], poses[self.target]
        offset = float(np.linalg.norm(moved.position_m[:2] - target.position_m[:2]))
        height = float(moved.position_m[2]) - robot.description.table_height_m
        metrics = {"offset_m": offset, "height_m": height}
        problems: list[str] = []
        found: list[CheckProblem] = []
        if offset > self.target_radius_m:
            problems.append(
                f"{self.obj} is {offset:.3f} m from the {self.target}'s center "
                f"(needs <= {self.target_radius_m:.3f})"
            )
            dx, dy = (float(v) for v in moved.position_m[:2] - target.position_m[:2])
            found.append(
                CheckProblem(ProblemKind.OFF_TARGET, self.obj, self.target, offset_xy_m=(dx, dy))
            )
        if height > self.max_height_m:
            problems.append(
                f"{self.obj} is {height:.3f} m above the table, not resting "
                f"(<= {self.max_height_m})"
            )
            found.append(CheckProblem(ProblemKind.NOT_RESTING, self.obj, amount_m=height))
        initial = self._initial
        for name in self.must_not_touch:
            touched = self._touches.summary(name) if self._touches is not None else None
            metrics[f"{name}_touches"] = float(
                sum(t.watched == name for t in self._touches.touches) if self._touches else 0
            )
            if touched and self._touches is not None:
                problems.append(touched)
                found.append(
                    CheckProblem(ProblemKind.TOUCHED, name, others=self._touches.touched_by(name))
                )
        for name in self.must_stay:
            pose = poses[name]
            if float(pose.up_axis[2]) < 0.9:
                problems.append(f"{name} was knocked over")
                found.append(CheckProblem(ProblemKind.KNOCKED_OVER, name))
            if name in initial:
                shift_xy = pose.position_m[:2] - initial[name][:2]
                shift = float(np.linalg.norm(shift_xy))
                metrics[f"{name}_shift_m"] = shift
                if shift > self.max_obstacle_shift_m:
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
        return CheckResult(
            True, f"{self.obj} rests on the {self.target} ({offset:.3f} m from its center)", metrics
        )
