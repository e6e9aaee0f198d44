"""The rule-based planner's generator: geometric paths fitted to DMP weights.

For each subtask it builds a path from what perception reports (object centers, top heights,
sizes, yaws, the gripper's pose and what it holds): approach from above, lift over whatever lies
on the way, descend; circles for wiping and stirring; strokes for drawing; pushes from behind.
The path ends exactly at the DMP goal anchored at the subtask's goal object, and
``langmp.dmp.fit_weights`` turns it into the weights W. Nothing here reads simulator state.

On a retry it applies what ``feedback.interpret_feedback`` understood of the judge's words
(lower, higher, shift left/right/forward/back, more clearance after a collision); feedback it
does not understand gets the generic retry: grasp a little lower, clear obstacles a little
higher, the two corrections a judge most often asks for.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from langmp.angles import wrap_half_turn
from langmp.constants import (
    GRIPPER,
    GRIPPER_MAX_OPENING_M,
    N_CARTESIAN_DOFS,
    TCP_MIN_HEIGHT_M,
    YAW,
    Z,
)
from langmp.dmp import (
    CartesianDMP,
    DMPParameters,
    FitResult,
    basis_centers,
    cartesian_rollout,
    fit_weights,
)
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.calls import CallListener, PolicyCall, notify
from langmp.policy.generator import GenerationRequest, MotionPlan, SequenceRequest, plan_summary
from langmp.policy.goal import anchor_goal, object_yaw
from langmp.policy.rule_based.decomposer import compile_task
from langmp.policy.rule_based.feedback import NO_CORRECTION, Correction, interpret_feedback
from langmp.policy.rule_based.paths import (
    Obstacle,
    PathBuilder,
    PathPlan,
    route_top,
    sample_path,
    settle_gripper_events,
    shape_outline,
    smooth_loop_samples,
)
from langmp.policy.subtask import Subtask

FloatArray = NDArray[np.float64]

FINGER_BELOW_TCP_M = 0.009
FIT_FLOOR_MARGIN_M = 0.002
"""How far above the envelope's floor a fitted DMP's rollout must stay: the DMP is executed,
not the path it was fitted to, and the arm tracks it within millimeters."""
MIN_SAFE_HEIGHT_M = TCP_MIN_HEIGHT_M + FIT_FLOOR_MARGIN_M
"""Lowest TCP height a fitted DMP's rollout may reach (the envelope's floor plus the margin)."""
MIN_TCP_HEIGHT_M = MIN_SAFE_HEIGHT_M + 0.002
"""Lowest TCP height a planned path asks for: another 2 mm for the fit error (``GOOD_FIT_M``)."""
CLEARANCE_M = 0.06
"""Height kept above the top of anything on the route (plus the held object's hang)."""
MIN_CRUISE_M = 0.12
TRAVEL_SPEED_M_S = 0.3
APPROACH_SPEED_M_S = 0.12
RETRY_DEEPER_M = 0.006
RETRY_HIGHER_M = 0.03
FIT_REGULARIZATION = 1e-3
GOOD_FIT_M = 0.004
TAIL_FRACTIONS = (0.0, 0.25, 0.5, 0.8, 1.2)
"""Extra time at the goal, in fractions of the path's duration, tried in turn until the fit is
within ``GOOD_FIT_M``."""


@dataclass(frozen=True)
class ArmState:
    """Where the arm is and what it holds, as the planner believes: pose (x, y, z, yaw, closure),
    the held object's name and how far its bottom hangs below the tool point (m)."""

    pose: FloatArray
    held: str | None
    hang_m: float


def arm_state(scene: SceneState) -> ArmState:
    """The arm state from perception (the held object's hang from its perceived box)."""
    pose = np.asarray(scene.end_effector.pose, dtype=np.float64)
    if scene.held_object is None:
        return ArmState(pose, None, 0.0)
    held = scene.get(scene.held_object)
    bottom = float(held.position_m[2] - held.extent_m[2] / 2)
    return ArmState(pose, held.name, max(0.0, float(pose[Z]) - bottom))


def _radius(obj: SceneObject) -> float:
    return float(np.hypot(obj.extent_m[0], obj.extent_m[1]) / 2)


def _bottom(obj: SceneObject) -> float:
    return float(obj.position_m[2] - obj.extent_m[2] / 2)


def _xy(obj: SceneObject) -> FloatArray:
    return np.asarray(obj.position_m[:2], dtype=np.float64)


@dataclass(frozen=True)
class _Context:
    subtask: Subtask
    scene: SceneState
    arm: ArmState
    correction: Correction

    def obj(self, name: str | None) -> SceneObject:
        if name is None:
            raise PlanningError(f"subtask {self.subtask.text!r} needs an object")
        return self.scene.get(name)

    @property
    def hang_m(self) -> float:
        return self.arm.hang_m

    def obstacles(self, skip: tuple[str, ...] = ()) -> list[Obstacle]:
        return [
            Obstacle(_xy(o), _radius(o), float(o.top_height_m))
            for o in self.scene.objects
            if o.name != self.arm.held and o.name not in skip
        ]

    def cruise_z(self, a_xy: FloatArray, b_xy: FloatArray, end_top_m: float) -> float:
        held_radius = 0.0
        if self.arm.held is not None:
            held_radius = _radius(self.scene.get(self.arm.held))
        top = route_top(a_xy, b_xy, self.obstacles(), corridor_m=held_radius + 0.05)
        clearance = (
            CLEARANCE_M
            + RETRY_HIGHER_M * self.correction.generic_rounds
            + self.correction.clearance_m
        )
        return max(MIN_CRUISE_M, max(top, end_top_m) + self.hang_m + clearance)

    @property
    def dz_m(self) -> float:
        """Feedback's change of the working height (grasp, release, contact), m."""
        return self.correction.dz_m

    @property
    def shift(self) -> FloatArray:
        """Feedback's shift of the release or contact point in the base frame (x, y), m."""
        return self.correction.shift

    def keep_yaw(self, anchor: SceneObject) -> float:
        """The dyaw that keeps the gripper's current yaw (goal yaw modulo pi)."""
        return float(wrap_half_turn(float(self.arm.pose[YAW]) - object_yaw(anchor)))


def _travel(
    builder: PathBuilder, ctx: _Context, target_xy: FloatArray, yaw: float, end_top_m: float
) -> float:
    """Rise to a safe height if needed, then travel (descending if high) above ``target_xy``
    while turning to ``yaw``; return the height reached."""
    here = builder.current
    if float(np.linalg.norm(here[:2] - target_xy)) < 0.02:  # already above it
        builder.move_to([here[0], here[1], here[Z], yaw])
        return float(here[Z])
    cruise = ctx.cruise_z(here[:2], target_xy, end_top_m)
    if here[Z] < cruise - 1e-3:
        builder.move_to([here[0], here[1], cruise, here[YAW]], speed_m_s=APPROACH_SPEED_M_S * 1.5)
    builder.move_to([target_xy[0], target_xy[1], cruise, yaw], speed_m_s=TRAVEL_SPEED_M_S)
    return cruise


# --- one builder per kind of subtask ----------------------------------------------------------


@dataclass(frozen=True)
class _Built:
    path: PathPlan
    anchor: SceneObject
    note: str


def _grasp(ctx: _Context) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    builder = PathBuilder(start)
    if start[GRIPPER] > 0.05:
        builder.gripper(0.0)
    if obj.yaw_rad is None:
        dyaw = ctx.keep_yaw(obj)
        if float(min(obj.extent_m[0], obj.extent_m[1])) > GRIPPER_MAX_OPENING_M - 0.005:
            raise PlanningError(
                f"{obj.name} is {min(obj.extent_m[:2]):.3f} m across, wider than the gripper's "
                f"{GRIPPER_MAX_OPENING_M} m opening"
            )
    elif float(obj.extent_m[0]) <= GRIPPER_MAX_OPENING_M - 0.01:
        # both sides fit: close across whichever side needs the smaller wrist turn
        turns = [
            abs(float(wrap_half_turn(object_yaw(obj) + d - float(start[YAW]))))
            for d in (0.0, math.pi / 2)
        ]
        dyaw = 0.0 if turns[0] <= turns[1] else math.pi / 2
    elif float(obj.extent_m[1]) <= GRIPPER_MAX_OPENING_M - 0.01:
        dyaw = 0.0  # fingers close across the width
    else:
        raise PlanningError(
            f"{obj.name} is {obj.extent_m[0]:.3f} x {obj.extent_m[1]:.3f} m, too large for the "
            f"gripper's {GRIPPER_MAX_OPENING_M} m opening"
        )
    grasp_z = max(
        float(obj.top_height_m) - 0.03, float(obj.position_m[2]), MIN_TCP_HEIGHT_M + 0.001
    )
    grasp_z = max(
        MIN_TCP_HEIGHT_M,
        grasp_z - RETRY_DEEPER_M * ctx.correction.generic_rounds + ctx.dz_m,
    )
    goal = anchor_goal(obj, grasp_z - float(obj.position_m[2]), dyaw, float(start[YAW]))
    _travel(builder, ctx, _xy(obj), float(goal[YAW]), float(obj.top_height_m))
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    builder.gripper(1.0)
    return _Built(builder.build(), obj, f"grasp at z {grasp_z:.3f} m")


def _lift(ctx: _Context) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    target_z = float(start[Z]) + 0.12 + RETRY_HIGHER_M * ctx.correction.generic_rounds + ctx.dz_m
    dz = target_z - float(obj.position_m[2])
    goal = anchor_goal(obj, dz, ctx.keep_yaw(obj), float(start[YAW]))
    builder = PathBuilder(start)
    builder.move_to([start[0], start[1], target_z, start[YAW]], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    builder.dwell(0.3)
    return _Built(builder.build(), obj, f"lift to z {target_z:.3f} m")


_SIDE = {
    "NEAR": None,
    "LEFT_OF": (0.0, 1.0),
    "RIGHT_OF": (0.0, -1.0),
    "FRONT_OF": (-1.0, 0.0),
    "BEHIND": (1.0, 0.0),
}


def _place(ctx: _Context) -> _Built:
    """PLACE / PUT / DROP / INSERT / HANG / CARRY (CARRY keeps holding) of object TO target."""
    action = ctx.subtask.action
    held = ctx.obj(ctx.subtask.object)
    target = ctx.obj(ctx.subtask.target or ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    release_xy = _xy(target)
    bottom = float(target.top_height_m) + 0.01
    side = next((_SIDE[k] for k in _SIDE if action.endswith(k)), False)
    if side is not False:
        direction = np.asarray(side if side is not None else _away_from(ctx, target), float)
        release_xy = release_xy + direction * (_radius(target) + _radius(held) + 0.03)
        bottom = 0.012
    elif action == "DROP":
        bottom = float(target.top_height_m) + 0.06
    elif action == "INSERT":
        bottom = float(target.top_height_m) - 0.3 * float(target.extent_m[2])
    elif action == "CARRY":
        bottom = float(target.top_height_m) + 0.03
    release_xy = release_xy + ctx.shift
    release_z = max(MIN_TCP_HEIGHT_M, bottom + ctx.hang_m + ctx.dz_m)
    builder = PathBuilder(start)
    _travel(builder, ctx, release_xy, yaw, float(target.top_height_m))
    builder.move_to([release_xy[0], release_xy[1], release_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    if action == "CARRY":
        end_z = release_z
    else:
        builder.gripper(0.0)
        end_z = max(release_z + 0.08, float(target.top_height_m) + 0.05)
        builder.move_to([release_xy[0], release_xy[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    goal = anchor_goal(target, end_z - float(target.position_m[2]), ctx.keep_yaw(target), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), target, f"release at z {release_z:.3f} m")


def _away_from(ctx: _Context, target: SceneObject) -> FloatArray:
    """For "near": the side of the target facing the gripper, so the arm does not reach over."""
    offset = ctx.arm.pose[:2] - _xy(target)
    norm = float(np.linalg.norm(offset))
    return offset / norm if norm > 1e-6 else np.array([-1.0, 0.0])


def _circles(ctx: _Context, *, stir: bool) -> _Built:
    surface = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    builder = PathBuilder(start)
    held_surface = surface.name == ctx.arm.held
    if ctx.arm.held is None:
        builder.gripper(1.0, settle_s=0.4)
    hang = ctx.hang_m if ctx.arm.held is not None else FINGER_BELOW_TCP_M
    if held_surface:  # "wipe the table" with the held tool: circle where the tool is
        center = start[:2].copy()
        contact = hang - 0.004
        radius = 0.06
    elif stir:
        center = _xy(surface)
        contact = _bottom(surface) + 0.03 + hang
        radius = max(0.008, 0.2 * float(min(surface.extent_m[:2])) / 2)
    else:
        center = _xy(surface)
        contact = float(surface.top_height_m) + hang - 0.004
        radius = max(0.015, 0.4 * float(min(surface.extent_m[:2])) / 2)
    contact = max(MIN_TCP_HEIGHT_M, contact + ctx.dz_m)
    center = center + ctx.shift
    if not held_surface:
        _travel(builder, ctx, center, yaw, float(surface.top_height_m))
    builder.move_to([center[0], center[1], contact + 0.02, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([center[0] + radius, center[1], contact, yaw], speed_m_s=0.06)
    loop = smooth_loop_samples(center, radius, 1.5 if not stir else 2.0, 31)
    points = np.column_stack((loop, np.full(len(loop), contact), np.full(len(loop), yaw)))
    builder.curve(points, speed_m_s=0.1)
    end_z = contact + 0.03
    goal = anchor_goal(surface, end_z - float(surface.position_m[2]), ctx.keep_yaw(surface), yaw)
    builder.move_to(goal, speed_m_s=0.06)
    return _Built(builder.build(), surface, f"{'stir' if stir else 'wipe'} radius {radius:.3f} m")


def _push(ctx: _Context, *, slide: bool) -> _Built:
    action = ctx.subtask.action
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    center = _xy(obj)
    radius = float(max(obj.extent_m[0], obj.extent_m[1]) / 2)
    target = ctx.scene.get(ctx.subtask.target) if ctx.subtask.target else None
    if target is not None:
        offset = _xy(target) - center
        distance = float(np.linalg.norm(offset))
        direction = offset / max(distance, 1e-6)
        travel = max(0.02, distance - _radius(target) - radius - 0.01)
    else:
        direction = np.asarray(_direction_of(action), dtype=np.float64)
        travel = 0.10
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    if slide:
        contact = max(MIN_TCP_HEIGHT_M, float(obj.top_height_m) + FINGER_BELOW_TCP_M - 0.006)
        begin = center
        finish = center + direction * travel
    else:
        height = float(obj.top_height_m) - _bottom(obj)
        contact = max(
            MIN_TCP_HEIGHT_M + 0.005, min(_bottom(obj) + 0.35 * height, obj.top_height_m - 0.01)
        )
        begin = center - direction * (radius + 0.04)
        finish = center + direction * (travel - radius - 0.01)
    contact = max(MIN_TCP_HEIGHT_M, contact + ctx.dz_m)
    begin, finish = begin + ctx.shift, finish + ctx.shift
    _travel(builder, ctx, begin, yaw, float(obj.top_height_m))
    builder.move_to([begin[0], begin[1], contact, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([finish[0], finish[1], contact, yaw], speed_m_s=0.08)
    anchor = target if target is not None else obj
    end_z = max(float(anchor.top_height_m), float(obj.top_height_m)) + 0.08
    builder.move_to([finish[0], finish[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    goal = anchor_goal(anchor, end_z - float(anchor.position_m[2]), ctx.keep_yaw(anchor), yaw)
    builder.move_to(goal, speed_m_s=TRAVEL_SPEED_M_S)
    return _Built(builder.build(), anchor, f"push {travel:.3f} m")


def _direction_of(action: str) -> tuple[float, float]:
    for word, direction in (
        ("LEFT", (0.0, 1.0)),
        ("RIGHT", (0.0, -1.0)),
        ("BACK", (-1.0, 0.0)),
        ("FORWARD", (1.0, 0.0)),
    ):
        if word in action:
            return direction
    return (1.0, 0.0)


def _knock_over(ctx: _Context) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    center = _xy(obj)
    direction = center / max(float(np.linalg.norm(center)), 1e-6)
    radius = float(max(obj.extent_m[0], obj.extent_m[1]) / 2)
    height = float(obj.top_height_m) - _bottom(obj)
    contact = max(MIN_TCP_HEIGHT_M + 0.01, float(obj.top_height_m) - 0.25 * height + ctx.dz_m)
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    begin = center - direction * (radius + 0.05)
    finish = center + direction * (radius + 0.02)
    _travel(builder, ctx, begin, yaw, float(obj.top_height_m))
    builder.move_to([begin[0], begin[1], contact, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([finish[0], finish[1], contact, yaw], speed_m_s=0.15)
    end_z = float(obj.top_height_m) + 0.1
    builder.move_to([finish[0], finish[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), ctx.keep_yaw(obj), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), obj, "knock over")


def _press(ctx: _Context) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    hover = float(obj.top_height_m) + 0.06
    _travel(builder, ctx, _xy(obj), yaw, float(obj.top_height_m))
    press_z = max(MIN_TCP_HEIGHT_M, float(obj.top_height_m) + FINGER_BELOW_TCP_M - 0.01 + ctx.dz_m)
    builder.move_to([*(_xy(obj) + ctx.shift), press_z, yaw], speed_m_s=0.05)
    builder.dwell(0.3)
    goal = anchor_goal(obj, hover - float(obj.position_m[2]), ctx.keep_yaw(obj), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), obj, f"press to z {press_z:.3f} m")


def _open_close(ctx: _Context, *, open_: bool) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    radial = _xy(obj) / max(float(np.linalg.norm(_xy(obj))), 1e-6)
    builder = PathBuilder(start)
    if open_:  # holding the handle: pull up and toward the robot, let go, back off upward
        here = builder.current
        builder.move_by(dz=0.04, speed_m_s=0.05)
        pulled = builder.current[:2] - radial * 0.08
        builder.move_to([pulled[0], pulled[1], builder.current[Z], yaw], speed_m_s=0.06)
        builder.gripper(0.0)
        end_z = float(here[Z]) + 0.12
        builder.move_by(dz=0.08, speed_m_s=APPROACH_SPEED_M_S)
    else:  # push it away from the robot from its near side
        builder.gripper(1.0, settle_s=0.4)
        radius = _radius(obj)
        begin = _xy(obj) - radial * (radius + 0.04)
        contact = max(MIN_TCP_HEIGHT_M + 0.005, float(obj.position_m[2]))
        _travel(builder, ctx, begin, yaw, float(obj.top_height_m))
        builder.move_to([begin[0], begin[1], contact, yaw], speed_m_s=APPROACH_SPEED_M_S)
        finish = begin + radial * 0.1
        builder.move_to([finish[0], finish[1], contact, yaw], speed_m_s=0.06)
        end_z = float(obj.top_height_m) + 0.08
        builder.move_by(dz=end_z - contact, speed_m_s=APPROACH_SPEED_M_S)
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), ctx.keep_yaw(obj), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), obj, "open" if open_ else "close")


def _draw(ctx: _Context) -> _Built:
    surface = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    shape = ctx.subtask.action.removeprefix("DRAW").strip("_").lower() or "circle"
    on_table = surface.name == ctx.arm.held
    center = start[:2].copy() if on_table else _xy(surface)
    surface_top = 0.0 if on_table else float(surface.top_height_m)
    hang = ctx.hang_m if ctx.arm.held is not None else FINGER_BELOW_TCP_M
    contact = max(MIN_TCP_HEIGHT_M, surface_top + hang - 0.003 + ctx.dz_m)
    size = 0.08 if on_table else min(0.08, 0.6 * float(min(surface.extent_m[:2])))
    outline = shape_outline(shape, center + ctx.shift, size)
    builder = PathBuilder(start)
    hover = contact + 0.03
    if not on_table:
        _travel(builder, ctx, outline[0], yaw, surface_top)
    builder.move_to([outline[0][0], outline[0][1], hover, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([outline[0][0], outline[0][1], contact, yaw], speed_m_s=0.05)
    points = np.column_stack((outline, np.full(len(outline), contact), np.full(len(outline), yaw)))
    builder.curve(points, speed_m_s=0.06)
    builder.move_by(dz=0.04, speed_m_s=0.05)
    end_z = float(builder.current[Z])
    goal = anchor_goal(surface, end_z - float(surface.position_m[2]), ctx.keep_yaw(surface), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), surface, f"draw a {shape}, {size:.2f} m")


def _release(ctx: _Context) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    builder = PathBuilder(start)
    builder.gripper(0.0)
    end_z = float(start[Z]) + 0.06
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), ctx.keep_yaw(obj), float(start[YAW]))
    builder.move_to([start[0], start[1], end_z, start[YAW]], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), obj, "release")


Builder = Callable[[_Context], _Built]
ACTION_BUILDERS: dict[str, Builder] = {
    "GRASP": _grasp,
    "PICK": _grasp,
    "GRAB": _grasp,
    "TAKE": _grasp,
    "LIFT": _lift,
    "RAISE": _lift,
    "PLACE": _place,
    "PUT": _place,
    "MOVE": _place,
    "BRING": _place,
    "TRANSFER": _place,
    "CARRY": _place,
    "DROP": _place,
    "INSERT": _place,
    "HANG": _place,
    "WIPE": lambda ctx: _circles(ctx, stir=False),
    "CLEAN": lambda ctx: _circles(ctx, stir=False),
    "STIR": lambda ctx: _circles(ctx, stir=True),
    "PUSH": lambda ctx: _push(ctx, slide=False),
    "SLIDE": lambda ctx: _push(ctx, slide=True),
    "KNOCK_OVER": _knock_over,
    "PRESS": _press,
    "OPEN": lambda ctx: _open_close(ctx, open_=True),
    "CLOSE": lambda ctx: _open_close(ctx, open_=False),
    "DRAW": _draw,
    "RELEASE": _release,
}


def builder_for(action: str) -> Builder:
    """The path builder for an action, by its first word ("PLACE_NEAR" -> PLACE)."""
    if action in ACTION_BUILDERS:
        return ACTION_BUILDERS[action]
    for name in sorted(ACTION_BUILDERS, key=len, reverse=True):
        if action.startswith(name):
            return ACTION_BUILDERS[name]
    raise PlanningError(
        f"the rule-based planner has no motion for action {action!r}; it knows "
        + ", ".join(sorted(ACTION_BUILDERS))
    )


@dataclass(frozen=True)
class FittedMotion:
    """A fitted plan, the path it was fitted to, and the fit's worst error (m)."""

    plan: MotionPlan
    path: PathPlan
    residual_max_m: float
    end_state: ArmState


def _fit(path: PathPlan, dmp: CartesianDMP) -> FitResult:
    return fit_weights(
        sample_path(path, 201),
        dmp.config,
        weight_bound=np.asarray(dmp.weight_bounds[:GRIPPER]),
        regularization=FIT_REGULARIZATION,
    )


def _fit_with_tail(
    raw: PathPlan, dmp: CartesianDMP, start: FloatArray
) -> tuple[PathPlan, FitResult]:
    """Fit, holding still at the end for longer until the fit is good and stays off the table.

    Late bases barely move the DMP (its forcing fades out so it reaches the goal), so a path
    whose shape lasts until T cannot be matched within the weight bounds; waiting at the goal
    for a while moves the shape to earlier bases. Candidates are scored by whether the rolled
    out DMP stays above ``MIN_SAFE_HEIGHT_M``, then by the worst fit error.
    """
    best: tuple[tuple[bool, float], PathPlan, FitResult] | None = None
    for tail in TAIL_FRACTIONS:
        candidate = raw if tail == 0 else _with_tail(raw, tail * raw.duration_s)
        path = settle_gripper_events(candidate, dmp.n_basis)
        fit = _fit(path, dmp)
        error = float(fit.residual_max[:3].max())
        weights = np.zeros((N_CARTESIAN_DOFS, dmp.n_basis))
        weights[:GRIPPER] = fit.weights
        rolled = cartesian_rollout(
            DMPParameters(weights, fit.goal, max(1.0, path.duration_s)),
            np.array([*fit.start, float(start[GRIPPER])]),
            dmp,
            n_samples=301,
        )
        low = float(rolled.positions[:, Z].min()) < MIN_SAFE_HEIGHT_M
        score = (low, error)
        if best is None or score < best[0]:
            best = (score, path, fit)
        if not low and error <= GOOD_FIT_M:
            break
    assert best is not None
    return best[1], best[2]


def _with_tail(path: PathPlan, tail_s: float) -> PathPlan:
    linear = None if path.linear is None else np.append(path.linear, False)
    return PathPlan(
        np.append(path.times_s, path.times_s[-1] + tail_s),
        np.vstack((path.poses, path.poses[-1])),
        path.events,
        linear,
    )


def fit_motion(
    subtask: Subtask,
    scene: SceneState,
    arm: ArmState,
    dmp: CartesianDMP,
    correction: Correction = NO_CORRECTION,
) -> FittedMotion:
    """Build the subtask's path from ``arm`` (with the feedback's ``correction``) and fit it."""
    ctx = _Context(subtask, scene, arm, correction)
    built = builder_for(subtask.action)(ctx)
    path, fit = _fit_with_tail(built.path, dmp, arm.pose)
    duration = max(1.0, path.duration_s)
    weights = np.zeros((N_CARTESIAN_DOFS, dmp.n_basis))
    weights[:GRIPPER] = fit.weights
    centers = basis_centers(dmp.config)
    closure = float(arm.pose[GRIPPER])
    for event in path.events:
        phase = event.time_s / path.duration_s
        index = min(len(centers) - 1, int(np.searchsorted(centers, phase - 1e-9)))
        weights[GRIPPER, index] += event.closure - closure
        closure = event.closure
    np.clip(
        weights[GRIPPER],
        -dmp.weight_bounds[GRIPPER],
        dmp.weight_bounds[GRIPPER],
        out=weights[GRIPPER],
    )
    anchor = built.anchor
    end = path.end
    dz = float(end[Z] - anchor.position_m[2])
    dyaw = float(wrap_half_turn(float(end[YAW]) - object_yaw(anchor)))
    goal = anchor_goal(anchor, dz, dyaw, float(arm.pose[YAW]))
    if not np.allclose(goal, end, atol=1e-6):
        raise PlanningError(f"internal: path for {subtask.text} ends at {end}, goal is {goal}")
    plan = MotionPlan(
        weights=weights,
        dz_m=dz,
        dyaw_rad=dyaw,
        duration_s=duration,
        goal_object=anchor.name,
        reason=f"{built.note}; fitted to a {path.duration_s:.1f} s path, worst fit error "
        f"{float(fit.residual_max[:3].max()) * 1000:.1f} mm"
        + (f"; feedback: {correction.note()}" if correction.note() else ""),
        label=subtask.text,
    )
    held = arm.held
    hang = arm.hang_m
    if any(e.closure > 0.5 for e in path.events) and subtask.action in (
        "GRASP",
        "PICK",
        "GRAB",
        "TAKE",
    ):
        held = subtask.object
        obj = scene.get(subtask.object or "")
        hang = max(0.0, float(end[Z]) - _bottom(obj))
    elif path.events and path.events[-1].closure < 0.5:
        held, hang = None, 0.0
    end_pose = np.array([*end, closure])
    return FittedMotion(
        plan, path, float(fit.residual_max[:3].max()), ArmState(end_pose, held, hang)
    )


class RuleBasedGenerator:
    """The rule-based planner's pi_G: no model, no key, only the scene perception reports."""

    def __init__(
        self, dmp: CartesianDMP = CartesianDMP(), *, on_call: CallListener | None = None
    ) -> None:
        self.dmp = dmp
        self.on_call = on_call

    @property
    def name(self) -> str:
        return "rule-based planner"

    def generate(self, request: GenerationRequest) -> MotionPlan:
        subtask = request.subtask
        if subtask.done:
            raise PlanningError("cannot generate a motion for 'done'")
        motion = fit_motion(
            subtask,
            request.scene,
            arm_state(request.scene),
            self.dmp,
            interpret_feedback(request.feedback),
        )
        notify(
            self.on_call,
            PolicyCall("generator", self.name, f"{subtask.text}: {plan_summary(motion.plan)}"),
        )
        return motion.plan

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]:
        """Decomposer-free: compile the task and chain the motions from the first scene only."""
        subtasks = compile_task(request.task, request.scene)
        arm = arm_state(request.scene)
        correction = interpret_feedback(request.feedback)
        plans = []
        for subtask in subtasks:
            motion = fit_motion(subtask, request.scene, arm, self.dmp, correction)
            plans.append(motion.plan)
            arm = motion.end_state
        notify(
            self.on_call,
            PolicyCall(
                "generator", self.name, f"{len(plans)} DMPs: " + ", ".join(p.label for p in plans)
            ),
        )
        return tuple(plans)
