"""Moving checks: an object ended near a place, moved a way, or was knocked over.

A place is a scene object, the nearest of a group ("the others") or a point of the table ("the
center of the table"): ``Place``. The moved object must end released and resting (no higher
than it rested, give or take ``RESTING_TOL_M``), and upright when ``upright`` says so.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from langmp.arrays import FloatArray
from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind
from langmp.checkers.undisturbed import is_upright

if TYPE_CHECKING:
    from collections.abc import Mapping

    from langmp.ground_truth import GroundTruthPose, GroundTruthRobot


RESTING_TOL_M: float = 0.03
"""A released object rests within this of its starting height (not held, not on top of
something)."""
KNOCKED_MAX_UP_Z: float = 0.5
"""Knocked over: the up axis is more than 60 degrees from vertical."""


@dataclass(frozen=True)
class Place:
    """Where something should go: the nearest of ``objects``, or the table's center (from the
    robot's description) when ``objects`` is empty; ``words`` is how a person names it ("the
    pear", "the others", "the center of the table")."""

    words: str
    objects: tuple[str, ...] = ()

    def nearest_xy_m(
        self, robot: GroundTruthRobot, poses: Mapping[str, GroundTruthPose], xy: FloatArray
    ) -> FloatArray:
        if not self.objects:
            return np.asarray(robot.description.table_center_xy_m, dtype=np.float64)
        points = [poses[n].position_m[:2] for n in self.objects]
        return np.asarray(min(points, key=lambda p: float(np.linalg.norm(p - xy))))


def _resting_problems(
    obj: str, pose: GroundTruthPose, rest_z_m: float, upright: bool
) -> list[tuple[str, CheckProblem]]:
    found = []
    height = float(pose.position_m[2]) - rest_z_m
    if height > RESTING_TOL_M:
        found.append(
            (
                f"{obj} is {height:.3f} m above where it rested, not released on the table",
                CheckProblem(ProblemKind.NOT_RESTING, obj, amount_m=height),
            )
        )
    if upright and not is_upright(pose.up_axis):
        found.append((f"{obj} tipped over", CheckProblem(ProblemKind.KNOCKED_OVER, obj)))
    return found


@dataclass
class NearChecker:
    """``obj`` ends resting with its center within ``max_distance_m`` of ``place`` and, when
    ``min_approach_m`` > 0, at least that much closer to it than at the start ("towards")."""

    obj: str
    place: Place
    max_distance_m: float
    min_approach_m: float = 0.0
    upright: bool = False
    _start_distance_m: float = field(default=float("nan"), repr=False)
    _rest_z_m: float = field(default=0.0, repr=False)

    @property
    def name(self) -> str:
        return f"{self.obj} near {self.place.words}"

    def _distance_m(self, robot: GroundTruthRobot) -> tuple[float, FloatArray]:
        poses = robot.ground_truth_object_poses()
        xy = poses[self.obj].position_m[:2]
        offset = xy - self.place.nearest_xy_m(robot, poses, xy)
        return float(np.linalg.norm(offset)), offset

    def attach(self, robot: GroundTruthRobot) -> None:
        poses = robot.ground_truth_object_poses()
        self._start_distance_m, _ = self._distance_m(robot)
        self._rest_z_m = float(poses[self.obj].position_m[2])

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        poses = robot.ground_truth_object_poses()
        distance, offset = self._distance_m(robot)
        approach = self._start_distance_m - distance
        metrics = {"distance_m": distance, "approach_m": approach}
        problems = _resting_problems(self.obj, poses[self.obj], self._rest_z_m, self.upright)
        if distance > self.max_distance_m:
            problems.append(
                (
                    f"{self.obj} is {distance:.3f} m from {self.place.words} "
                    f"(needs <= {self.max_distance_m} m)",
                    CheckProblem(
                        ProblemKind.OFF_TARGET,
                        self.obj,
                        self.place.objects[0] if len(self.place.objects) == 1 else self.place.words,
                        offset_xy_m=(float(offset[0]), float(offset[1])),
                    ),
                )
            )
        if approach < self.min_approach_m:
            problems.append(
                (
                    f"{self.obj} came only {approach:.3f} m closer to {self.place.words} "
                    f"(needs {self.min_approach_m} m)",
                    CheckProblem(ProblemKind.SHORT_MOVE, self.obj, amount_m=approach),
                )
            )
        return CheckResult.of(
            problems, metrics, f"{self.obj} is {distance:.3f} m from {self.place.words}"
        )


@dataclass
class MovedChecker:
    """``obj`` moved at least ``min_distance_m`` along ``direction_xy`` (a unit vector in the
    base frame) and ends resting; sideways drift may not exceed the progress made."""

    obj: str
    direction_xy: tuple[float, float]
    direction_words: str
    min_distance_m: float = 0.08
    upright: bool = False
    _start_xy_m: FloatArray = field(default_factory=lambda: np.zeros(2), repr=False)
    _rest_z_m: float = field(default=0.0, repr=False)

    @property
    def name(self) -> str:
        return f"{self.obj} moved {self.direction_words}"

    def attach(self, robot: GroundTruthRobot) -> None:
        pose = robot.ground_truth_object_poses()[self.obj]
        self._start_xy_m = pose.position_m[:2].copy()
        self._rest_z_m = float(pose.position_m[2])

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        pose = robot.ground_truth_object_poses()[self.obj]
        shift = pose.position_m[:2] - self._start_xy_m
        unit = np.asarray(self.direction_xy, dtype=np.float64)
        along = float(shift @ unit)
        across = abs(float(shift[0] * unit[1] - shift[1] * unit[0]))
        metrics = {"moved_along_m": along, "moved_across_m": across}
        problems = _resting_problems(self.obj, pose, self._rest_z_m, self.upright)
        if along < self.min_distance_m or across > max(along, 0.0):
            problems.append(
                (
                    f"{self.obj} moved {along:.3f} m {self.direction_words} and {across:.3f} m "
                    f"sideways (needs >= {self.min_distance_m} m {self.direction_words}, "
                    "mostly that way)",
                    CheckProblem(
                        ProblemKind.SHORT_MOVE,
                        self.obj,
                        amount_m=along,
                        offset_xy_m=(float(shift[0]), float(shift[1])),
                    ),
                )
            )
        return CheckResult.of(
            problems, metrics, f"{self.obj} moved {along:.3f} m {self.direction_words}"
        )


@dataclass
class KnockedOverChecker:
    """``obj`` lies on its side at the end (its up axis more than 60 degrees from vertical)."""

    obj: str

    @property
    def name(self) -> str:
        return f"knock over the {self.obj}"

    def attach(self, robot: GroundTruthRobot) -> None:
        del robot

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        up_z = float(robot.ground_truth_object_poses()[self.obj].up_axis[2])
        metrics = {"up_z": up_z}
        if up_z > KNOCKED_MAX_UP_Z:
            return CheckResult(
                False,
                f"{self.obj} still stands (up axis {np.degrees(np.arccos(min(up_z, 1.0))):.0f} "
                "degrees from vertical)",
                metrics,
                (CheckProblem(ProblemKind.STILL_STANDING, self.obj),),
            )
        return CheckResult(True, f"{self.obj} lies on its side", metrics)
