"""Perception end to end: detect, back-project, estimate poses, name, and find the held object.

``perceive`` returns the typed ``SceneState`` the policy reads; ``perceive_frame`` also returns
what was detected but could not be placed (empty mask, no valid depth), so nothing vanishes
silently. ``describe_scene`` renders a state as text.

Held-object rule: the gripper holds an object when its commanded closure is at least
``GRIPPER_CLOSED_THRESHOLD`` (0.5), its fingers stopped at least ``stopped_short_m`` wider than
the commanded opening (closed on something, not on air: a chip bag's 2 mm fin counts), the
gripper's tool point lies inside that object's oriented
box grown by ``held_margin_m`` on every side, and its top reaches the fingertips (a plate under
a held sponge is below them). Objects no wider along the closing direction than the measured
finger opening plus ``held_width_slack_m`` (those the fingers enclose) win over the others (a
pan held by its handle); then the one whose center is nearest the tool point.

Support rule: an object whose footprint center lies on a lower object's footprint rests *on* it
when its visible bottom is near that object's top (its height is then measured from there), and
*in* it when it stays mostly below that top (an apple in a bowl), or when it is a sheet that
could not stand on that top (thinner than ``SHEET_M``, taller than ``SHEET_RATIO`` times that: a
tissue sticking out of its dispenser's slot).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np

from langmp.camera import RGBDFrame
from langmp.constants import GRIPPER_MAX_OPENING_M
from langmp.errors import InvalidInputError
from langmp.perception.backproject import backproject_mask
from langmp.perception.describe import (
    GRIPPER_CLOSED_THRESHOLD,
    describe_scene,
    number_duplicates,
    scene_order_key,
)
from langmp.perception.detector import Detection, Detector
from langmp.perception.lights import LIGHT_LABELS, is_lit
from langmp.perception.pose import TABLE_SNAP_M, ObjectPose, estimate_pose
from langmp.perception.scene import SceneObject, SceneState, Support, SupportRelation
from langmp.perception.sim_segmentation import SimSegmentationDetector
from langmp.robot import EndEffectorState

__all__ = [
    "MissedDetection",
    "PerceptionConfig",
    "PerceptionResult",
    "describe_scene",
    "find_held_object",
    "perceive",
    "perceive_frame",
]


SHEET_M: Final = 0.01
SHEET_RATIO: Final = 4.0


@dataclass(frozen=True)
class PerceptionConfig:
    """Thresholds of the pipeline; lengths in meters."""

    min_points: int = 10
    """Fewest back-projected points for which a pose is estimated."""
    max_depth_m: float = 5.0
    """Depth readings beyond this are treated as missing."""
    held_margin_m: float = 0.02
    min_held_width_m: float = 0.003
    """The sim judge's least finger opening of a grasp (``policy.sim_judge``); perception reads
    ``stopped_short_m`` instead."""
    stopped_short_m: float = 0.0015
    """How much wider than commanded the fingers must have stopped to be closed on something:
    fingers closed on air settle within 1 mm of the command, a chip bag's fin stops them 1.9 mm
    apart."""
    max_opening_m: float = GRIPPER_MAX_OPENING_M
    """The finger opening at closure 0 (``ToolGeometry.max_opening_m``)."""
    held_width_slack_m: float = 0.03
    """How much wider than the finger opening a held object may look (pads press in, edges
    blur): far less than a plate under the sponge the fingers hold."""
    fingertips_below_tool_m: float = 0.009
    """How far the fingertips reach below the tool point (``ToolGeometry.finger_below_tcp_m``):
    an object whose top is lower is under the fingers, not between them."""
    fingertips_hide_m: float = 0.005
    """How much of what they pinch the fingers hide from the camera: a bag held by its fin
    shows a top that far under the fingertips; a plate under a wiped sponge is lower still."""
    table_height_m: float | None = 0.0
    """Height of the table top (z = 0 in the robot frame); None to never snap bottoms to it."""
    snap_to_table_m: float = TABLE_SNAP_M

    def __post_init__(self) -> None:
        if self.min_points < 3:
            raise InvalidInputError(f"min_points must be >= 3, got {self.min_points}")
        if not self.max_depth_m > 0:
            raise InvalidInputError(f"max_depth_m must be > 0, got {self.max_depth_m}")


@dataclass(frozen=True)
class MissedDetection:
    """A detection that yielded no object, and why."""

    label: str
    reason: str
    n_mask_pixels: int
    n_valid_depth: int


@dataclass(frozen=True)
class PerceptionResult:
    """The scene plus every detection that could not be placed."""

    scene: SceneState
    missed: tuple[MissedDetection, ...]


def _object_box_contains(obj: SceneObject, point_m: np.ndarray, margin_m: float) -> bool:
    """Whether ``point_m`` lies in the object's oriented box grown by ``margin_m``."""
    offset = np.asarray(point_m[:3], dtype=np.float64) - obj.position_m
    yaw = obj.yaw_rad or 0.0
    along = offset[0] * np.cos(yaw) + offset[1] * np.sin(yaw)
    across = -offset[0] * np.sin(yaw) + offset[1] * np.cos(yaw)
    half = 0.5 * obj.extent_m + margin_m
    if obj.yaw_rad is None:  # round: compare the radial distance with the radius
        radial = float(np.hypot(offset[0], offset[1]))
        return radial <= max(half[0], half[1]) and abs(offset[2]) <= half[2]
    return abs(along) <= half[0] and abs(across) <= half[1] and abs(offset[2]) <= half[2]


def width_along_m(obj: SceneObject, direction_rad: float) -> float:
    """The object's footprint width along a horizontal direction (its diameter when round)."""
    if obj.yaw_rad is None:
        return float(max(obj.extent_m[0], obj.extent_m[1]))
    angle = direction_rad - obj.yaw_rad
    return float(abs(obj.extent_m[0] * np.cos(angle)) + abs(obj.extent_m[1] * np.sin(angle)))


def gripper_closed_on_something(end_effector: EndEffectorState, config: PerceptionConfig) -> bool:
    """Closed by command, with the fingers stopped short of the commanded opening: on an object.

    An absolute least opening misses thin objects (a pinched bag fin, a tissue); measured
    against the command, fingers closed on air read nothing at any closure."""
    commanded_m = (1.0 - end_effector.gripper_command) * config.max_opening_m
    return (
        end_effector.gripper_command >= GRIPPER_CLOSED_THRESHOLD
        and end_effector.gripper_width_m - commanded_m >= config.stopped_short_m
    )


def find_held_object(
    objects: tuple[SceneObject, ...], end_effector: EndEffectorState, config: PerceptionConfig
) -> str | None:
    """Name of the held object by the module's rule, or None."""
    if not gripper_closed_on_something(end_effector, config):
        return None
    tool_point = end_effector.position_m
    fingertips_z_m = (
        float(tool_point[2]) - config.fingertips_below_tool_m - config.fingertips_hide_m
    )
    candidates = [
        obj
        for obj in objects
        if _object_box_contains(obj, tool_point, config.held_margin_m)
        and obj.top_height_m >= fingertips_z_m
    ]
    closing_rad = end_effector.yaw_rad + np.pi / 2  # at yaw 0 the fingers close along y
    widest_m = end_effector.gripper_width_m + config.held_width_slack_m
    enclosed = [obj for obj in candidates if width_along_m(obj, closing_rad) <= widest_m]
    candidates = enclosed or candidates  # a handle is held by its part, not its whole width
    if not candidates:
        return None
    nearest = min(
        candidates, key=lambda obj: (float(np.linalg.norm(obj.position_m - tool_point)), obj.name)
    )
    return nearest.name


def footprint_contains(obj: SceneObject | ObjectPose, point_xy_m: np.ndarray) -> bool:
    """Whether a horizontal point lies on the object's footprint (its disk when round)."""
    offset = np.asarray(point_xy_m[:2], dtype=np.float64) - obj.position_m[:2]
    half = 0.5 * obj.extent_m
    if obj.yaw_rad is None:
        return float(np.hypot(offset[0], offset[1])) <= max(half[0], half[1])
    cos, sin = np.cos(obj.yaw_rad), np.sin(obj.yaw_rad)
    along = offset[0] * cos + offset[1] * sin
    across = -offset[0] * sin + offset[1] * cos
    return abs(along) <= half[0] and abs(across) <= half[1]


def find_support(
    pose: ObjectPose, others: list[ObjectPose], snap_m: float
) -> tuple[SupportRelation, int] | None:
    """What ``pose`` rests on or in, by the module's support rule: (relation, index in others)."""
    best: tuple[SupportRelation, int] | None = None
    best_top = -np.inf
    for index, other in enumerate(others):
        if other is pose or not other.top_height_m < pose.top_height_m:
            continue
        if not footprint_contains(other, pose.position_m):
            continue
        if float(np.prod(other.extent_m[:2])) <= float(np.prod(pose.extent_m[:2])):
            continue
        height_m = pose.top_height_m - pose.bottom_height_m
        thickness_m = float(min(pose.extent_m[:2]))
        sheet = thickness_m < SHEET_M and height_m > SHEET_RATIO * thickness_m
        if pose.top_height_m - other.top_height_m <= 0.5 * height_m:
            relation = SupportRelation.IN
        elif sheet and abs(pose.bottom_height_m - other.top_height_m) <= snap_m:
            relation = SupportRelation.IN  # standing in a slot: it could not stand on a top
        elif abs(pose.bottom_height_m - other.top_height_m) <= snap_m:
            relation = SupportRelation.ON
        else:
            continue  # held above it
        if other.top_height_m > best_top:
            best, best_top = (relation, index), other.top_height_m
    return best


def _place(
    detection: Detection,
    frame: RGBDFrame,
    config: PerceptionConfig,
    support_height_m: float | None = None,
) -> ObjectPose | MissedDetection:
    if detection.mask.shape != frame.depth_m.shape:
        raise InvalidInputError(
            f"detection {detection.label!r} has a mask of shape {detection.mask.shape}, "
            f"but the frame's depth is {frame.depth_m.shape}"
        )
    points = backproject_mask(
        detection.mask, frame.depth_m, frame.camera, max_depth_m=config.max_depth_m
    )
    if points.n_mask_pixels == 0:
        return MissedDetection(detection.label, "not visible (empty mask)", 0, 0)
    if points.n_valid < config.min_points:
        return MissedDetection(
            detection.label,
            f"only {points.n_valid} of {points.n_mask_pixels} mask pixels have valid depth "
            f"(need {config.min_points})",
            points.n_mask_pixels,
            points.n_valid,
        )
    return estimate_pose(
        points.points_base_m,
        table_height_m=config.table_height_m if support_height_m is None else support_height_m,
        snap_to_table_m=config.snap_to_table_m,
        camera_position_m=frame.camera.extrinsics.base_from_camera[:3, 3],
    )


def perceive_frame(
    frame: RGBDFrame,
    end_effector: EndEffectorState,
    detector: Detector | None = None,
    config: PerceptionConfig | None = None,
) -> PerceptionResult:
    """Detect and place every object in ``frame``; report the ones that could not be placed."""
    config = config or PerceptionConfig()
    detections = (detector or SimSegmentationDetector()).detect(frame)
    placed: list[tuple[Detection, ObjectPose]] = []
    missed: list[MissedDetection] = []
    for detection in detections:
        outcome = _place(detection, frame, config)
        if isinstance(outcome, MissedDetection):
            missed.append(outcome)
        else:
            placed.append((detection, outcome))
    poses = [pose for _, pose in placed]
    supports = [find_support(pose, poses, config.snap_to_table_m) for pose in poses]
    for index, found in enumerate(supports):
        if found is not None and found[0] is SupportRelation.ON:
            detection = placed[index][0]
            on_top = _place(detection, frame, config, poses[found[1]].top_height_m)
            assert isinstance(on_top, ObjectPose)  # the same points placed it before
            placed[index] = (detection, on_top)
    names = number_duplicates(
        [detection.label for detection, _ in placed], [pose.position_m for _, pose in placed]
    )
    objects = tuple(
        sorted(
            (
                SceneObject(
                    name=name,
                    label=detection.label,
                    position_m=pose.position_m,
                    top_height_m=pose.top_height_m,
                    extent_m=pose.extent_m,
                    yaw_rad=pose.yaw_rad,
                    n_pixels=pose.n_points,
                    score=detection.score,
                    support=None if found is None else Support(found[0], names[found[1]]),
                    lit=is_lit(frame.rgb, detection.mask)
                    if detection.label in LIGHT_LABELS
                    else None,
                )
                for name, (detection, pose), found in zip(names, placed, supports, strict=True)
            ),
            key=scene_order_key,
        )
    )
    held = find_held_object(objects, end_effector, config)
    scene = SceneState(objects=objects, end_effector=end_effector, held_object=held)
    missed.sort(key=lambda m: (m.label, m.reason))
    return PerceptionResult(scene=scene, missed=tuple(missed))


def perceive(
    frame: RGBDFrame,
    end_effector: EndEffectorState,
    detector: Detector | None = None,
    config: PerceptionConfig | None = None,
) -> SceneState:
    """The scene in ``frame`` as typed objects in the robot frame, plus the robot's state."""
    return perceive_frame(frame, end_effector, detector, config).scene
