"""The moving part of an articulated object, as far as the camera follows it.

A charger's plug rises out of its socket, a bottle's cap rises once turned free, the desk's
drawer, sliding door and switch slide, its button sinks. The camera sees the object's top or its
place move; the perception memory keeps where the first look saw it (``SceneObject.origin_m``),
and ``part_travel_m`` how far the part has moved since (``SceneObject.travel_m``). A joint's own
reading (how far a cap has turned, where a drawer's slide stands) is not in the image: a cap
turned half a turn looks as one not turned, which the description says rather than guess.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import StrEnum
from typing import Final

import numpy as np

from langmp.arrays import FloatArray
from langmp.perception.scene import SceneObject


class Travel(StrEnum):
    """Which way a part's travel shows in the camera's estimate of its object."""

    RISE = "rise"
    """The object's top rises (a plug pulled out, a cap lifted)."""
    SINK = "sink"
    """The object's top sinks (a button pressed)."""
    SLIDE = "slide"
    """The object's footprint moves across the table (a drawer, a sliding door, a switch):
    by the edge that moves most."""


@dataclass(frozen=True)
class MovingPart:
    """The part of a label's object that moves, how its travel shows, and what the camera
    cannot see of it (None: nothing)."""

    part: str
    travel: Travel
    unseen: str | None = None


MOVING_PARTS: Final = {
    "charger": MovingPart("plug", Travel.RISE),
    "capped bottle": MovingPart(
        "cap", Travel.RISE, "how far the cap has turned is not visible to the camera"
    ),
    "drawer": MovingPart("drawer", Travel.SLIDE),
    "sliding door": MovingPart("door", Travel.SLIDE),
    "switch": MovingPart("knob", Travel.SLIDE),
    "button": MovingPart("button", Travel.SINK),
}
"""The articulated labels (``langmp.sim.objects``: mechanisms and the desk's parts)."""


def origin_of(obj: SceneObject) -> FloatArray:
    """Where the camera sees ``obj`` now, as a travel's reference: its footprint's bounds
    (x_min, x_max, y_min, y_max) and its top, in meters. A drawer shows its front, not the tray
    inside the housing: its front edge moves with the slide, its center by less."""
    if obj.yaw_rad is None:
        half_x = half_y = 0.5 * float(max(obj.extent_m[0], obj.extent_m[1]))
    else:
        cos, sin = abs(np.cos(obj.yaw_rad)), abs(np.sin(obj.yaw_rad))
        length, width = 0.5 * float(obj.extent_m[0]), 0.5 * float(obj.extent_m[1])
        half_x, half_y = length * cos + width * sin, length * sin + width * cos
    x, y = float(obj.position_m[0]), float(obj.position_m[1])
    return np.array([x - half_x, x + half_x, y - half_y, y + half_y, obj.top_height_m])


def part_travel_m(seen: SceneObject, origin_m: FloatArray | None) -> float | None:
    """How far the moving part of the object estimated as ``seen`` has moved since its origin,
    in meters; None for an object with no moving part or no origin."""
    moving = MOVING_PARTS.get(seen.label)
    if moving is None or origin_m is None:
        return None
    obj = replace(seen, origin_m=origin_m)
    assert obj.origin_m is not None
    now = origin_of(obj)
    if moving.travel is Travel.RISE:
        return float(now[4] - obj.origin_m[4])
    if moving.travel is Travel.SINK:
        return float(obj.origin_m[4] - now[4])
    return float(np.max(np.abs(now[:4] - obj.origin_m[:4])))


_TRAVEL_WORDS: Final = {
    Travel.RISE: "its top has risen",
    Travel.SINK: "its top has sunk",
    Travel.SLIDE: "it has moved",
}


def describe_moving_parts(objects: list[SceneObject]) -> str | None:
    """One line on the moving parts of ``objects`` (in their order), or None when none has one."""
    parts = []
    for obj in objects:
        travel_m = obj.travel_m
        if travel_m is None or obj.label not in MOVING_PARTS:
            continue
        moving = MOVING_PARTS[obj.label]
        unseen = f" ({moving.unseen})" if moving.unseen else ""
        parts.append(
            f"{obj.name} ({moving.part}): {_TRAVEL_WORDS[moving.travel]} "
            f"{max(travel_m, 0.0):.3f} m{unseen}"
        )
    if not parts:
        return None
    return "Moving parts, as the camera sees them since the first look: " + "; ".join(parts) + "."
