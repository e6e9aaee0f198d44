"""Rule-based motions that take and set down: grasp (from above or by a container's rim), lift,
place on, into or beside an object or on a part of the table, and release.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from langmp import desk_geometry
from langmp.angles import wrap_half_turn
from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, YAW, Z
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject
from langmp.policy.goal import anchor_goal, object_yaw
from langmp.policy.rule_based import desk
from langmp.policy.rule_based.fit_check import WORK_TOLERANCE_M
from langmp.policy.rule_based.grasp import (
    HANG_REFUSAL,
    SEAM_BELOW_TOP_M,
    RimGrasp,
    fixture_yaw,
    grasp_dyaw,
    rim_grasp,
    round_grasp_yaw,
    seam_pinch,
)
from langmp.policy.rule_based.motions.context import (
    APPROACH_SPEED_M_S,
    RETRY_DEEPER_M,
    RETRY_HIGHER_M,
    BuiltPath,
    MotionContext,
    xy_m,
)
from langmp.policy.rule_based.motions.travel import path_end_yaw, travel_above
from langmp.policy.rule_based.paths import PathBuilder
from langmp.policy.subtask import TABLE, Action, Direction, Relation
from langmp.robot import RobotDescription

BESIDE_RELEASE_ABOVE_TABLE_M = 0.012
"""Where a held object's bottom is let go when placed beside something, above the table."""
RIM_RAISE_M: Final = 0.05
"""How far a container pinched by its rim is raised before the hand comes over its center:
clear of the table, though it hangs tilted from the pinch."""
FIXTURE_GAP_M: Final = 0.012
"""Least height of the fingertips above a fixture the held object is lowered into (they do
not fit down a slot beside it), with room for the fitted DMP's few millimeters of error."""


def grasp(ctx: MotionContext) -> BuiltPath:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    builder = PathBuilder(start)
    if start[GRIPPER] > 0.05:
        builder.gripper(0.0)
    rim = rim_grasp(obj, ctx.robot.tool, np.zeros(2), float(start[YAW]))
    if rim is not None:
        return _grasp_rim(ctx, obj, builder, rim)
    fitted = grasp_dyaw(obj, ctx.robot.tool, float(start[YAW]))
    grasp_z = max(float(obj.top_height_m) - 0.03, float(obj.position_m[2]), ctx.min_z + 0.001)
    if seam_pinch(obj, ctx.robot.tool):
        grasp_z = float(obj.top_height_m) - SEAM_BELOW_TOP_M
    grasp_z = max(
        ctx.min_z,
        grasp_z - RETRY_DEEPER_M * ctx.correction.generic_rounds + ctx.dz_m,
    )
    if (
        fitted is None
    ):  # round: any yaw grasps it, so the one that keeps the hand off its neighbours
        yaw = round_grasp_yaw(
            obj, ctx.scene.objects, ctx.robot.tool, float(start[YAW]),
            grasp_z + ctx.robot.tool.palm_above_tcp_m,
        )  # fmt: skip
        dyaw = (
            ctx.keep_yaw(obj)
            if yaw == float(start[YAW])
            else float(wrap_half_turn(yaw - object_yaw(obj)))
        )
    else:
        dyaw = fitted
    goal = anchor_goal(obj, grasp_z - float(obj.position_m[2]), dyaw, float(start[YAW]))
    travel_above(builder, ctx, xy_m(obj), float(goal[YAW]), float(obj.top_height_m))
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S).mark(
        f"the grasp pose on the {obj.name}", WORK_TOLERANCE_M
    )
    builder.gripper(1.0)
    return BuiltPath(builder.build(), obj, f"grasp at z {grasp_z:.3f} m")


def _grasp_rim(
    ctx: MotionContext, obj: SceneObject, builder: PathBuilder, rim: RimGrasp
) -> BuiltPath:
    """Pinch a wide container's rim, then raise it a little and come over its center, where the
    subtask's goal is anchored (the container hangs from the pinch, clear of the table)."""
    grasp_z = max(ctx.min_z, rim.z_m - RETRY_DEEPER_M * ctx.correction.generic_rounds + ctx.dz_m)
    at_xy = rim.xy_m + ctx.shift
    travel_above(builder, ctx, at_xy, rim.yaw_rad, float(obj.top_height_m))
    builder.move_to([*at_xy, grasp_z, rim.yaw_rad], speed_m_s=APPROACH_SPEED_M_S).mark(
        f"the grasp pose on the {obj.name}'s rim", WORK_TOLERANCE_M
    )
    builder.gripper(1.0)
    end_z = grasp_z + RIM_RAISE_M
    builder.move_to([*at_xy, end_z, rim.yaw_rad], speed_m_s=APPROACH_SPEED_M_S / 2)
    dyaw = float(wrap_half_turn(rim.yaw_rad - object_yaw(obj)))
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), dyaw, rim.yaw_rad)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S / 2)
    return BuiltPath(builder.build(), obj, f"pinch the rim at z {grasp_z:.3f} m")


def lift(ctx: MotionContext) -> BuiltPath:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    target_z = float(start[Z]) + 0.12 + RETRY_HIGHER_M * ctx.correction.generic_rounds + ctx.dz_m
    dz = target_z - float(obj.position_m[2])
    goal = anchor_goal(obj, dz, ctx.keep_yaw(obj), float(start[YAW]))
    builder = PathBuilder(start)
    builder.move_to([start[0], start[1], target_z, start[YAW]], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    builder.dwell(0.3)
    return BuiltPath(builder.build(), obj, f"lift to z {target_z:.3f} m")


def place(ctx: MotionContext) -> BuiltPath:
    """PLACE / PUT / MOVE / DROP / INSERT / HANG / CARRY (CARRY keeps holding) of object TO
    target; with a relation, beside the target on the table."""
    if ctx.subtask.target == TABLE:
        return _place_on_table(ctx)
    action = ctx.subtask.action
    relation = ctx.subtask.relation
    held = ctx.obj(ctx.subtask.object)
    target = ctx.obj(ctx.subtask.target or ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    release_xy = xy_m(target)
    bottom = float(target.top_height_m) + 0.01
    if target.label == desk.DRAWER:  # over the open tray, clear of its front panel
        release_xy = desk.drop_xy_m(target)
        bottom = max(bottom, desk_geometry.DRAWER_FRONT_M + 0.02)
    if relation is not None:
        release_xy = _beside_xy(ctx, held, target, relation.side)
        bottom = ctx.table_z + BESIDE_RELEASE_ABOVE_TABLE_M
    elif action is Action.DROP:
        bottom = float(target.top_height_m) + 0.06
    elif action is Action.INSERT:
        bottom = float(target.top_height_m) - 0.3 * float(target.extent_m[2])
    elif action is Action.CARRY:
        bottom = float(target.top_height_m) + 0.03
    release_xy = release_xy + ctx.shift
    release_z = max(ctx.min_z, bottom + ctx.hang_m + ctx.dz_m)
    if action in (Action.INSERT, Action.HANG):
        yaw, release_z = _to_fixture(ctx, held, target, yaw, release_z)
    elif desk.is_block(held) and desk.is_block(target):  # stacked along, not across the base
        yaw = fixture_yaw(held, target, yaw)
    builder = PathBuilder(start)
    travel_above(builder, ctx, release_xy, yaw, float(target.top_height_m))
    builder.move_to([release_xy[0], release_xy[1], release_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.mark(f"the release pose at the {target.name}", WORK_TOLERANCE_M)
    if action is Action.CARRY:
        end_z = release_z
    else:
        builder.gripper(0.0)
        end_z = max(release_z + 0.08, float(target.top_height_m) + 0.05)
        builder.move_to([release_xy[0], release_xy[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    end_yaw = yaw if action is Action.CARRY else path_end_yaw(ctx, release_xy, yaw)
    dyaw = float(wrap_half_turn(end_yaw - object_yaw(target)))
    current = yaw if end_yaw == yaw else float(start[YAW])
    goal = anchor_goal(target, end_z - float(target.position_m[2]), dyaw, current)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return BuiltPath(builder.build(), target, f"release at z {release_z:.3f} m")


def _to_fixture(
    ctx: MotionContext, held: SceneObject, fixture: SceneObject, yaw: float, release_z: float
) -> tuple[float, float]:
    """The yaw and release height for putting ``held`` into ``fixture`` (INSERT): turned so its
    length lies along the fixture's, let go with the fingertips just above the fixture's top
    so it drops the rest of the way in. HANG is refused (``HANG_REFUSAL``)."""
    if ctx.subtask.action is Action.HANG:
        raise PlanningError(HANG_REFUSAL)
    above = float(fixture.top_height_m) + ctx.finger_m + FIXTURE_GAP_M + ctx.dz_m
    return fixture_yaw(held, fixture, yaw), max(release_z, above)


def _away_from(ctx: MotionContext, target: SceneObject) -> FloatArray:
    """For "near": the side of the target facing the gripper, so the arm does not reach over."""
    offset = ctx.arm.pose[:2] - xy_m(target)
    norm = float(np.linalg.norm(offset))
    return offset / norm if norm > 1e-6 else np.array([-1.0, 0.0])


BESIDE_GAP_M: Final = 0.03
"""Free table left between a placed object's footprint and the one it is set beside."""
NEAR_TURNS_RAD: Final = tuple(
    sign * k * np.pi / 6 for k in range(7) for sign in ((1.0,) if k in (0, 6) else (1.0, -1.0))
)
"""Sides tried for "near", from the one facing the gripper round to the far one."""


def _half_width_m(obj: SceneObject, direction: FloatArray) -> float:
    """How far ``obj``'s footprint reaches from its center along the unit ``direction``."""
    if obj.yaw_rad is None:
        return float(max(obj.extent_m[0], obj.extent_m[1]) / 2)
    c, s = np.cos(obj.yaw_rad), np.sin(obj.yaw_rad)
    along_x = abs(float(direction @ np.array([c, s])))
    along_y = abs(float(direction @ np.array([-s, c])))
    return float(along_x * obj.extent_m[0] / 2 + along_y * obj.extent_m[1] / 2)


def _beside_xy(
    ctx: MotionContext, held: SceneObject, target: SceneObject, side: Direction | None
) -> FloatArray:
    """Where ``held`` is let go beside ``target``, ``BESIDE_GAP_M`` between their footprints:
    on ``side``, or for "near" the side facing the gripper, turned until ``held`` lands clear
    of every other object (a bottle standing on the way there)."""
    facing = _away_from(ctx, target)
    turns = (0.0,) if side is not None else NEAR_TURNS_RAD
    others = ctx.obstacles(skip=(held.name, target.name))
    spots = []
    for turn in turns:
        c, s = np.cos(turn), np.sin(turn)
        way = side.unit_xy if side is not None else np.array([[c, -s], [s, c]]) @ facing
        reach = _half_width_m(target, way) + _half_width_m(held, way) + BESIDE_GAP_M
        spots.append(xy_m(target) + way * reach)
    for spot in spots:
        if _hand_clear(ctx, spot) and all(
            float(np.linalg.norm(spot - o.center_xy)) >= o.radius_m + held.footprint_radius_m
            for o in others
        ):
            return spot
    return spots[0]


HAND_HALF_DEPTH_M: Final = 0.03
"""Half the hand's thickness across its long (closing) axis."""


def _hand_clear(ctx: MotionContext, spot: FloatArray) -> bool:
    """Whether the hand, long across the fingers, misses everything taller than its palm when
    the held object is let go at ``spot`` with the gripper's current yaw."""
    tool = ctx.robot.tool
    palm_z = ctx.table_z + BESIDE_RELEASE_ABOVE_TABLE_M + ctx.hang_m + tool.palm_above_tcp_m
    yaw = float(ctx.arm.pose[YAW])
    half = 0.5 * tool.hand_width_m * np.array([-np.sin(yaw), np.cos(yaw)])
    for o in ctx.obstacles():
        if o.top_m <= palm_z:
            continue
        along = float(np.clip((o.center_xy - spot) @ half / (half @ half), -1.0, 1.0))
        if (
            float(np.linalg.norm(o.center_xy - spot - along * half))
            < o.radius_m + HAND_HALF_DEPTH_M
        ):
            return False
    return True


TABLE_SIDE_FRACTION: Final = 0.25
"""A side of the table ("the left of the table") is this fraction of its size off its center."""


def _table_xy(robot: RobotDescription, relation: Relation | None) -> FloatArray:
    """The table's center, or the middle of the half that ``relation`` names."""
    center = np.asarray(robot.table_center_xy_m, dtype=np.float64)
    side = relation.side if relation is not None else None
    if side is None:
        return center
    return center + side.unit_xy * np.asarray(robot.table_size_xy_m) * TABLE_SIDE_FRACTION


def _place_on_table(ctx: MotionContext) -> BuiltPath:
    """PLACE(x) TO (table): set the held object down on a part of the table, which has no pose
    to anchor the goal to; the path ends back above where the object was picked up, so the
    goal is anchored to the held object as perceived in the hand at the start."""
    held = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    release_xy = _table_xy(ctx.robot, ctx.subtask.relation) + ctx.shift
    bottom = ctx.table_z + BESIDE_RELEASE_ABOVE_TABLE_M
    release_z = max(ctx.min_z, bottom + ctx.hang_m + ctx.dz_m)
    builder = PathBuilder(start)
    travel_above(builder, ctx, release_xy, yaw, ctx.table_z)
    builder.move_to([release_xy[0], release_xy[1], release_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.mark("the release pose on the table", WORK_TOLERANCE_M)
    builder.gripper(0.0)
    builder.move_to(
        [release_xy[0], release_xy[1], release_z + 0.08, yaw], speed_m_s=APPROACH_SPEED_M_S
    )
    back_z = travel_above(builder, ctx, xy_m(held), yaw, ctx.table_z)
    goal = anchor_goal(held, back_z - float(held.position_m[2]), ctx.keep_yaw(held), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return BuiltPath(builder.build(), held, f"release on the table at z {release_z:.3f} m")


def release(ctx: MotionContext) -> BuiltPath:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    builder = PathBuilder(start)
    builder.gripper(0.0)
    end_z = float(start[Z]) + 0.06
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), ctx.keep_yaw(obj), float(start[YAW]))
    builder.move_to([start[0], start[1], end_z, start[YAW]], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return BuiltPath(builder.build(), obj, "release")
