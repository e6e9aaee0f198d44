"""The rule-based motion that turns a block about z where it stands."""

from __future__ import annotations

from typing import Final

import numpy as np

from langmp.angles import wrap_half_turn
from langmp.constants import GRIPPER, YAW, Z
from langmp.policy.goal import anchor_goal, object_yaw
from langmp.policy.rule_based import desk
from langmp.policy.rule_based.fit_check import WORK_TOLERANCE_M
from langmp.policy.rule_based.grasp import grasp_dyaw
from langmp.policy.rule_based.motions.context import (
    APPROACH_SPEED_M_S,
    RETRY_DEEPER_M,
    BuiltPath,
    MotionContext,
    xy_m,
)
from langmp.policy.rule_based.motions.travel import mid_wrist_yaw, path_end_yaw, travel_above
from langmp.policy.rule_based.paths import PathBuilder
from langmp.policy.subtask import Direction

ROTATE_GRASP_BELOW_TOP_M: Final = 0.02
"""How far below a block's top the fingers pinch it to turn it: high enough that the fitted
DMP's dip under its path keeps the fingertips off the table."""


def rotate(ctx: MotionContext) -> BuiltPath:
    """Turn a block about z where it stands, set it down and let go (left is counter-clockwise
    seen from above). Not yet held, it is first grasped at the one of its grasp yaws (half turns
    apart) from which the wrist can make the turn: the yaw midway through the turn nearest the
    middle of the wrist's range (a separate GRASP would take the one nearest the hand's yaw, from
    which the turn may run the wrist into its stop)."""
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    turn = desk.ROTATE_TURN_RAD * (-1.0 if ctx.subtask.direction is Direction.RIGHT else 1.0)
    builder = PathBuilder(start)
    if ctx.arm.held != obj.name:
        if start[GRIPPER] > 0.05:
            builder.gripper(0.0)
        middle = mid_wrist_yaw(ctx, xy_m(obj))
        side = grasp_dyaw(obj, ctx.robot.tool, middle - turn / 2)
        first = object_yaw(obj) + (0.0 if side is None else side)
        grip_yaw = min(
            (first + k * np.pi for k in range(-3, 4)), key=lambda g: abs(g + turn / 2 - middle)
        )
        grasp_z = max(ctx.min_z, float(obj.top_height_m) - ROTATE_GRASP_BELOW_TOP_M)
        grasp_z += ctx.dz_m - RETRY_DEEPER_M * ctx.correction.generic_rounds
        travel_above(builder, ctx, xy_m(obj), grip_yaw, float(obj.top_height_m))
        builder.move_to(
            [*xy_m(obj), max(ctx.min_z, grasp_z), grip_yaw], speed_m_s=APPROACH_SPEED_M_S
        )
        builder.mark(f"the grasp pose on the {obj.name}", WORK_TOLERANCE_M)
        builder.gripper(1.0)
    builder.move_by(dz=0.01, speed_m_s=0.04)
    here = builder.current
    turned = float(here[YAW]) + turn
    builder.move_to([here[0], here[1], here[Z], turned], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_by(dz=-0.01, speed_m_s=0.04)
    builder.mark(f"the {obj.name} turned", WORK_TOLERANCE_M)
    builder.gripper(0.0)
    end_z = float(builder.current[Z]) + 0.08
    builder.move_by(dz=0.08, speed_m_s=APPROACH_SPEED_M_S)
    dyaw = float(wrap_half_turn(path_end_yaw(ctx, xy_m(obj), turned) - object_yaw(obj)))
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), dyaw, float(start[YAW]))
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return BuiltPath(builder.build(), obj, f"turn {np.degrees(turn):.0f} deg")
