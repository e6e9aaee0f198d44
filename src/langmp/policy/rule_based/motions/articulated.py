"""Rule-based motions that work a fixture's part: press a button, pull a plug or a lid open or
push it shut, and open or close the desk's drawer by its handle.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from langmp import desk_geometry
from langmp.angles import wrap_half_turn
from langmp.constants import YAW, Z
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject
from langmp.policy.goal import anchor_goal, object_yaw
from langmp.policy.rule_based import desk
from langmp.policy.rule_based.fit_check import WORK_TOLERANCE_M
from langmp.policy.rule_based.motions.context import (
    APPROACH_SPEED_M_S,
    BuiltPath,
    MotionContext,
    away_from_base,
    xy_m,
)
from langmp.policy.rule_based.motions.push import PALM_LEAD_M, PUSH_SPEED_M_S, push_yaw
from langmp.policy.rule_based.motions.travel import mid_wrist_yaw, path_end_yaw, travel_above
from langmp.policy.rule_based.paths import PathBuilder


def press(ctx: MotionContext) -> BuiltPath:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    hover = float(obj.top_height_m) + 0.06
    travel_above(builder, ctx, xy_m(obj), yaw, float(obj.top_height_m))
    depth = desk.PRESS_BELOW_TOP_M if obj.label == desk.BUTTON else 0.01
    press_z = max(ctx.min_z, float(obj.top_height_m) + ctx.finger_m - depth + ctx.dz_m)
    builder.move_to([*(xy_m(obj) + ctx.shift), press_z, yaw], speed_m_s=0.05)
    builder.dwell(0.3)
    dyaw = float(wrap_half_turn(path_end_yaw(ctx, xy_m(obj), yaw) - object_yaw(obj)))
    goal = anchor_goal(obj, hover - float(obj.position_m[2]), dyaw, yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return BuiltPath(builder.build(), obj, f"press to z {press_z:.3f} m")


PULL_OUT_M: Final = 0.06
"""How far a held part is pulled up to open it: a plug out of its socket (2 to 3 cm deep), a lid
off its rim."""
SCREWED_SHUT: Final = ("bottle", "jar", "cap")
"""Label words of things opened by unscrewing a cap, not by pulling."""


def open_close(ctx: MotionContext, *, open_: bool) -> BuiltPath:
    """Open: the held handle or plug is pulled straight up and let go; a bottle or a jar would
    need its cap unscrewed, which one DMP cannot do. Close: pushed shut from its near side."""
    obj = ctx.obj(ctx.subtask.object)
    if obj.label == desk.DRAWER:
        return _drawer(ctx, obj, open_=open_)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    radial = away_from_base(xy_m(obj))
    builder = PathBuilder(start)
    if open_ and set(obj.label.lower().split()) & set(SCREWED_SHUT):
        raise PlanningError(
            f"opening the {obj.name} means unscrewing its cap, about a full turn by "
            "regrasping (the wrist turns less than a turn); one DMP ends within a half turn of "
            "the yaw it starts at, and its bounded yaw weights cannot swing the wrist back and "
            "forth between regrasps, so the rule-based planner cannot unscrew a cap in one OPEN "
            "subtask"
        )
    if open_:  # holding the handle or plug: pull it straight up, let go, back off upward
        here = builder.current
        builder.move_by(dz=PULL_OUT_M, speed_m_s=0.04)
        builder.gripper(0.0)
        end_z = float(here[Z]) + PULL_OUT_M + 0.08
        builder.move_by(dz=0.08, speed_m_s=APPROACH_SPEED_M_S)
    else:  # push it away from the robot from its near side
        builder.gripper(1.0, settle_s=0.4)
        radius = obj.footprint_radius_m
        begin = xy_m(obj) - radial * (radius + 0.04)
        contact = max(ctx.min_z + 0.005, float(obj.position_m[2]))
        travel_above(builder, ctx, begin, yaw, float(obj.top_height_m))
        builder.move_to([begin[0], begin[1], contact, yaw], speed_m_s=APPROACH_SPEED_M_S)
        finish = begin + radial * 0.1
        builder.move_to([finish[0], finish[1], contact, yaw], speed_m_s=0.06)
        end_z = float(obj.top_height_m) + 0.08
        builder.move_by(dz=end_z - contact, speed_m_s=APPROACH_SPEED_M_S)
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), ctx.keep_yaw(obj), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return BuiltPath(builder.build(), obj, "open" if open_ else "close")


def _drawer(ctx: MotionContext, drawer: SceneObject, *, open_: bool) -> BuiltPath:
    """The desk's drawer by its handle, the gripper closed and its narrow side along the slide:
    to open, down into the gap behind the bar and pulled toward the robot; to close, down in
    front of the bar and pushed in to the housing's front (``langmp.policy.rule_based.desk``)."""
    start = ctx.arm.pose
    pull = np.array([-1.0, 0.0])
    yaw = push_yaw(pull, mid_wrist_yaw(ctx, xy_m(drawer)))
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    front = desk.handle_front_x_m(drawer)
    hand_z = max(ctx.min_z, desk_geometry.DRAWER_HANDLE_Z_M + ctx.dz_m)
    y = float(drawer.position_m[1])
    if open_:
        begin = desk.hook_xy_m(drawer) + ctx.shift
        finish = begin + pull * desk.DRAWER_PULL_M
    else:
        closed = desk.closed_handle_front_x_m(ctx.obj(desk.HOUSING))
        begin = np.array([front - PALM_LEAD_M - 0.01, y]) + ctx.shift
        finish = begin + np.array([closed - front + desk.DRAWER_OVERPUSH_M, 0.0])
    top = max(float(drawer.top_height_m), desk_geometry.DRAWER_FRONT_M)
    cruise = travel_above(builder, ctx, begin, yaw, top)
    builder.move_to([begin[0], begin[1], cruise, yaw])
    builder.move_to([begin[0], begin[1], hand_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.mark("the hand at the drawer's handle", WORK_TOLERANCE_M)
    builder.move_to([finish[0], finish[1], hand_z, yaw], speed_m_s=PUSH_SPEED_M_S)
    end_z = top + 0.08
    builder.move_to([finish[0], finish[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    end_yaw = path_end_yaw(ctx, finish, yaw)
    dyaw = float(wrap_half_turn(end_yaw - object_yaw(drawer)))
    goal = anchor_goal(drawer, end_z - float(drawer.position_m[2]), dyaw, float(start[YAW]))
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    moved = float(np.linalg.norm(finish - begin))
    return BuiltPath(
        builder.build(), drawer, f"{'pull' if open_ else 'push'} the handle {moved:.3f} m"
    )
