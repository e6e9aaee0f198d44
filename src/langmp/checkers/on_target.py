"""Pick and place checks: an object rests on (or in) a target, released, and obstacles stayed
put and untouched (``Undisturbed``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind
from langmp.checkers.undisturbed import Undisturbed

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot


@dataclass
class ObjectOnTargetChecker:
    """``obj`` rests on (or in) ``target``: its center within ``target_radius_m`` of the
    target's center horizontally, no higher than ``max_height_m`` above the table (resting, not
    held), and, through ``Undisturbed``, every object in ``must_stay`` upright and moved less
    than ``max_obstacle_shift_m`` and nothing but the table ever touched ``must_not_touch``."""

    obj: str
    target: str
    target_radius_m: float
    max_height_m: float = 0.06
    must_stay: tuple[str, ...] = ()
    max_obstacle_shift_m: float = 0.03
    must_not_touch: tuple[str, ...] = ()
    _undisturbed: Undisturbed = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._undisturbed = Undisturbed(
            self.must_stay, self.must_not_touch, self.max_obstacle_shift_m
        )

    @property
    def name(self) -> str:
        return f"{self.obj} on {self.target}"

    def attach(self, robot: GroundTruthRobot) -> None:
        self._undisturbed.attach(robot)

    def restart(self) -> None:
        """The scene was restored to an earlier snapshot: forget touches it undid."""
        self._undisturbed.restart()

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
        undisturbed = self._undisturbed.check(robot)
        metrics.update(undisturbed.metrics)
        if not undisturbed.success:
            problems.append(undisturbed.details)
            found.extend(undisturbed.problems)
        if problems:
            return CheckResult(False, "; ".join(problems), metrics, tuple(found))
        return CheckResult(
            True, f"{self.obj} rests on the {self.target} ({offset:.3f} m from its center)", metrics
        )
