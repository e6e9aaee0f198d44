"""Perception across looks: what one frame cannot tell, the previous look can.

A hand covers what it grasps, a container hides what was dropped in it, and the footprint of a
nearly round object gives a different yaw from each view. ``track_scene(previous, current)``
merges the new look into the last one, so the scene the model reads does not vanish, drift,
shrink or flip:

- objects are matched to the previous look by label, nearest first (the held one where the
  hand has carried it);
- the held object keeps its size (and yaw) from before the grasp, and its pose follows the tool
  by the offset measured when the grasp was first seen (``_in_hand``), for as long as the
  fingers stay closed on it (their opening within ``GRASP_WIDTH_TOLERANCE_M``); one grasped
  inside a container (a tissue in its dispenser, an apple in a bowl: its bottom hidden) is
  measured once, by the first look that sees it clear of everything; a held object never
  reaches below the table (resting on it, it is pushed up in the fingers); after release it is
  estimated afresh;
- an unmoved object the hand reaches over keeps its estimate while the hand covers part of it
  (``_reached_over``): the size a grasp keeps is the object's own, not what the fingers left
  in view;
- an object that shows less than ``COVERED_SHARE`` of its previous pixels without having moved
  by half its size, or is not seen at all, keeps its last confident estimate and is marked
  hidden; one hidden over a container's footprint is in that container, resting on its bottom;
- an object that has not moved (center within ``STILL_M``) keeps its yaw rule's outcome: round
  stays round, and its yaw stays, until it moves;
- fingers closed on an object that no look saw in the hand (the hand hides all of it) hold the
  remembered object the held rule picks, as if it had been seen there;
- an articulated object keeps where it was first seen (``SceneObject.origin_m``), from which
  its moving part's travel is measured (``langmp.perception.articulated``).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Final

import numpy as np

from langmp.angles import wrap_half_turn
from langmp.perception.articulated import MOVING_PARTS, origin_of, part_travel_m
from langmp.perception.describe import (
    GRIPPER_CLOSED_THRESHOLD,
    number_duplicates,
    scene_order_key,
)
from langmp.perception.pipeline import (
    PerceptionConfig,
    find_held_object,
    footprint_contains,
    gripper_closed_on_something,
)
from langmp.perception.scene import (
    Grasp,
    SceneObject,
    SceneState,
    Support,
    SupportRelation,
    Visibility,
)
from langmp.robot import EndEffectorState

COVERED_SHARE: Final = 0.6
GRASP_WIDTH_TOLERANCE_M: Final = 0.01
STILL_M: Final = 0.01
REACH_ABOVE_M: Final = 0.1
"""A tool point this low over an object's top has the hand (palm 5 cm above it) over the object."""
REACHED_MOVE_M: Final = 0.03
"""How far the visible part of an object the hand covers shifts its estimate (an apple in a
bowl, half hidden: 2.2 cm)."""


def _rotate_z(vector_m: np.ndarray, angle_rad: float) -> np.ndarray:
    cos, sin = np.cos(angle_rad), np.sin(angle_rad)
    x, y, z = (float(v) for v in vector_m[:3])
    return np.array([cos * x - sin * y, sin * x + cos * y, z])


def grasp_of(obj: SceneObject, end_effector: EndEffectorState, measured: bool = True) -> Grasp:
    """Where ``obj`` sits in the tool's yaw frame now."""
    offset = _rotate_z(obj.position_m - end_effector.position_m, -end_effector.yaw_rad)
    yaw_offset = None if obj.yaw_rad is None else obj.yaw_rad - end_effector.yaw_rad
    return Grasp(obj.name, offset, yaw_offset, end_effector.gripper_width_m, measured)


def carried(obj: SceneObject, grasp: Grasp, end_effector: EndEffectorState) -> SceneObject:
    """``obj`` where the grasp puts it for the tool's pose now, its size unchanged."""
    position = end_effector.position_m + _rotate_z(grasp.offset_m, end_effector.yaw_rad)
    half_height = 0.5 * float(obj.extent_m[2])
    yaw = (
        None
        if grasp.yaw_offset_rad is None
        else float(wrap_half_turn(end_effector.yaw_rad + grasp.yaw_offset_rad))
    )
    return replace(
        obj,
        position_m=position,
        top_height_m=float(position[2]) + half_height,
        yaw_rad=yaw,
        visibility=Visibility.HELD,
        support=None,
    )


def _above_table(
    obj: SceneObject, grasp: Grasp, end_effector: EndEffectorState, floor_m: float | None
) -> tuple[SceneObject, Grasp]:
    """``obj`` carried by ``grasp``, raised onto the table where it would reach below it, and
    the grasp that puts it there (lowered onto the table, it is pushed up in the fingers)."""
    held = carried(obj, grasp, end_effector)
    below_m = 0.0 if floor_m is None else floor_m - held.bottom_m
    if below_m <= 0.0:
        return held, grasp
    grasp = replace(grasp, offset_m=grasp.offset_m + np.array([0.0, 0.0, below_m]))
    return carried(obj, grasp, end_effector), grasp


def _reached_over(now: SceneObject, before: SceneObject, end_effector: EndEffectorState) -> bool:
    """Whether the open hand, low over ``before``'s footprint, hides part of an object that
    has not moved (by ``REACHED_MOVE_M``, or half its size): the view shows less of it than the
    last look did. A closed hand may be working it (a drawer pulled by its handle)."""
    tool = end_effector.position_m
    moved_m = float(np.linalg.norm(now.position_m[:2] - before.position_m[:2]))
    return (
        before.visibility is Visibility.SEEN
        and end_effector.gripper_command < GRIPPER_CLOSED_THRESHOLD
        and now.n_pixels < before.n_pixels
        and moved_m < min(REACHED_MOVE_M, 0.5 * float(max(before.extent_m[:2])))
        and footprint_contains(before, tool)
        and float(tool[2]) <= before.top_height_m + REACH_ABOVE_M
    )


def _clear(obj: SceneObject, floor_m: float | None) -> bool:
    """Seen resting on nothing, above the table: all of it in view but what the hand hides."""
    return obj.support is None and (floor_m is None or obj.bottom_m > floor_m)


def _measured(held: SceneObject, now: SceneObject) -> SceneObject:
    """A held object first seen clear of its container: its bottom as seen now, its top the
    higher of now's and the grasp's (the hand hides the top), where the grasp holds it."""
    bottom_m = now.bottom_m
    top_m = max(held.top_height_m, now.top_height_m)
    position = np.array([*held.position_m[:2], 0.5 * (bottom_m + top_m)])
    extent = np.array([*held.extent_m[:2], top_m - bottom_m])
    return replace(held, position_m=position, top_height_m=top_m, extent_m=extent)


def _contained(obj: SceneObject) -> bool:
    return obj.support is not None and obj.support.relation is SupportRelation.IN


def _match(previous: list[SceneObject], current: tuple[SceneObject, ...]) -> dict[int, int]:
    """Current index -> previous index, same label, nearest pairs first."""
    pairs = sorted(
        (float(np.linalg.norm(p.position_m - c.position_m)), i, j)
        for j, c in enumerate(current)
        for i, p in enumerate(previous)
        if p.label == c.label
    )
    matched: dict[int, int] = {}
    used: set[int] = set()
    for _, i, j in pairs:
        if j not in matched and i not in used:
            matched[j] = i
            used.add(i)
    return matched


def _covered(now: SceneObject, before: SceneObject) -> bool:
    moved_m = float(np.linalg.norm(now.position_m[:2] - before.position_m[:2]))
    return now.n_pixels < COVERED_SHARE * before.n_pixels and moved_m < 0.5 * float(
        max(before.extent_m[:2])
    )


def _steady(now: SceneObject, before: SceneObject) -> SceneObject:
    """``now`` with ``before``'s yaw when it has not moved (the stable yaw rule)."""
    if float(np.linalg.norm(now.position_m[:2] - before.position_m[:2])) < STILL_M:
        return replace(now, yaw_rad=before.yaw_rad)
    return now


def _settled(obj: SceneObject, others: list[SceneObject]) -> SceneObject:
    """A hidden object that is not held: in the container under it, else where it was seen."""
    for other in others:
        if other is obj or other.visibility is not Visibility.SEEN:
            continue
        wider = float(np.prod(other.extent_m[:2])) > float(np.prod(obj.extent_m[:2]))
        lower = obj.extent_m[2] <= other.extent_m[2]  # it fits under the rim, out of sight
        if wider and lower and footprint_contains(other, obj.position_m):
            bottom_m = other.bottom_m
            height_m = float(obj.extent_m[2])
            position = np.array([*obj.position_m[:2], bottom_m + 0.5 * height_m])
            return replace(
                obj,
                position_m=position,
                top_height_m=bottom_m + height_m,
                support=Support(SupportRelation.IN, other.name),
            )
    return obj


def track_scene(
    previous: SceneState | None, current: SceneState, config: PerceptionConfig | None = None
) -> SceneState:
    """``current`` (one frame's perception) merged into ``previous`` by the module's rules."""
    config = config or PerceptionConfig()
    end_effector = current.end_effector
    if previous is None:
        grasp = None
        if current.held_object is not None:
            held = current.get(current.held_object)
            grasp = grasp_of(held, end_effector, measured=not _contained(held))
        return replace(
            current, objects=tuple(_with_origin(o) for o in current.objects), grasp=grasp
        )
    holding = (
        previous.grasp
        if previous.grasp is not None
        and gripper_closed_on_something(end_effector, config)
        and abs(end_effector.gripper_width_m - previous.grasp.width_m) <= GRASP_WIDTH_TOLERANCE_M
        else None
    )
    floor_m = config.table_height_m
    before = list(previous.objects)
    for k, obj in enumerate(before):
        if holding is not None and obj.name == holding.name:
            before[k], holding = _above_table(obj, holding, end_effector, floor_m)
    matched = _match(before, current.objects)
    merged: list[SceneObject] = []
    held_index: int | None = None
    newly_held: SceneObject | None = None
    measured = True
    for j, now in enumerate(current.objects):
        i = matched.get(j)
        if i is None:
            merged.append(now)
        elif holding is not None and before[i].visibility is Visibility.HELD:
            held_index = len(merged)
            if not holding.measured and _clear(now, floor_m):  # out of its container: measured once
                merged.append(_measured(before[i], now))
                holding = replace(grasp_of(merged[-1], end_effector), width_m=holding.width_m)
            else:
                merged.append(before[i])
        elif _covered(now, before[i]) and before[i].visibility is not Visibility.HELD:
            merged.append(replace(before[i], visibility=Visibility.HIDDEN))
        elif _reached_over(now, before[i], end_effector):
            merged.append(before[i])
        else:
            merged.append(_steady(now, before[i]))
        if i is not None and before[i].origin_m is not None:
            merged[-1] = replace(merged[-1], origin_m=before[i].origin_m)
        if i is not None and holding is None and now.name == current.held_object:
            newly_held, measured = _in_hand(
                before[i], now, end_effector, _container_bottom_m(before[i], before), floor_m
            )
            held_index = len(merged) - 1
    unmatched = sorted(set(range(len(before))) - set(matched.values()))
    for i in unmatched:
        obj = before[i]
        if holding is not None and obj.visibility is Visibility.HELD:
            held_index = len(merged)
            merged.append(obj)
        elif previous.grasp is not None and obj.visibility is Visibility.HELD:
            merged.append(_released(obj, previous.grasp, end_effector, config))
        else:
            merged.append(replace(obj, visibility=Visibility.HIDDEN))
    if holding is None and newly_held is None and current.held_object is None:
        # Closed on something no look saw in the hand (the hand hides all of it): the held rule
        # on the objects remembered but unseen now.
        hidden = tuple(o for o in merged if o.visibility is Visibility.HIDDEN)
        name = find_held_object(hidden, end_effector, config)
        if name is not None:
            held_index = next(k for k, o in enumerate(merged) if o.name == name)
            newly_held = merged[held_index]
            measured = not _contained(newly_held)
    merged = [
        _settled(obj, merged) if obj.visibility is Visibility.HIDDEN and k != held_index else obj
        for k, obj in enumerate(merged)
    ]
    grasp = holding
    if newly_held is not None and held_index is not None:
        grasp = grasp_of(newly_held, end_effector, measured)
        merged[held_index], grasp = _above_table(newly_held, grasp, end_effector, floor_m)
    return _renamed(current, [_with_origin(o) for o in merged], held_index, grasp)


def _with_origin(obj: SceneObject) -> SceneObject:
    """An articulated object with the origin of its travel (where it is first seen) and its
    travel from there: as seen now, as the hand carries it when held, as last seen when
    hidden."""
    if obj.label not in MOVING_PARTS:
        return obj
    if obj.origin_m is None:
        return replace(obj, origin_m=origin_of(obj), travel_m=0.0)
    if obj.visibility is Visibility.HIDDEN:
        return obj
    return replace(obj, travel_m=part_travel_m(obj, obj.origin_m))


def _container_bottom_m(obj: SceneObject, others: list[SceneObject]) -> float | None:
    """The bottom of the container ``obj`` is in, or None when it is in none."""
    if not _contained(obj):
        return None
    assert obj.support is not None
    for other in others:
        if other.name == obj.support.name:
            return other.bottom_m
    return None


def _in_hand(
    before: SceneObject,
    now: SceneObject,
    end_effector: EndEffectorState,
    container_bottom_m: float | None,
    floor_m: float | None,
) -> tuple[SceneObject, bool]:
    """A newly held object, and whether its size is its own (measured).

    Its size and yaw from before the grasp; where it sits in the hand, its footprint center
    from before when the tool is still over it (the fingers closed where it was; the hand
    covers the footprint now), and its bottom as seen now while it rests (the hand hides its
    top, not its bottom), its top once lifted (its underside is out of view). One grasped in a
    container (``container_bottom_m``) shows only what sticks out of it: it reaches from its
    top down to the container's bottom at most, and is measured when first seen clear (at
    once, when this look already sees it so)."""
    over = footprint_contains(before, end_effector.position_m)
    xy = before.position_m[:2] if over else now.position_m[:2]
    if container_bottom_m is not None:
        if _clear(now, floor_m):
            return replace(before, position_m=now.position_m, top_height_m=now.top_height_m,
                           extent_m=now.extent_m), True  # fmt: skip
        top_m = max(before.top_height_m, now.top_height_m)
        extent = np.array([*before.extent_m[:2], top_m - container_bottom_m])
        position = np.array([*xy, 0.5 * (top_m + container_bottom_m)])
        return replace(before, position_m=position, top_height_m=top_m, extent_m=extent), False
    height_m = float(before.extent_m[2])
    bottom_m = now.bottom_m
    if not _resting(now, floor_m):
        bottom_m = now.top_height_m - height_m
    position = np.array([*xy, bottom_m + 0.5 * height_m])
    return replace(before, position_m=position, top_height_m=bottom_m + height_m), True


def _resting(obj: SceneObject, floor_m: float | None) -> bool:
    """Whether this look placed ``obj``'s bottom on the table or on another object."""
    if obj.support is not None:
        return obj.support.relation is SupportRelation.ON
    return floor_m is not None and obj.bottom_m <= floor_m + 1e-6


def _released(
    obj: SceneObject, grasp: Grasp, end_effector: EndEffectorState, config: PerceptionConfig
) -> SceneObject:
    """A released object the camera does not see: let go under the hand, fallen to the table
    (``_settled`` then puts it in a container under it)."""
    dropped = carried(obj, grasp, end_effector)
    floor_m = config.table_height_m or 0.0
    height_m = float(obj.extent_m[2])
    position = np.array([*dropped.position_m[:2], floor_m + 0.5 * height_m])
    return replace(
        dropped, position_m=position, top_height_m=floor_m + height_m, visibility=Visibility.HIDDEN
    )


def _renamed(
    current: SceneState,
    objects: list[SceneObject],
    held_index: int | None,
    grasp: Grasp | None,
) -> SceneState:
    """Number duplicates afresh over the merged objects, and point supports at the new names."""
    names = number_duplicates([o.label for o in objects], [o.position_m for o in objects])
    old_to_new = {o.name: n for o, n in zip(objects, names, strict=True)}
    renamed = [
        replace(
            obj,
            name=name,
            support=None
            if obj.support is None
            else Support(obj.support.relation, old_to_new.get(obj.support.name, obj.support.name)),
        )
        for obj, name in zip(objects, names, strict=True)
    ]
    held = None if held_index is None or grasp is None else names[held_index]
    if grasp is not None and held is not None:
        grasp = replace(grasp, name=held)
    return SceneState(
        objects=tuple(sorted(renamed, key=scene_order_key)),
        end_effector=current.end_effector,
        held_object=held,
        grasp=grasp if held is not None else None,
    )
