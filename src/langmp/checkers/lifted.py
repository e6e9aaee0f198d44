"""Picking checks: the right object is held up off the table at the end, and no other."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot

MIN_LIFT_M: float = 0.05
"""How far above its resting height a picked object must be: clearly off the table, not a
nudge or a tilt (a chip bag's fin, pinched and lifted by 1 cm, is not picked)."""


@dataclass
class LiftedChecker:
    """``obj`` is at least ``min_lift_m`` above where it rested at the start; no object in
    ``others`` (the plausible wrong picks) is lifted by as much."""

    obj: str
    others: tuple[str, ...] = ()
    min_lift_m: float = MIN_LIFT_M
    _rest_z_m: dict[str, float] | None = None

    @property
    def name(self) -> str:
        return f"pick the {self.obj}"

    def attach(self, robot: GroundTruthRobot) -> None:
        poses = robot.ground_truth_object_poses()
        self._rest_z_m = {n: float(poses[n].position_m[2]) for n in (self.obj, *self.others)}

    def _lift_m(self, robot: GroundTruthRobot, name: str) -> float:
        rest = self._rest_z_m or {}
        z = float(robot.ground_truth_object_poses()[name].position_m[2])
        return z - rest.get(name, robot.description.table_height_m)

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        lift = self._lift_m(robot, self.obj)
        metrics = {"lift_m": lift}
        problems: list[str] = []
        found: list[CheckProblem] = []
        if lift < self.min_lift_m:
            problems.append(f"{self.obj} is {lift:.3f} m up (needs >= {self.min_lift_m} m)")
            found.append(CheckProblem(ProblemKind.NOT_LIFTED, self.obj, amount_m=lift))
        for other in self.others:
            other_lift = self._lift_m(robot, other)
            if other_lift >= self.min_lift_m:
                problems.append(f"{other} was picked instead ({other_lift:.3f} m up)")
                found.append(CheckProblem(ProblemKind.WRONG_OBJECT_LIFTED, other))
        if problems:
            return CheckResult(False, "; ".join(problems), metrics, tuple(found))
        return CheckResult(True, f"{self.obj} is held {lift:.3f} m up", metrics)
