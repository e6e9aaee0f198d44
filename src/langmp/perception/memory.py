"""Perception across looks: what one frame cannot tell, the previous look can.

A hand covers what it grasps, a container hides what was dropped in it, and the footprint of a
nearly round object gives a different yaw from each view. ``track_scene(previous, current)``
merges the new look into the last one, so the scene the model reads does not vanish, drift,
shrink or flip:

- objects are matched to the previous look by label, nearest first (the held one where the
  hand has carried it);
- the held object keeps its size (and yaw) from before the grasp, and its pose follows the tool
  by the offset measured when the grasp was first seen (``_in_hand``), for as long as the
  fingers stay closed on it (their opening within ``GRASP_WIDTH_TOLERANCE_M``); when more of it
  is seen than ever (a spoon lifted out of a mug) that view replaces the estimate; after
  release it is estimated afresh;
- an object that shows less than ``COVERED_SHARE`` of its previous pixels without having moved
  by half its size, or is not seen at all, keeps its last confident estimate and is marked
  hidden; one hidden over a container's footprint is in that container, resting on its bottom;
- an object that has not moved (center within ``STILL_M``) keeps its yaw rule's outcome: round
  stays round, and its yaw stays, until it moves;
- fingers closed on an object that no look saw in the hand (the hand hides all of it) hold the
  remembered object the held rule picks, as if it had been seen there.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Final

import numpy as np

from langmp.angles import wrap_half_turn
from langmp.perception.describe import number_duplicates, scene_order_key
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


def _rotate_z(vector_m: np.ndarray, angle_rad: float) -> np.ndarray:
    cos, sin = np.cos(angle_rad), np.sin(angle_rad)
    x, y, z = (float(v) for v in vector_m[:3])
    return np.array([cos * x - sin * y, sin * x + cos * y, z])


def grasp_of(obj: SceneObject, end_effector: EndEffectorState) -> Grasp:
    """Where ``obj`` sits in the tool's yaw frame now."""
    offset = _rotate_z(obj.position_m - end_effector.position_m, -end_effector.yaw_rad)
    yaw_offset = None if obj.yaw_rad is None else obj.yaw_rad - end_effector.yaw_rad
    return Grasp(obj.name, offset, yaw_offset, end_effector.gripper_width_m)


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
            bottom_m = float(other.position_m[2] - 0.5 * other.extent_m[2])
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
            grasp = grasp_of(current.get(current.held_object), end_effector)
        return replace(current, grasp=grasp)
    holding = (
        previous.grasp
        if previous.grasp is not None
        and gripper_closed_on_something(end_effector, config)
        and abs(end_effector.gripper_width_m - previous.grasp.width_m) <= GRASP_WIDTH_TOLERANCE_M
        else None
    )
    before = [
        carried(obj, holding, end_effector) if holding and obj.name == holding.name else obj
        for obj in previous.objects
    ]
    matched = _match(before, current.objects)
    merged: list[SceneObject] = []
    held_index: int | None = None
    newly_held: SceneObject | None = None
    for j, now in enumerate(current.objects):
        i = matched.get(j)
        if i is None:
            merged.append(now)
        elif holding is not None and before[i].visibility is Visibility.HELD:
            held_index = len(merged)
            if now.n_pixels > before[i].n_pixels:  # more of it in view than ever: re-anchor
                merged.append(replace(now, visibility=Visibility.HELD, support=None))
                holding = replace(grasp_of(now, end_effector), width_m=holding.width_m)
            else:
                merged.append(before[i])
        elif _covered(now, before[i]) and before[i].visibility is not Visibility.HELD:
            merged.append(replace(before[i], visibility=Visibility.HIDDEN))
        else:
            merged.append(_steady(now, before[i]))
        if i is not None and holding is None and now.name == current.held_object:
            newly_held = _in_hand(before[i], now, end_effector)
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
    merged = [
        _settled(obj, merged) if obj.visibility is Visibility.HIDDEN and k != held_index else obj
        for k, obj in enumerate(merged)
    ]
    grasp = holding
    if newly_held is not None and held_index is not None:
        grasp = grasp_of(newly_held, end_effector)
        merged[held_index] = carried(newly_held, grasp, end_effector)
    return _renamed(current, merged, held_index, grasp)


def _in_hand(before: SceneObject, now: SceneObject, end_effector: EndEffectorState) -> SceneObject:
    """A newly held object: its size and yaw from before the grasp; where it sits in the hand,
    its footprint center from before when the tool is still over it (the fingers closed where
    it was; the hand covers the footprint now), and its top as seen now."""
    over = footprint_contains(before, end_effector.position_m)
    xy = before.position_m[:2] if over else now.position_m[:2]
    center_z = now.top_height_m - 0.5 * float(before.extent_m[2])
    position = np.array([*xy, center_z])
    return replace(before, position_m=position, top_height_m=now.top_height_m)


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
