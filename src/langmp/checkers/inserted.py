"""Insertion and hanging checks: an object ended in a fixture's slot, or hangs from its bar,
released, with the gripper away.

What holds the object is read from the contacts (checker-only ground truth): a slice let go
across a slot lies on the toaster's top, not in it; a shirt on the bar touches the hanger and
nothing else, neither the table nor a finger.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind
from langmp.checkers.touch import RESTING_ON

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot


def touching(robot: GroundTruthRobot, name: str) -> frozenset[str]:
    """The entities touching ``name`` now."""
    found = set()
    for contact in robot.ground_truth_contacts():
        if contact.entity_a == name:
            found.add(contact.entity_b)
        elif contact.entity_b == name:
            found.add(contact.entity_a)
    return frozenset(found)


def robot_links_touching(robot: GroundTruthRobot, name: str) -> tuple[str, ...]:
    """Robot links touching ``name`` now (anything that is neither a scene object nor the table):
    the object is still held, or leans on the hand."""
    objects = set(robot.ground_truth_object_poses())
    return tuple(sorted(e for e in touching(robot, name) if e not in objects | RESTING_ON))


def _held_problem(robot: GroundTruthRobot, obj: str) -> list[tuple[str, CheckProblem]]:
    links = robot_links_touching(robot, obj)
    if not links:
        return []
    height = float(robot.ground_truth_object_poses()[obj].position_m[2])
    return [
        (
            f"{obj} is still touched by {', '.join(links)}, not released",
            CheckProblem(ProblemKind.NOT_RESTING, obj, amount_m=height),
        )
    ]


@dataclass(frozen=True)
class InSlotChecker:
    """``obj`` ends inside ``container``'s slot, released: its footprint center within the slot
    (``slot_half_m``: half length along the container's x, half width along its y, from its
    center) and its bottom at least ``min_depth_m`` below the container's top."""

    obj: str
    container: str
    slot_half_m: tuple[float, float]
    container_height_m: float
    min_depth_m: float

    @property
    def name(self) -> str:
        return f"{self.obj} in the {self.container}"

    def attach(self, robot: GroundTruthRobot) -> None:
        pass

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        poses = robot.ground_truth_object_poses()
        moved, holder = poses[self.obj], poses[self.container]
        offset = moved.position_m[:2] - holder.position_m[:2]
        c, s = np.cos(holder.yaw_rad), np.sin(holder.yaw_rad)
        along, across = float(c * offset[0] + s * offset[1]), float(-s * offset[0] + c * offset[1])
        top_z = float(holder.position_m[2]) + self.container_height_m
        depth = top_z - float(moved.position_m[2])
        metrics = {"slot_along_m": along, "slot_across_m": across, "depth_m": depth}
        problems = []
        if abs(along) > self.slot_half_m[0] or abs(across) > self.slot_half_m[1]:
            problems.append(
                (
                    f"{self.obj} is {float(np.linalg.norm(offset)):.3f} m from the "
                    f"{self.container}'s center, outside its slot ({along:+.3f} m along it, "
                    f"{across:+.3f} m across)",
                    CheckProblem(
                        ProblemKind.OFF_TARGET,
                        self.obj,
                        self.container,
                        offset_xy_m=(float(offset[0]), float(offset[1])),
                    ),
                )
            )
        elif depth < self.min_depth_m:
            problems.append(
                (
                    f"{self.obj}'s bottom is only {depth:.3f} m below the {self.container}'s top "
                    f"(needs >= {self.min_depth_m:.3f}): it lies on it, not in the slot",
                    CheckProblem(
                        ProblemKind.NOT_RESTING,
                        self.obj,
                        self.container,
                        amount_m=float(moved.position_m[2]) - robot.description.table_height_m,
                    ),
                )
            )
        problems.extend(_held_problem(robot, self.obj))
        return CheckResult.of(problems, metrics, f"{self.obj} is {depth:.3f} m down the slot")


@dataclass(frozen=True)
class HangingChecker:
    """``obj`` hangs from ``support``: it touches the support, neither the table nor anything
    else in the scene, and no robot link (released, the gripper away)."""

    obj: str
    support: str

    @property
    def name(self) -> str:
        return f"{self.obj} hangs from the {self.support}"

    def attach(self, robot: GroundTruthRobot) -> None:
        pass

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        poses = robot.ground_truth_object_poses()
        touches = touching(robot, self.obj)
        objects = set(poses)
        leans_on = sorted(e for e in touches if e in objects | RESTING_ON and e != self.support)
        height = float(poses[self.obj].position_m[2]) - robot.description.table_height_m
        metrics = {"height_m": height, "on_support": float(self.support in touches)}
        problems = []
        if self.support not in touches or leans_on:
            offset = poses[self.obj].position_m[:2] - poses[self.support].position_m[:2]
            where = f"lies on {', '.join(leans_on)}" if leans_on else "does not touch it"
            problems.append(
                (
                    f"{self.obj} does not hang from the {self.support}: it {where}",
                    CheckProblem(
                        ProblemKind.OFF_TARGET,
                        self.obj,
                        self.support,
                        offset_xy_m=(float(offset[0]), float(offset[1])),
                    ),
                )
            )
        problems.extend(_held_problem(robot, self.obj))
        return CheckResult.of(problems, metrics, f"{self.obj} hangs from the {self.support}")
