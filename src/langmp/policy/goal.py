"""From a generator's offsets to the DMP goal: g = (p_x, p_y, p_z + dz, p_yaw + dyaw).

Shared by the agent (which anchors every plan) and the rule-based planner (which fits its paths
to end exactly there). A parallel gripper grips the same way at yaw and yaw + pi, so the goal
yaw is taken modulo pi nearest the current yaw: the wrist never turns further than it must.

The paper anchors x and y to an object's center (``GoalForm.PAPER``). ``GoalForm.EXTENDED``
(beyond the paper) adds offsets dx, dy in the base frame or the anchor's, and anchors that are
not one object: a point of the table, or the midpoint between two objects.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from enum import Enum, StrEnum
from typing import Final

import numpy as np

from langmp.angles import half_turn_near
from langmp.arrays import FloatArray
from langmp.errors import InvalidInputError, UnknownObjectError
from langmp.perception.scene import SceneObject, SceneState
from langmp.robot import RobotDescription


class GoalForm(StrEnum):
    """What a generator may say about its goal: the paper's (dz, dyaw at the goal object's
    center) or the extended one (an anchor, offsets dx, dy and their frame as well)."""

    PAPER = "paper"
    EXTENDED = "extended"


class OffsetFrame(StrEnum):
    """The axes of dx, dy: the robot base's, or the anchor's (turned by the anchor's yaw)."""

    BASE = "base"
    ANCHOR = "anchor"


class YawBranch(StrEnum):
    """Which of the two equivalent goal yaws (yaw and yaw + pi grip alike) the wrist turns to:
    the one nearer the current yaw (a tie turns counter-clockwise, ``half_turn_near``), or
    exactly the anchor's yaw plus dyaw, the branch the generator chose."""

    NEAREST = "nearest"
    AS_GIVEN = "as_given"


class TablePoint(Enum):
    """A point of the table top as (x, y) fractions of its half size from its center: "near" is
    the robot's side (-x), "left" the robot's left (+y)."""

    CENTER = (0.0, 0.0)
    NEAR_EDGE = (-1.0, 0.0)
    FAR_EDGE = (1.0, 0.0)
    LEFT_EDGE = (0.0, 1.0)
    RIGHT_EDGE = (0.0, -1.0)
    NEAR_LEFT_CORNER = (-1.0, 1.0)
    NEAR_RIGHT_CORNER = (-1.0, -1.0)
    FAR_LEFT_CORNER = (1.0, 1.0)
    FAR_RIGHT_CORNER = (1.0, -1.0)

    @property
    def text(self) -> str:
        """The name a model writes: "table center", "table near-left corner"."""
        words = self.name.lower().split("_")
        if words[-1] in ("edge", "corner") and len(words) == 3:
            return f"table {words[0]}-{words[1]} {words[2]}"
        return "table " + " ".join(words)


@dataclass(frozen=True)
class GoalAnchor:
    """Where a goal's offsets start: one object (the paper), the midpoint of two objects, or a
    fixed point of the table (``point_m``, base frame, with its ``label``)."""

    objects: tuple[str, ...] = ()
    point_m: tuple[float, float, float] | None = None
    label: str = ""

    def __post_init__(self) -> None:
        if (self.point_m is None) == (len(self.objects) == 0) or len(self.objects) > 2:
            raise InvalidInputError(
                f"a goal anchor is one object, two objects or a table point, got objects "
                f"{self.objects} and point {self.point_m}"
            )

    @property
    def text(self) -> str:
        if self.point_m is not None:
            return self.label
        if len(self.objects) == 2:
            return f"between {self.objects[0]} and {self.objects[1]}"
        return self.objects[0]


@dataclass(frozen=True)
class AnchorPose:
    """An anchor's position (x_m, y_m, z_m) and yaw, from which the offsets are taken."""

    position_m: FloatArray
    yaw_rad: float


def object_yaw(obj: SceneObject) -> float:
    """The object's yaw, 0 for round objects (which have none)."""
    return 0.0 if obj.yaw_rad is None else float(obj.yaw_rad)


def table_anchor(point: TablePoint, robot: RobotDescription) -> GoalAnchor:
    """``point`` of ``robot``'s usable table top, on its surface."""
    fraction = np.asarray(point.value)
    xy = np.asarray(robot.table_center_xy_m) + 0.5 * fraction * np.asarray(robot.table_size_xy_m)
    return GoalAnchor(point_m=(float(xy[0]), float(xy[1]), robot.table_height_m), label=point.text)


def resolve_name(name: str, scene: SceneState) -> str:
    """The scene's unique name for ``name``: exact name, case-insensitive name, or unique label."""
    if name in scene.names:
        return name
    lowered = name.strip().lower().removeprefix("the ").strip()
    for candidate in scene.names:
        if candidate.lower() == lowered:
            return candidate
    return scene.get(lowered).name


TABLE_NAME: Final = "table"
"""The table as a target: its center (``TablePoint.CENTER``) on its surface."""


def table_place(name: str, scene: SceneState | None = None) -> TablePoint | None:
    """The table point ``name`` names ("table", "the table center", "table far-left corner"),
    or None; a scene object of that name is that object, not the table."""
    lowered = " ".join(name.strip().lower().split()).removeprefix("the ")
    if scene is not None and name.strip() in scene.names:
        return None
    if lowered == TABLE_NAME:
        return TablePoint.CENTER
    return next((p for p in TablePoint if p.text == lowered), None)


def table_place_names() -> tuple[str, ...]:
    """Every name of the table and its places, for prompts and errors."""
    return (TABLE_NAME, *(p.text for p in TablePoint))


def goal_anchor_of(
    name: str, robot: RobotDescription, scene: SceneState | None = None
) -> GoalAnchor:
    """The paper's anchor of a subtask's goal ``name``: that object, or, for the table or one
    of its places, that point of the table top (the table's center for "table")."""
    point = table_place(name, scene)
    if point is None:
        return GoalAnchor((name,))
    anchor = table_anchor(point, robot)
    return replace(anchor, label=TABLE_NAME) if name.strip().lower() == TABLE_NAME else anchor


def anchor_pose(anchor: GoalAnchor, scene: SceneState) -> AnchorPose:
    """The anchor's pose in ``scene``. Between two objects the yaw points from the first to the
    second, so dx in the anchor's frame moves along the line joining them; a table point has
    yaw 0 (the base's axes)."""
    if anchor.point_m is not None:
        return AnchorPose(np.asarray(anchor.point_m, dtype=np.float64), 0.0)
    objects = [scene.get(name) for name in anchor.objects]
    if len(objects) == 1:
        return AnchorPose(
            np.asarray(objects[0].position_m[:3], dtype=np.float64), object_yaw(objects[0])
        )
    first, second = (np.asarray(o.position_m[:3], dtype=np.float64) for o in objects)
    along = second - first
    return AnchorPose(0.5 * (first + second), math.atan2(float(along[1]), float(along[0])))


def offset_goal(
    pose: AnchorPose,
    dz_m: float,
    dyaw_rad: float,
    current_yaw_rad: float,
    dx_m: float = 0.0,
    dy_m: float = 0.0,
    frame: OffsetFrame = OffsetFrame.BASE,
    yaw_branch: YawBranch = YawBranch.NEAREST,
) -> FloatArray:
    """The absolute goal (x_m, y_m, z_m, yaw_rad) at offsets from ``pose``."""
    turn = pose.yaw_rad if frame is OffsetFrame.ANCHOR else 0.0
    c, s = math.cos(turn), math.sin(turn)
    x, y, z = (float(v) for v in pose.position_m)
    yaw = pose.yaw_rad + dyaw_rad
    if yaw_branch is YawBranch.NEAREST:
        yaw = half_turn_near(yaw, current_yaw_rad)
    return np.array([x + c * dx_m - s * dy_m, y + s * dx_m + c * dy_m, z + dz_m, yaw])


def anchor_goal(
    obj: SceneObject, dz_m: float, dyaw_rad: float, current_yaw_rad: float
) -> FloatArray:
    """The absolute goal (x_m, y_m, z_m, yaw_rad) for offsets relative to ``obj``'s pose."""
    pose = AnchorPose(np.asarray(obj.position_m[:3], dtype=np.float64), object_yaw(obj))
    return offset_goal(pose, dz_m, dyaw_rad, current_yaw_rad)


def goal_for(scene: SceneState, name: str, dz_m: float, dyaw_rad: float) -> FloatArray:
    """``anchor_goal`` for the scene object ``name``, from the scene's current gripper yaw."""
    return anchor_goal(scene.get(name), dz_m, dyaw_rad, scene.end_effector.yaw_rad)


TARGET_ANCHOR: Final = "target"
"""What a model writes for the paper's anchor: the subtask's goal object."""
_BETWEEN: Final = re.compile(r"^between\s+(?P<a>.+?)\s+and\s+(?P<b>.+)$", re.IGNORECASE)


def anchor_choices(scene: SceneState) -> tuple[str, ...]:
    """Every anchor text ``parse_anchor`` accepts in ``scene``, for prompts and errors."""
    return (
        TARGET_ANCHOR,
        *scene.names,
        *table_place_names(),
        "between OBJECT and OBJECT",
    )


def parse_anchor(
    text: str, goal_object: str, scene: SceneState, robot: RobotDescription
) -> GoalAnchor:
    """A model's anchor text as a ``GoalAnchor``; ``UnknownObjectError`` lists what is valid."""
    stripped = " ".join(text.strip().split())
    lowered = stripped.lower().removeprefix("the ")
    try:
        if lowered in ("", TARGET_ANCHOR):
            return goal_anchor_of(goal_object, robot, scene)
        if table_place(stripped, scene) is not None:
            return goal_anchor_of(stripped, robot, scene)
        between = _BETWEEN.match(stripped)
        if between:
            first, second = (resolve_name(between[k], scene) for k in ("a", "b"))
            if first == second:
                raise UnknownObjectError(f"'between' needs two different objects, got {first!r}")
            return GoalAnchor((first, second))
        return GoalAnchor((resolve_name(stripped, scene),))
    except UnknownObjectError as error:
        raise UnknownObjectError(
            f"anchor {text!r}: {error}; the anchor must be one of: "
            + ", ".join(anchor_choices(scene))
        ) from None
