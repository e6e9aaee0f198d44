"""The structured scene: what perception found, in the robot base frame.

The policy reads this (and its text rendering) instead of any simulator state, so the same code
runs on a real robot whose only knowledge of the world comes through a camera.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from langmp.errors import UnknownObjectError
from langmp.robot import EndEffectorState

FloatArray = NDArray[np.float64]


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
    object is round and has no defined yaw.
    """

    name: str
    label: str
    position_m: FloatArray = field(repr=False)
    top_height_m: float
    extent_m: FloatArray = field(repr=False)
    yaw_rad: float | None
    n_pixels: int
    score: float = 1.0


@dataclass(frozen=True)
class SceneState:
    """Every detected object plus the robot's own state, in a stable order."""

    objects: tuple[SceneObject, ...]
    end_effector: EndEffectorState
    held_object: str | None = None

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
