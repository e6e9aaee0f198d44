"""How a rule-based path gets from where the hand is to above where it works, over whatever
lies on the way (``travel_above``), and which yaw it ends at so the wrist keeps room to turn.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from langmp.arrays import FloatArray
from langmp.constants import YAW, Z
from langmp.policy.rule_based import desk
from langmp.policy.rule_based.fit_check import APPROACH_TOLERANCE_M
from langmp.policy.rule_based.motions.context import MotionContext
from langmp.policy.rule_based.paths import PathBuilder, route_top

LEAD_IN_GAP_M: Final = 0.02
"""Lowest gap under the held object's bottom over anything on a lead-in's corridor."""


def travel_above(
    builder: PathBuilder, ctx: MotionContext, target_xy: FloatArray, yaw: float, end_top_m: float
) -> float:
    """Rise to a safe height if needed, then travel (descending if high) above ``target_xy``
    while turning to ``yaw``; return the height reached."""
    here = builder.current
    if float(np.linalg.norm(here[:2] - target_xy)) < 0.02:  # already above it
        builder.move_to([here[0], here[1], here[Z], yaw])
        return float(here[Z])
    cruise = ctx.cruise_z(here[:2], target_xy, end_top_m)
    routing = ctx.routing
    if here[Z] < cruise - 1e-3:
        rise_xy = here[:2] + routing.lead_in_fraction * (target_xy - here[:2])
        lead_top = route_top(
            here[:2], rise_xy, ctx.obstacles(), ctx.held_radius_m + 0.05, ctx.table_z
        )
        if lead_top + ctx.hang_m + LEAD_IN_GAP_M > here[Z]:
            rise_xy = here[:2]
        builder.move_to([*rise_xy, cruise, here[YAW]], speed_m_s=routing.rise_speed_m_s)
    builder.move_to([target_xy[0], target_xy[1], cruise, yaw], speed_m_s=routing.travel_speed_m_s)
    builder.mark("the approach at cruise height", APPROACH_TOLERANCE_M)
    return cruise


def mid_wrist_yaw(ctx: MotionContext, xy: FloatArray) -> float:
    """The yaw at ``xy`` in the middle of what the wrist turns through there (the envelope's
    ``yaw_from_azimuth_range_rad``), or the current yaw when the robot states no such range: a
    hand that works a handle turned from there does not run the wrist into its stop."""
    turn = ctx.robot.envelope.yaw_from_azimuth_range_rad
    if turn is None:
        return float(ctx.arm.pose[YAW])
    return float(np.arctan2(xy[1], xy[0]) + (turn[0] + turn[1]) / 2)


YAW_GOAL_MARGIN_RAD: Final = 0.15


def _within_half_turn(yaw_rad: float, start_yaw_rad: float) -> float:
    """``yaw_rad``, or the yaw on the way back from it to the start that is a quarter turn (less
    a margin) from the start: a DMP's goal yaw is the half turn of its anchored yaw nearest the
    start yaw (``anchor_goal``), so a path must end within a quarter turn of where it began."""
    limit = np.pi / 2 - YAW_GOAL_MARGIN_RAD
    offset = yaw_rad - start_yaw_rad
    return yaw_rad if abs(offset) <= limit else start_yaw_rad + float(np.sign(offset)) * limit


def path_end_yaw(ctx: MotionContext, xy: FloatArray, work_yaw_rad: float) -> float:
    """The yaw a path ends at: its working yaw, except on the desk, where a chain's next task
    starts where this one ends: there it turns back toward the middle of the wrist's range (as
    far as a path may end from its start yaw), so that the wrist does not creep to its stop
    task by task."""
    if not desk.is_desk(ctx.scene):
        return work_yaw_rad
    return _within_half_turn(mid_wrist_yaw(ctx, xy), float(ctx.arm.pose[YAW]))
