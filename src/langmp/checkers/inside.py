"""Container checks: an object ends resting in a container (the apple in the bowl, the ball in
the cup), or taken out of one and resting on the table beside it.

Where the object rests is read from its center and the contacts active at the end: what holds it
up, and whether the robot still touches it (held, not released). A ball balanced on the cup's
rim, or an apple held down in the bowl, is not in it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind
from langmp.checkers.touch import RESTING_ON

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot


def _touching(robot: GroundTruthRobot, obj: str) -> set[str]:
    """The entities in contact with ``obj`` now."""
    pairs = ((c.entity_a, c.entity_b) for c in robot.ground_truth_contacts())
    return {b if a == obj else a for a, b in pairs if obj in (a, b)}


def _held_by(robot: GroundTruthRobot, touching: set[str]) -> set[str]:
    """Those of ``touching`` that are neither scene objects nor the table: robot links."""
    objects = set(robot.ground_truth_object_poses())
    return {t for t in touching if t not in objects and t not in RESTING_ON}


def _released(obj: str, held_by: set[str]) -> list[tuple[str, CheckProblem]]:
    if not held_by:
        return []
    return [
        (
            f"{obj} is still held (touched by {', '.join(sorted(held_by))}), not released",
            CheckProblem(ProblemKind.NOT_RESTING, obj, others=tuple(sorted(held_by))),
        )
    ]


@dataclass(frozen=True)
class InsideChecker:
    """``obj`` rests in ``container``: its center within ``inner_radius_m`` of the container's
    axis and below ``rim_height_m`` above its base, touching the container and not the table,
    and released (no robot link touches it)."""

    obj: str
    container: str
    inner_radius_m: float
    rim_height_m: float

    @property
    def name(self) -> str:
        return f"{self.obj} in the {self.container}"

    def attach(self, robot: GroundTruthRobot) -> None:
        del robot

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        poses = robot.ground_truth_object_poses()
        here, container = poses[self.obj].position_m, poses[self.container].position_m
        offset_xy = here[:2] - container[:2]
        offset = float(np.linalg.norm(offset_xy))
        height = float(here[2] - container[2])
        touching = _touching(robot, self.obj)
        metrics = {"offset_m": offset, "height_in_container_m": height}
        problems: list[tuple[str, CheckProblem]] = []
        if offset > self.inner_radius_m or "table" in touching:
            problems.append(
                (
                    f"{self.obj} is {offset:.3f} m from the {self.container}'s axis, not in it "
                    f"(needs <= {self.inner_radius_m:.3f} m)",
                    CheckProblem(
                        ProblemKind.OFF_TARGET,
                        self.obj,
                        self.container,
                        offset_xy_m=(float(offset_xy[0]), float(offset_xy[1])),
                    ),
                )
            )
        elif height > self.rim_height_m or self.container not in touching:
            problems.append(
                (
                    f"{self.obj} is {height:.3f} m above the {self.container}'s base, not "
                    f"resting in it (its rim is at {self.rim_height_m:.3f} m)",
                    CheckProblem(
                        ProblemKind.NOT_RESTING,
                        self.obj,
                        amount_m=float(here[2]) - robot.description.table_height_m,
                    ),
                )
            )
        problems += _released(self.obj, _held_by(robot, touching))
        return CheckResult.of(
            problems, metrics, f"{self.obj} rests in the {self.container} ({offset:.3f} m off axis)"
        )


@dataclass(frozen=True)
class OutOfChecker:
    """``obj`` rests on the table outside ``container``: its center farther than
    ``radius_m`` from the container's axis, touching the table and not the container's inside,
    and released."""

    obj: str
    container: str
    radius_m: float

    @property
    def name(self) -> str:
        return f"{self.obj} out of the {self.container}"

    def attach(self, robot: GroundTruthRobot) -> None:
        del robot

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        poses = robot.ground_truth_object_poses()
        here, container = poses[self.obj].position_m, poses[self.container].position_m
        offset = float(np.linalg.norm(here[:2] - container[:2]))
        touching = _touching(robot, self.obj)
        metrics = {"offset_m": offset}
        problems: list[tuple[str, CheckProblem]] = []
        if offset <= self.radius_m or "table" not in touching:
            where = f"in the {self.container}" if offset <= self.radius_m else "not on the table"
            problems.append(
                (
                    f"{self.obj} is {where} ({offset:.3f} m from the {self.container}'s axis), "
                    "not resting on the table beside it",
                    CheckProblem(
                        ProblemKind.NOT_RESTING,
                        self.obj,
                        self.container,
                        amount_m=float(here[2]) - robot.description.table_height_m,
                    ),
                )
            )
        problems += _released(self.obj, _held_by(robot, touching))
        return CheckResult.of(
            problems,
            metrics,
            f"{self.obj} rests on the table {offset:.3f} m from the {self.container}'s axis",
        )
