"""Fitting a rule-based path to DMP weights: the routings and hold times tried until the
rolled-out DMP follows the path (``fit_check``), the gripper's events as weights, and the goal
anchored at the subtask's object.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Final

import numpy as np

from langmp.angles import wrap_half_turn
from langmp.constants import GRIPPER, N_CARTESIAN_DOFS, YAW, Z
from langmp.dmp import (
    CartesianDMP,
    DMPParameters,
    FitResult,
    Orientation,
    basis_centers,
    cartesian_rollout,
    fit_weights,
)
from langmp.errors import PlanningError
from langmp.perception.scene import SceneState
from langmp.policy.generator import MotionPlan
from langmp.policy.goal import anchor_goal, object_yaw
from langmp.policy.rule_based.feedback import NO_CORRECTION, Correction
from langmp.policy.rule_based.fit_check import FitCheck, check_fit
from langmp.policy.rule_based.motions.context import (
    ArmState,
    BuiltPath,
    MotionContext,
    Routing,
    bottom_m,
)
from langmp.policy.rule_based.motions.registry import GRASPS, builder_for
from langmp.policy.rule_based.orientation_fit import in_quaternion_space
from langmp.policy.rule_based.paths import PathPlan, sample_path, settle_gripper_events
from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
from langmp.policy.subtask import Subtask
from langmp.robot import RobotDescription

ROUTINGS: Final = (
    Routing(),
    Routing(0.2, 0.3, 0.15),
    Routing(0.35, 0.3, 0.15),
)
"""Tried in turn until the rolled-out DMP follows its path (``fit_check``)."""

FIT_REGULARIZATION = 1e-3
GOOD_FIT_M = 0.004
TAIL_FRACTIONS = (0.0, 0.25, 0.5, 0.8, 1.2)
"""Extra time at the goal, in fractions of the path's duration, tried in turn until the fit is
within ``GOOD_FIT_M``."""


@dataclass(frozen=True)
class FittedMotion:
    """A fitted plan, the path it was fitted to, the fit's worst error (m, time-aligned) and
    how its rollout follows the path (``check``)."""

    plan: MotionPlan
    path: PathPlan
    residual_max_m: float
    end_state: ArmState
    check: FitCheck


def _fit(path: PathPlan, dmp: CartesianDMP) -> FitResult:
    return fit_weights(
        sample_path(path, 201),
        dmp.config,
        weight_bound=np.asarray(dmp.weight_bounds[:GRIPPER]),
        regularization=FIT_REGULARIZATION,
    )


def _fit_with_tail(
    raw: PathPlan, dmp: CartesianDMP, ctx: MotionContext
) -> tuple[PathPlan, FitResult, FitCheck]:
    """Fit, holding still at the end for longer until the rollout follows the path closely.

    Late bases barely move the DMP (its forcing fades out so it reaches the goal), so a path
    whose shape lasts until T cannot be matched within the weight bounds; waiting at the goal
    for a while moves the shape to earlier bases. Candidates are scored by whether the rolled
    out DMP passes ``fit_check``, then by how far it misses, then by the worst fit error.
    """
    start = ctx.arm.pose
    skip = tuple(n for n in (ctx.subtask.object, ctx.subtask.target) if n is not None)
    obstacles = ctx.obstacles(skip)
    best: tuple[tuple[bool, float, float], PathPlan, FitResult, FitCheck] | None = None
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
            n_samples=601,
        )
        check = check_fit(
            rolled.positions[:, :3],
            path,
            sample_path(path, 601)[:, :3],
            obstacles,
            hang_m=ctx.hang_m,
            held_radius_m=ctx.held_radius_m,
            clearance_m=ctx.clearance_m,
            floor_m=ctx.robot.envelope.floor_m,
        )
        score = (not check.ok, check.badness_m, error)
        if best is None or score < best[0]:
            best = (score, path, fit, check)
        if check.ok and error <= GOOD_FIT_M:
            break
    assert best is not None
    return best[1], best[2], best[3]


def _with_tail(path: PathPlan, tail_s: float) -> PathPlan:
    linear = None if path.linear is None else np.append(path.linear, False)
    return PathPlan(
        np.append(path.times_s, path.times_s[-1] + tail_s),
        np.vstack((path.poses, path.poses[-1])),
        path.events,
        linear,
        path.marks,
    )


def fit_motion(
    subtask: Subtask,
    scene: SceneState,
    arm: ArmState,
    dmp: CartesianDMP,
    correction: Correction = NO_CORRECTION,
    robot: RobotDescription = TABLETOP_DESCRIPTION,
    orientation: Orientation = Orientation.EULER,
) -> FittedMotion:
    """Build the subtask's path from ``arm`` (with the feedback's ``correction``) and fit it.

    Each of ``ROUTINGS`` is tried until the rolled-out DMP follows the path (``fit_check``);
    ``PlanningError`` says where the best one still misses. With ``Orientation.QUATERNION`` the
    path's orientation is fitted by the orientation DMP instead of yaw (``orientation_fit``).
    """
    build = builder_for(subtask.action)
    tried: list[tuple[FitCheck, BuiltPath, PathPlan, FitResult]] = []
    for routing in ROUTINGS:
        ctx = MotionContext(subtask, scene, arm, correction, robot, routing)
        built = build(ctx)
        path, fit, check = _fit_with_tail(built.path, dmp, ctx)
        tried.append((check, built, path, fit))
        if check.ok:
            break
    check, built, path, fit = min(tried, key=lambda t: t[0].badness_m)
    if not check.ok:
        raise PlanningError(
            f"the DMP fitted for {subtask.text} misses its path: {check.describe()}, after "
            f"{len(tried)} routings and {len(TAIL_FRACTIONS)} durations each"
        )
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
    residual = float(fit.residual_max[:3].max())
    plan = MotionPlan(
        weights=weights,
        dz_m=dz,
        dyaw_rad=dyaw,
        duration_s=duration,
        goal_object=anchor.name,
        reason=f"{built.note}; fitted to a {path.duration_s:.1f} s path, worst fit error "
        f"{residual * 1000:.1f} mm, passes its waypoints within "
        f"{check.waypoint_miss_m * 1000:.1f} mm"
        + (f"; feedback: {correction.note()}" if correction.note() else ""),
        label=subtask.text,
    )
    if orientation is Orientation.QUATERNION:
        anchor_yaw = float(anchor_goal(anchor, dz, 0.0, float(arm.pose[YAW]))[YAW])
        plan, turn_error = in_quaternion_space(plan, sample_path(path, 201), anchor_yaw, dmp)
        plan = replace(
            plan, reason=f"{plan.reason}; orientation fit error {turn_error * 1000:.1f} mrad"
        )
    held = arm.held
    hang = arm.hang_m
    if any(e.closure > 0.5 for e in path.events) and subtask.action in GRASPS:
        held = subtask.object
        obj = scene.get(subtask.object or "")
        hang = max(0.0, float(end[Z]) - bottom_m(obj))
    elif path.events and path.events[-1].closure < 0.5:
        held, hang = None, 0.0
    end_pose = np.array([*end, closure])
    return FittedMotion(plan, path, residual, ArmState(end_pose, held, hang), check)
