"""A generator's ``MotionPlan`` anchored at the perceived scene and sampled exactly as the agent
executes it: ``anchor_plan`` turns it into ``DMPParameters`` from the goal object's perceived
pose, ``rollout_plan`` samples it from the measured start at the configured rate. The agent and
the rollout tool both use these, so the tool's path is the agent's."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from langmp.angles import unwrap_near
from langmp.arrays import FloatArray
from langmp.constants import YAW
from langmp.dmp import (
    CartesianDMP,
    DMPParameters,
    OrientationParameters,
    cartesian_rollout,
    oriented_rollout,
)
from langmp.errors import InvalidInputError, PlanningError, UnknownObjectError
from langmp.orientation import heading_rad, quaternion_exp, quaternion_multiply, tool_quaternion
from langmp.perception.scene import SceneState
from langmp.policy.generator import MotionPlan
from langmp.policy.goal import anchor_pose, offset_goal
from langmp.trajectory import CartesianTrajectory, without_settled_tail


@dataclass(frozen=True)
class AnchoredPlan:
    """A plan with its absolute goal and the sampled reference trajectory."""

    plan: MotionPlan
    parameters: DMPParameters
    trajectory: CartesianTrajectory = field(repr=False)
    orientation: OrientationParameters | None = None
    """The quaternion option's orientation DMP, its goal anchored (None: yaw)."""
    start_orientation: FloatArray | None = field(default=None, repr=False)
    """The orientation (w, x, y, z) the orientation DMP started from."""


def anchor_plan(plan: MotionPlan, scene: SceneState, start_yaw_rad: float) -> DMPParameters:
    """g = (p_x, p_y, p_z + dz, p_yaw + dyaw) of the plan's goal object in ``scene`` (or of its
    extended anchor, plus dx, dy)."""
    try:
        pose = anchor_pose(plan.goal_anchor, scene)
    except UnknownObjectError as error:
        raise PlanningError(f"{plan.label or 'plan'}: goal anchor: {error}") from None
    goal = offset_goal(
        pose,
        plan.dz_m,
        plan.dyaw_rad,
        start_yaw_rad,
        plan.dx_m,
        plan.dy_m,
        plan.offset_frame,
        plan.yaw_branch,
    )
    return DMPParameters(plan.weights, goal, plan.duration_s)


def anchor_orientation(plan: MotionPlan, parameters: DMPParameters) -> OrientationParameters | None:
    """The goal orientation of a quaternion-option plan: the tool pointing down at the anchored
    goal's yaw (its dyaw is 0), rotated by the plan's ``goal_rotation_rad``; None for yaw."""
    if plan.orientation is None:
        return None
    down = tool_quaternion(float(parameters.goal[YAW]))
    goal = quaternion_multiply(quaternion_exp(plan.orientation.goal_rotation_rad), down)
    return OrientationParameters(plan.orientation.weights_rad, goal)


def rollout_plan(
    plan: MotionPlan,
    scene: SceneState,
    start_pose: FloatArray,
    dmp: CartesianDMP,
    rate_hz: float,
    settle_tolerance: Sequence[float] | None = None,
    start_orientation: FloatArray | None = None,
) -> AnchoredPlan:
    """Anchor and sample the DMP from ``start_pose`` at ``rate_hz``; with ``settle_tolerance``
    the settled tail is left out (``without_settled_tail``). A quaternion-option plan starts its
    orientation at ``start_orientation`` (w, x, y, z; None: pointing down at the start yaw)."""
    if plan.weights.shape[1] != dmp.n_basis:
        raise PlanningError(
            f"plan has {plan.weights.shape[1]} bases per DoF, the DMP has {dmp.n_basis}"
        )
    parameters = anchor_plan(plan, scene, float(start_pose[YAW]))
    orientation = anchor_orientation(plan, parameters)
    start_q = None
    try:
        if orientation is None:
            trajectory = cartesian_rollout(parameters, start_pose, dmp, dt_s=1.0 / rate_hz)
        else:
            start_q = (
                tool_quaternion(float(start_pose[YAW]))
                if start_orientation is None
                else np.asarray(start_orientation, dtype=np.float64)
            )
            # The recorded goal yaw is the goal orientation's heading, on the Euler goal's branch.
            goal = parameters.goal.copy()
            goal[YAW] = unwrap_near(float(heading_rad(orientation.goal_wxyz)), float(goal[YAW]))
            parameters = DMPParameters(parameters.weights, goal, parameters.duration_s)
            trajectory = oriented_rollout(
                parameters, orientation, start_pose, start_q, dmp, dt_s=1.0 / rate_hz
            )
    except InvalidInputError as error:
        raise PlanningError(f"{plan.label or 'plan'}: {error}") from None
    if settle_tolerance is not None:
        trajectory = without_settled_tail(trajectory, np.asarray(settle_tolerance))
    return AnchoredPlan(plan, parameters, trajectory, orientation, start_q)
