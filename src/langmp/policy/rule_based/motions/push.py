"""Rule-based motions that shove an object over the table: push or slide it a way or toward
another object, and knock it over.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from langmp.angles import half_turn_near, wrap_half_turn
from langmp.arrays import FloatArray
from langmp.constants import YAW
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject
from langmp.policy.goal import anchor_goal, object_yaw
from langmp.policy.rule_based import desk
from langmp.policy.rule_based.motions.context import (
    APPROACH_SPEED_M_S,
    TRAVEL_SPEED_M_S,
    BuiltPath,
    MotionContext,
    away_from_base,
    bottom_m,
    xy_m,
)
from langmp.policy.rule_based.motions.travel import mid_wrist_yaw, path_end_yaw, travel_above
from langmp.policy.rule_based.paths import PathBuilder
from langmp.policy.subtask import Direction

PUSH_FINGERTIP_GAP_M: Final = 0.01
"""A push runs its fingertips this high over the table: as low as it safely can, because an
object pushed above its radius over its friction coefficient (a can: 3.3 cm / 0.35, 9.4 cm)
tips instead of sliding, and the palm, 5 cm above the TCP, pushes too."""
WRIST_ABOVE_TCP_M: Final = 0.09
"""Where the wrist's round bottom (the Panda's link 7, a 6.4 cm capsule ending 8.5 cm above the
TCP) is, above the TCP, over the edge of an object the palm pushes."""
WRIST_ROUND_M: Final = 0.06
"""Above this much over ``WRIST_ABOVE_TCP_M`` the wrist meets an object's side, not its edge."""
WRIST_CLEARANCE_M: Final = 0.02
MAX_PUSH_TCP_M: Final = 0.05
"""Highest TCP of a push above the object's bottom: the palm (from 3.6 cm above the TCP) stays
under where a can or bottle (6.6 cm wide, friction 0.35) starts to tip, 9.4 cm."""
MAX_HOMEWARD_COS: Final = -0.5
"""A push more than 120 degrees from straight away from the base runs toward the base."""
PALM_LEAD_M: Final = 0.025
"""How far the palm's front is ahead of the TCP when the hand's narrow side faces a push."""
PUSH_SPEED_M_S: Final = 0.05
PUSH_TRAVEL_M: Final = 0.15
"""How far a push in a direction ("towards the right") moves the object."""
PUSH_STOP_SHORT_M: Final = 0.025
"""A push to an object stops this short of touching it, so it is not shoved along."""


def _half_extent_along(obj: SceneObject, direction: FloatArray) -> float:
    """Half the object's footprint along ``direction`` (its oriented box; round: its radius)."""
    relative = float(np.arctan2(direction[1], direction[0])) - object_yaw(obj)
    return float(
        abs(obj.extent_m[0] / 2 * np.cos(relative)) + abs(obj.extent_m[1] / 2 * np.sin(relative))
    )


def push_yaw(direction: FloatArray, current_yaw_rad: float) -> float:
    """The hand's narrow side (its x) faces the push, so its 20 cm width across the fingers
    does not sweep over the object; the half turn nearest the current yaw, as a DMP goal's yaw
    is taken (``anchor_goal``)."""
    return half_turn_near(float(np.arctan2(direction[1], direction[0])), current_yaw_rad)


def _push_height(ctx: MotionContext, obj: SceneObject) -> float:
    """The TCP height of a push: fingertips just over the table, unless the object's top would
    meet the wrist's rounded bottom, which presses its edge down and tips it; then just high
    enough to pass over it, the palm still low enough to slide the object upright."""
    bottom, top = bottom_m(obj), float(obj.top_height_m)
    contact = max(ctx.min_z + 0.005, min(bottom + ctx.finger_m + PUSH_FINGERTIP_GAP_M, top - 0.01))
    wrist_m = contact + WRIST_ABOVE_TCP_M
    if wrist_m - WRIST_CLEARANCE_M < top < wrist_m + WRIST_ROUND_M:
        contact = min(top - WRIST_ABOVE_TCP_M + WRIST_CLEARANCE_M, bottom + MAX_PUSH_TCP_M)
    return contact


def _refuse_tall_push_home(ctx: MotionContext, obj: SceneObject, direction: FloatArray) -> None:
    """A low push toward the base puts the forearm's wrist over the object: refuse it for an
    object tall enough to meet the wrist's side, rather than run into it."""
    radial = away_from_base(xy_m(obj))
    reaches_wrist = float(obj.top_height_m) > (
        _push_height(ctx, obj) + WRIST_ABOVE_TCP_M + WRIST_ROUND_M
    )
    if reaches_wrist and float(direction @ radial) < MAX_HOMEWARD_COS:
        raise PlanningError(
            f"cannot push the {obj.name} toward the robot: it stands "
            f"{float(obj.top_height_m) - bottom_m(obj):.2f} m tall and the wrist, which trails "
            "the hand toward the base, would hit it; push it sideways or away instead"
        )


def push(ctx: MotionContext, *, slide: bool) -> BuiltPath:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    center = xy_m(obj)
    target = ctx.scene.get(ctx.subtask.target) if ctx.subtask.target else None
    if target is not None:
        offset = xy_m(target) - center
        distance = float(np.linalg.norm(offset))
        direction = offset / max(distance, 1e-6)
        reach = _half_extent_along(obj, direction) + _half_extent_along(target, -direction)
        travel = max(0.02, distance - reach - PUSH_STOP_SHORT_M)
    else:
        direction = (ctx.subtask.direction or Direction.FORWARD).unit_xy
        travel = desk.PUSH_TRAVEL_M.get(obj.label, PUSH_TRAVEL_M)
    radius = _half_extent_along(obj, direction)
    if not slide:
        _refuse_tall_push_home(ctx, obj, direction)
    yaw_reference = mid_wrist_yaw(ctx, center) if desk.is_desk(ctx.scene) else float(start[YAW])
    yaw = float(start[YAW]) if slide else push_yaw(direction, yaw_reference)
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    if slide:
        contact = max(ctx.min_z, float(obj.top_height_m) + ctx.finger_m - 0.006)
        begin = center
        finish = center + direction * travel
    else:
        contact = _push_height(ctx, obj)
        begin = center - direction * (radius + PALM_LEAD_M + 0.02)
        finish = center + direction * (travel - radius - PALM_LEAD_M)
    contact = max(ctx.min_z, contact + ctx.dz_m)
    begin, finish = begin + ctx.shift, finish + ctx.shift
    cruise = travel_above(builder, ctx, begin, float(start[YAW]), float(obj.top_height_m))
    builder.move_to([begin[0], begin[1], cruise, yaw])  # turn where nothing is under the hand
    builder.move_to([begin[0], begin[1], contact, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([finish[0], finish[1], contact, yaw], speed_m_s=PUSH_SPEED_M_S)
    anchor = target if target is not None else obj
    end_z = max(float(anchor.top_height_m), float(obj.top_height_m)) + 0.08
    builder.move_to([finish[0], finish[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    end_yaw = path_end_yaw(ctx, finish, yaw)
    dyaw = float(wrap_half_turn(end_yaw - object_yaw(anchor)))
    current = yaw if end_yaw == yaw else float(start[YAW])
    goal = anchor_goal(anchor, end_z - float(anchor.position_m[2]), dyaw, current)
    builder.move_to(goal, speed_m_s=TRAVEL_SPEED_M_S)
    return BuiltPath(builder.build(), anchor, f"push {travel:.3f} m")


def knock_over(ctx: MotionContext) -> BuiltPath:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    center = xy_m(obj)
    direction = away_from_base(center)  # topple it away from the robot
    radius = float(max(obj.extent_m[0], obj.extent_m[1]) / 2)
    height = float(obj.top_height_m) - bottom_m(obj)
    contact = max(ctx.min_z + 0.01, float(obj.top_height_m) - 0.25 * height + ctx.dz_m)
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    begin = center - direction * (radius + 0.05)
    finish = center + direction * (radius + 0.02)
    travel_above(builder, ctx, begin, yaw, float(obj.top_height_m))
    builder.move_to([begin[0], begin[1], contact, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([finish[0], finish[1], contact, yaw], speed_m_s=0.15)
    end_z = float(obj.top_height_m) + 0.1
    builder.move_to([finish[0], finish[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), ctx.keep_yaw(obj), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return BuiltPath(builder.build(), obj, "knock over")
