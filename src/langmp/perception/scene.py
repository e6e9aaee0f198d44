"""The structured scene: what perception found, in the robot base frame.

The policy reads this (and its text rendering) instead of any simulator state, so the same code
runs on a real robot whose only knowledge of the world comes through a camera.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from langmp.arrays import FloatArray
from langmp.errors import UnknownObjectError
from langmp.robot import EndEffectorState


class Visibility(StrEnum):
    """How an object's estimate was obtained at this look."""

    SEEN = "seen"
    """Estimated from this frame."""
    HELD = "held"
    """In the gripper: the size is from before the grasp, the pose follows the hand."""
    HIDDEN = "hidden"
    """Covered or out of sight: the last confident estimate is kept."""


class SupportRelation(StrEnum):
    ON = "on"
    IN = "in"


@dataclass(frozen=True)
class Support:
    """What an object rests on or in, by the scene name of that object."""

    relation: SupportRelation
    name: str


@dataclass(frozen=True)
class Grasp:
    """The held object's pose relative to the tool at grasp time, so it can follow the hand.

    ``offset_m`` is the object's center minus the tool point, in the tool's yaw frame;
    ``yaw_offset_rad`` the object's yaw minus the tool's (None for round objects);
    ``width_m`` the finger opening measured when the grasp was first seen. ``measured`` is
    False while the size is the box of an object grasped inside a container (its bottom hidden
    by the walls): the first look that sees it clear of everything measures it, once.
    """

    name: str
    offset_m: FloatArray = field(repr=False)
    yaw_offset_rad: float | None
    width_m: float
    measured: bool = True


@dataclass(frozen=True)
class SceneObject:
    """One detected object.

    ``name`` is unique in the scene ("can 1", "can 2" when labels repeat); ``label`` is the
    detector's category ("can"). ``position_m`` is the center of the box around the visible
    points (its bottom snapped to the table when near it), or for a round object the center of
    the circle fitted to its camera-facing outline; ``top_height_m`` is the highest robust point,
    which a top-down grasp needs. ``extent_m`` is the oriented bounding box (length along
    ``yaw_rad``, width across it, height); a round object's is (diameter, diameter, height).
    ``yaw_rad`` lies in (-pi/2, pi/2] because a box looks the same turned by pi; None means the
    object is round and has no defined yaw. ``visibility`` says whether the estimate is from this
    frame; ``support`` what the object rests on or in (None: the table).
    """

    name: str
    label: str
    position_m: FloatArray = field(repr=False)
    top_height_m: float
    extent_m: FloatArray = field(repr=False)
    yaw_rad: float | None
    n_pixels: int
    score: float = 1.0
    visibility: Visibility = Visibility.SEEN
    support: Support | None = None
    lit: bool | None = None
    """For a light (``langmp.perception.lights``): whether the camera sees it lit; else None."""
    origin_m: FloatArray | None = field(default=None, repr=False)
    """For an articulated object (``langmp.perception.articulated.origin_of``): its footprint's
    bounds and top where the first look saw it, from which its moving part's travel is
    measured; else None."""
    travel_m: float | None = None
    """For an articulated object: how far its moving part has moved from its origin, by the
    last look that saw it (``langmp.perception.articulated.part_travel_m``); else None."""

    @property
    def bottom_m(self) -> float:
        """The height of the bottom of the object's box."""
        return float(self.position_m[2] - 0.5 * self.extent_m[2])

    @property
    def footprint_radius_m(self) -> float:
        """The radius of the disk around the object's box in the plane (clearance checks)."""
        return float(np.hypot(self.extent_m[0], self.extent_m[1]) / 2)


@dataclass(frozen=True)
class SceneState:
    """Every detected object plus the robot's own state, in a stable order."""

    objects: tuple[SceneObject, ...]
    end_effector: EndEffectorState
    held_object: str | None = None
    grasp: Grasp | None = None

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(obj.name for obj in self.objects)

    def get(self, name: str) -> SceneObject:
        """Look an object up by its unique name, or by its label when that label is unique."""
        for obj in self.objects:
            if obj.name == name:
                return obj
        matches = [obj for obj in self.objects if obj.label == name]
        if len(matches) == 1:
            return matches[0]
        if matches:
            raise UnknownObjectError(
                f"{name!r} is ambiguous: the scene has {', '.join(o.name for o in matches)}"
            )
        raise UnknownObjectError(
            f"no object named {name!r} in the scene; objects are: {', '.join(self.names) or 'none'}"
        )
