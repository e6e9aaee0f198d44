"""Rule-based motions that move a held tool (or the closed gripper) over a surface: circles for
wiping and stirring, outlines for drawing.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from langmp.constants import YAW, Z
from langmp.policy.goal import anchor_goal
from langmp.policy.rule_based.motions.context import (
    APPROACH_SPEED_M_S,
    BuiltPath,
    MotionContext,
    bottom_m,
    xy_m,
)
from langmp.policy.rule_based.motions.travel import travel_above
from langmp.policy.rule_based.paths import PathBuilder, shape_outline, smooth_loop_samples
from langmp.policy.subtask import Shape

WIPE_SPEED_M_S: Final = 0.1
"""Path speed of a wipe or stir stroke (the tool, pressed 4 mm on the surface, lags about 5 mm)."""

FINGERTIP_GAP_M: Final = 0.003
"""Least height of the fingertips above a surface a held tool is wiped over."""


def circles(ctx: MotionContext, *, stir: bool) -> BuiltPath:
    surface = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    builder = PathBuilder(start)
    held_surface = surface.name == ctx.arm.held
    if ctx.arm.held is None:
        builder.gripper(1.0, settle_s=0.4)
    hang = ctx.hang_m if ctx.arm.held is not None else ctx.finger_m
    if held_surface:  # "wipe the table" with the held tool: circle where the tool is
        center = start[:2].copy()
        contact = hang - 0.004
        radius = 0.06
    elif stir:
        center = xy_m(surface)
        contact = bottom_m(surface) + 0.03 + hang
        radius = max(0.008, 0.2 * float(min(surface.extent_m[:2])) / 2)
    else:
        center = xy_m(surface)
        # Press the tool 4 mm, but keep the fingertips off the surface: high-friction pads
        # dragged over it stop the hand (a sponge grasped low leaves them below its bottom).
        top = float(surface.top_height_m)
        contact = max(top + hang - 0.004, top + ctx.finger_m + FINGERTIP_GAP_M)
        radius = max(0.015, 0.4 * float(min(surface.extent_m[:2])) / 2)
    contact = max(ctx.min_z, contact + ctx.dz_m)
    center = center + ctx.shift
    if not held_surface:
        travel_above(builder, ctx, center, yaw, float(surface.top_height_m))
    builder.move_to([center[0], center[1], contact + 0.02, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([center[0] + radius, center[1], contact, yaw], speed_m_s=0.06)
    loop = smooth_loop_samples(center, radius, 1.5 if not stir else 2.0, 31)
    points = np.column_stack((loop, np.full(len(loop), contact), np.full(len(loop), yaw)))
    builder.curve(points, speed_m_s=WIPE_SPEED_M_S)
    end_z = contact + 0.03
    goal = anchor_goal(surface, end_z - float(surface.position_m[2]), ctx.keep_yaw(surface), yaw)
    builder.move_to(goal, speed_m_s=0.06)
    return BuiltPath(
        builder.build(), surface, f"{'stir' if stir else 'wipe'} radius {radius:.3f} m"
    )


def draw(ctx: MotionContext) -> BuiltPath:
    surface = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    shape = ctx.subtask.shape or Shape.CIRCLE
    on_table = surface.name == ctx.arm.held
    center = start[:2].copy() if on_table else xy_m(surface)
    surface_top = ctx.table_z if on_table else float(surface.top_height_m)
    hang = ctx.hang_m if ctx.arm.held is not None else ctx.finger_m
    contact = max(ctx.min_z, surface_top + hang - 0.003 + ctx.dz_m)
    size = 0.08 if on_table else min(0.08, 0.6 * float(min(surface.extent_m[:2])))
    outline = shape_outline(shape, center + ctx.shift, size)
    builder = PathBuilder(start)
    hover = contact + 0.03
    if not on_table:
        travel_above(builder, ctx, outline[0], yaw, surface_top)
    builder.move_to([outline[0][0], outline[0][1], hover, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([outline[0][0], outline[0][1], contact, yaw], speed_m_s=0.05)
    points = np.column_stack((outline, np.full(len(outline), contact), np.full(len(outline), yaw)))
    builder.curve(points, speed_m_s=0.06)
    builder.move_by(dz=0.04, speed_m_s=0.05)
    end_z = float(builder.current[Z])
    goal = anchor_goal(surface, end_z - float(surface.position_m[2]), ctx.keep_yaw(surface), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return BuiltPath(builder.build(), surface, f"draw a {shape.lower()}, {size:.2f} m")
