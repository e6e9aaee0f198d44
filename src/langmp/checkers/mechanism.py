"""Mechanism checks: an articulated object's joint has gone far enough (a plug pulled out of its
socket, a cap turned off its thread and lifted), read from the simulator's joint ground truth."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind, Progress
from langmp.errors import InvalidInputError

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot


@runtime_checkable
class JointGroundTruth(Protocol):
    """A robot whose simulator reports the position of an object's joint (``SimRobot``)."""

    def ground_truth_joint_value(self, joint: str) -> float: ...


def joint_value(robot: GroundTruthRobot, joint: str) -> float:
    if not isinstance(robot, JointGroundTruth):
        raise InvalidInputError(
            f"checking joint {joint!r} needs a simulator that reports object joints "
            f"(the MuJoCo SimRobot); {type(robot).__name__} does not"
        )
    return robot.ground_truth_joint_value(joint)


@dataclass(frozen=True)
class JointReached:
    """``joint`` of ``obj`` is at least ``min_value`` (m for a slide, rad for a hinge) at the end;
    ``done`` words what that means ("pulled out of its socket")."""

    obj: str
    joint: str
    min_value: float
    done: str
    unit: str = "m"

    @property
    def name(self) -> str:
        return f"{self.obj} {self.done}"

    def attach(self, robot: GroundTruthRobot) -> None:
        joint_value(robot, self.joint)  # refuse a robot without joints before the run

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        value = joint_value(robot, self.joint)
        metrics = {self.joint: value}
        if value >= self.min_value:
            return CheckResult(True, f"{self.obj} {self.done} ({value:.3f} {self.unit})", metrics)
        problem = CheckProblem(
            ProblemKind.NOT_DONE,
            self.obj,
            amount_m=self.min_value - value,
            progress=Progress(self.done, value, self.min_value, self.unit),
        )
        return CheckResult(
            False,
            f"{self.obj} is not {self.done}: {self.joint} at {value:.3f} {self.unit} "
            f"(needs >= {self.min_value:.3f} {self.unit})",
            metrics,
            (problem,),
        )
