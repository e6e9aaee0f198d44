"""The CALVIN-style desk's task oracle: what changed between the start of a subtask (``attach``)
and its end (``check``), read from the simulator, as CALVIN's ``Tasks`` compares its start and
end infos: a joint moved far enough one way, a light turned on or off, a block turned about z,
a block resting in the drawer or on another block.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from langmp.angles import unwrap_near
from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind, Progress
from langmp.checkers.inside import _held_by, _released, _touching
from langmp.checkers.mechanism import joint_value
from langmp.errors import InvalidInputError

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot


@runtime_checkable
class LightGroundTruth(Protocol):
    """A robot whose simulator reports the desk's lights (``SimRobot``)."""

    def ground_truth_light_on(self, light: str) -> bool: ...


def light_on(robot: GroundTruthRobot, light: str) -> bool:
    if not isinstance(robot, LightGroundTruth):
        raise InvalidInputError(
            f"checking the {light} needs a simulator that reports the desk's lights "
            f"(the MuJoCo SimRobot); {type(robot).__name__} does not"
        )
    return robot.ground_truth_light_on(light)


@dataclass
class JointMoved:
    """``joint`` of ``obj`` moved by at least ``min_change`` (m; negative: at least that much the
    other way) from where it was at the start: CALVIN's ``move_door_rel``."""

    obj: str
    joint: str
    min_change: float
    done: str
    _start: float = field(default=float("nan"), repr=False)

    @property
    def name(self) -> str:
        return f"{self.obj} {self.done}"

    def attach(self, robot: GroundTruthRobot) -> None:
        self._start = joint_value(robot, self.joint)

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        value = joint_value(robot, self.joint)
        change = value - self._start
        metrics = {self.joint: value, "change_m": change}
        needed = abs(self.min_change)
        made = change if self.min_change > 0 else -change
        if made >= needed:
            return CheckResult(True, f"{self.obj} {self.done} ({made:.3f} m)", metrics)
        return CheckResult(
            False,
            f"{self.obj} is not {self.done}: it moved {made:.3f} m that way (needs >= "
            f"{needed:.3f} m)",
            metrics,
            (
                CheckProblem(
                    ProblemKind.NOT_DONE,
                    self.obj,
                    amount_m=needed - made,
                    progress=Progress(self.done, made, needed),
                ),
            ),
        )


@dataclass
class LightSwitched:
    """The desk's ``light`` is ``on`` at the end and was not at the start: CALVIN's
    ``toggle_light``."""

    light: str
    on: bool
    _was_on: bool | None = field(default=None, repr=False)

    @property
    def name(self) -> str:
        return f"turn {'on' if self.on else 'off'} the {self.light}"

    def attach(self, robot: GroundTruthRobot) -> None:
        self._was_on = light_on(robot, self.light)

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        now = light_on(robot, self.light)
        words = "on" if self.on else "off"
        metrics = {"on": float(now)}
        if self._was_on == self.on:
            return CheckResult(
                False,
                f"the {self.light} was already {words} at the start",
                metrics,
                (CheckProblem(ProblemKind.NOT_DONE, self.light),),
            )
        if now == self.on:
            return CheckResult(True, f"the {self.light} is {words}", metrics)
        return CheckResult(
            False,
            f"the {self.light} is still {'off' if self.on else 'on'}",
            metrics,
            (CheckProblem(ProblemKind.NOT_DONE, self.light),),
        )


ROTATE_MIN_RAD: float = float(np.radians(60))
"""CALVIN's rotate tasks turn a block by 60 degrees."""
MAX_TILT_RAD: float = float(np.radians(30))
"""CALVIN's ``rotate_object``: the block may tilt at most 30 degrees from upright."""


@dataclass
class Rotated:
    """``obj`` turned about z by at least ``min_rad`` (negative: clockwise, seen from above) and
    ends upright within ``MAX_TILT_RAD`` and released."""

    obj: str
    min_rad: float
    _start_yaw: float = field(default=float("nan"), repr=False)

    @property
    def name(self) -> str:
        return f"rotate the {self.obj} {'left' if self.min_rad > 0 else 'right'}"

    def attach(self, robot: GroundTruthRobot) -> None:
        self._start_yaw = robot.ground_truth_object_poses()[self.obj].yaw_rad

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        pose = robot.ground_truth_object_poses()[self.obj]
        turned = unwrap_near(pose.yaw_rad - self._start_yaw, 0.0)
        tilt = float(np.arccos(np.clip(pose.up_axis[2], -1.0, 1.0)))
        made = turned if self.min_rad > 0 else -turned
        metrics = {"turned_rad": turned, "tilt_rad": tilt}
        problems: list[tuple[str, CheckProblem]] = []
        if made < abs(self.min_rad):
            problems.append(
                (
                    f"{self.obj} turned {np.degrees(made):.0f} degrees that way (needs >= "
                    f"{np.degrees(abs(self.min_rad)):.0f})",
                    CheckProblem(
                        ProblemKind.NOT_DONE,
                        self.obj,
                        amount_m=abs(self.min_rad) - made,
                        progress=Progress(
                            f"turned {'left' if self.min_rad > 0 else 'right'}",
                            made,
                            abs(self.min_rad),
                            "rad",
                        ),
                    ),
                )
            )
        if tilt > MAX_TILT_RAD:
            problems.append(
                (
                    f"{self.obj} is tilted {np.degrees(tilt):.0f} degrees",
                    CheckProblem(ProblemKind.KNOCKED_OVER, self.obj),
                )
            )
        problems += _released(self.obj, _held_by(robot, _touching(robot, self.obj)))
        return CheckResult.of(problems, metrics, f"{self.obj} turned {np.degrees(made):.0f} deg")


@dataclass(frozen=True)
class InDrawer:
    """``obj`` rests in the drawer's tray (its center inside the tray's inner footprint, below
    its walls' top), released: CALVIN's ``place_object`` into ``drawer_link``. The tray's
    pose is the drawer's (it moves with the slide); ``half_inner_m`` is its inner half size."""

    obj: str
    drawer: str
    half_inner_m: tuple[float, float]
    wall_top_m: float

    @property
    def name(self) -> str:
        return f"{self.obj} in the {self.drawer}"

    def attach(self, robot: GroundTruthRobot) -> None:
        del robot

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        poses = robot.ground_truth_object_poses()
        here, tray = poses[self.obj].position_m, poses[self.drawer].position_m
        offset = here[:2] - tray[:2]
        height = float(here[2] - tray[2])
        metrics = {"offset_x_m": float(offset[0]), "offset_y_m": float(offset[1])}
        problems: list[tuple[str, CheckProblem]] = []
        inside = bool(np.all(np.abs(offset) <= np.asarray(self.half_inner_m)))
        if not inside or height > self.wall_top_m:
            problems.append(
                (
                    f"{self.obj} is not in the {self.drawer}: ({offset[0]:.3f}, {offset[1]:.3f}) "
                    f"m from its center, {height:.3f} m up (the tray's inside is within "
                    f"({self.half_inner_m[0]:.3f}, {self.half_inner_m[1]:.3f}) m, its walls "
                    f"{self.wall_top_m:.3f} m tall)",
                    CheckProblem(
                        ProblemKind.OFF_TARGET,
                        self.obj,
                        self.drawer,
                        offset_xy_m=(float(offset[0]), float(offset[1])),
                    ),
                )
            )
        problems += _released(self.obj, _held_by(robot, _touching(robot, self.obj)))
        return CheckResult.of(problems, metrics, f"{self.obj} rests in the {self.drawer}")


@dataclass(frozen=True)
class StackedOn:
    """``obj`` rests on ``base``: above its center, touching it and neither the table nor the
    robot (CALVIN's ``stack_objects``: the top block touches only blocks)."""

    obj: str
    base: str

    @property
    def name(self) -> str:
        return f"stack the {self.obj} on the {self.base}"

    def attach(self, robot: GroundTruthRobot) -> None:
        del robot

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        poses = robot.ground_truth_object_poses()
        top, base = poses[self.obj].position_m, poses[self.base].position_m
        above = float(top[2] - base[2])
        touching = _touching(robot, self.obj)
        metrics = {"above_m": above}
        problems: list[tuple[str, CheckProblem]] = []
        if above <= 0.0 or self.base not in touching or "table" in touching:
            problems.append(
                (
                    f"{self.obj} does not rest on the {self.base}: {above:.3f} m above it, "
                    f"touching {', '.join(sorted(touching)) or 'nothing'}",
                    CheckProblem(
                        ProblemKind.OFF_TARGET,
                        self.obj,
                        self.base,
                        offset_xy_m=(float(top[0] - base[0]), float(top[1] - base[1])),
                    ),
                )
            )
        problems += _released(self.obj, _held_by(robot, touching))
        return CheckResult.of(problems, metrics, f"{self.obj} rests on the {self.base}")
