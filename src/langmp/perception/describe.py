"""The scene description: the templated text the decomposer and the generator read.

Format, one fact per line, every number in the robot base frame ("x forward, y left, z up"),
positions and sizes in meters to the millimeter, yaw in degrees. The paper's template
"there is a [label] located at [position] and oriented with [orientation]" opens each object line.

Ordering is stable: objects by label, then by their number. When a label repeats, instances are
numbered left to right as the robot sees them, i.e. by decreasing y ("can 1" is the leftmost),
ties broken by increasing x (nearer first), then by increasing z. The same scene always gives
the same text: the text depends only on rounded values and a fixed order.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Final

import numpy as np

from langmp.perception.articulated import describe_moving_parts
from langmp.perception.scene import SceneObject, SceneState, Visibility
from langmp.robot import EndEffectorState

FRAME_NOTE: Final = (
    "Robot base frame: x forward, y left, z up, in meters; z = 0 is the table top. "
    "Yaw is measured about z from +x toward +y, in degrees; a box's yaw is that of its long side "
    "and repeats every 180 degrees."
)
NUMBERING_NOTE: Final = "Objects sharing a label are numbered from left to right (decreasing y)."
GRIPPER_CLOSED_THRESHOLD: Final = 0.5
"""Closure at or above which the gripper is described (and treated) as closed."""


def _fmt(value: float, digits: int = 3) -> str:
    """Fixed-point text without a negative zero, so tiny jitter around 0 reads the same."""
    text = f"{value:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def _xyz(position_m: np.ndarray) -> str:
    return f"(x {_fmt(position_m[0])}, y {_fmt(position_m[1])}, z {_fmt(position_m[2])}) m"


def spatial_order_key(position_m: np.ndarray) -> tuple[float, float, float]:
    """Sort key for numbering duplicates: left to right (decreasing y), then near to far, then up.

    Rounded to the millimeter so that sub-millimeter noise does not reorder equal positions.
    """
    x, y, z = (round(float(v), 3) for v in position_m[:3])
    return (-y, x, z)


def number_duplicates(labels: Sequence[str], positions_m: Sequence[np.ndarray]) -> list[str]:
    """Unique names: a label used once keeps its name, repeated labels become "can 1", "can 2"."""
    names = list(labels)
    for label in sorted(set(labels)):
        indices = [i for i, other in enumerate(labels) if other == label]
        if len(indices) == 1:
            continue
        ordered = sorted(indices, key=lambda i: spatial_order_key(positions_m[i]))
        for number, index in enumerate(ordered, start=1):
            names[index] = f"{label} {number}"
    return names


def scene_order_key(obj: SceneObject) -> tuple[str, tuple[float, float, float], str]:
    """Order of objects in a scene and its text: by label, then by the duplicate numbering."""
    return (obj.label, spatial_order_key(obj.position_m), obj.name)


def describe_object(obj: SceneObject) -> str:
    """One line: label, position, top height, size and yaw of one object."""
    length, width, height = (float(v) for v in obj.extent_m[:3])
    if obj.yaw_rad is None:
        orientation = "round, with no defined yaw"
    else:
        orientation = f"oriented with yaw {_fmt(float(np.degrees(obj.yaw_rad)), 1)} deg"
    where = f" {obj.support.relation.value} the {obj.support.name}" if obj.support else ""
    return (
        f"- {obj.name}: there is a {obj.label}{where} located at {_xyz(obj.position_m)} "
        f"and {orientation}; "
        f"top at z {_fmt(obj.top_height_m)} m; size {_fmt(length)} x {_fmt(width)} x "
        f"{_fmt(height)} m (length along yaw x width x height)"
        f"{'' if obj.lit is None else ('; lit' if obj.lit else '; not lit')}"
        f"{VISIBILITY_NOTES[obj.visibility]}."
    )


VISIBILITY_NOTES: Final = {
    Visibility.SEEN: "",
    Visibility.HELD: "; held in the gripper: size from before the grasp, pose following the hand",
    Visibility.HIDDEN: "; hidden from the camera now: its last confident estimate",
}


def describe_robot(end_effector: EndEffectorState, held_object: str | None) -> str:
    """The gripper's pose, whether it is open or closed, and what it holds."""
    command = end_effector.gripper_command
    state = "closed" if command >= GRIPPER_CLOSED_THRESHOLD else "open"
    holding = f"holding the {held_object}" if held_object else "holding nothing"
    return (
        f"Gripper: at {_xyz(end_effector.position_m)}, pointing down, yaw "
        f"{_fmt(float(np.degrees(end_effector.yaw_rad)), 1)} deg; {state} "
        f"(commanded closure {_fmt(command, 2)}, measured closure "
        f"{_fmt(end_effector.gripper_closure, 2)}, finger opening "
        f"{_fmt(end_effector.gripper_width_m)} m); {holding}."
    )


HIDDEN_BOTTOM: Final = " (grasped in a container, it has not been seen clear of it yet)"


def _above_or_below(offset_m: float) -> str:
    return f"{_fmt(abs(offset_m))} m {'above' if offset_m >= 0 else 'below'}"


def describe_held_geometry(state: SceneState) -> str | None:
    """Where the held object sits relative to the end effector point, as perceived now: a model
    that lowers it onto something must aim its bottom, not the fingers. None when nothing is
    held (or the held object is not in view)."""
    if state.held_object is None or state.held_object not in state.names:
        return None
    obj = state.get(state.held_object)
    tcp = state.end_effector.position_m
    bottom_m = obj.bottom_m - float(tcp[2])
    top_m = obj.top_height_m - float(tcp[2])
    dx_m, dy_m = (float(v) for v in obj.position_m[:2] - tcp[:2])
    hidden = state.grasp is not None and not state.grasp.measured
    return (
        f"Held {obj.name}: its bottom is {'at most ' if hidden else ''}"
        f"{_above_or_below(bottom_m)} the end effector point{HIDDEN_BOTTOM if hidden else ''} and "
        f"its top {_above_or_below(top_m)} it; its center is offset by (dx {_fmt(dx_m)}, "
        f"dy {_fmt(dy_m)}) m from it horizontally."
    )


def describe_scene(state: SceneState) -> str:
    """The full description of a scene, deterministic for a given state."""
    objects = sorted(state.objects, key=scene_order_key)
    lines = [FRAME_NOTE]
    if objects:
        lines.append(f"Objects ({len(objects)}). {NUMBERING_NOTE}")
        lines.extend(describe_object(obj) for obj in objects)
    else:
        lines.append("Objects: none detected.")
    moving = describe_moving_parts(objects)
    if moving is not None:
        lines.append(moving)
    lines.append(describe_robot(state.end_effector, state.held_object))
    held = describe_held_geometry(state)
    if held is not None:
        lines.append(held)
    return "\n".join(lines)
