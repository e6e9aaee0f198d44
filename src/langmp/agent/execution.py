"""One DMP from plan to trajectory: anchor the goal, roll out at a fixed rate.

``anchor_plan`` turns a generator's ``MotionPlan`` into ``DMPParameters`` using the goal
object's perceived pose; ``rollout_plan`` samples it from the measured start at the configured
rate. The agent then checks it against the robot's envelope (``langmp.safety``) and executes it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from langmp.constants import YAW
from langmp.dmp import CartesianDMP, DMPParameters, cartesian_rollout
from langmp.errors import InvalidInputError, PlanningError, UnknownObjectError
from langmp.perception.scene import SceneState
from langmp.policy.generator import MotionPlan
from langmp.policy.goal import anchor_pose, offset_goal
from langmp.robot import ExecutionResult
from langmp.trajectory import CartesianTrajectory

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class AnchoredPlan:
    """A plan with its absolute goal and the sampled reference trajectory."""

    plan: MotionPlan
    parameters: DMPParameters
    trajectory: CartesianTrajectory = field(repr=False)


def anchor_plan(plan: MotionPlan, scene: SceneState, start_yaw_rad: float) -> DMPParameters:
    """g = (p_x, p_y, p_z + dz, p_yaw + dyaw) of the plan's goal object in ``scene`` (or of its
    extended anchor, plus dx, dy)."""
    try:
        pose = anchor_pose(plan.goal_anchor, scene)
    except UnknownObjectError as error:
        raise PlanningError(f"{plan.label or 'plan'}: goal anchor: {error}") from None
    goal = offset_goal(
        pose, plan.dz_m, plan.dyaw_rad, start_yaw_rad, plan.dx_m, plan.dy_m, plan.offset_frame
    )
    return DMPParameters(plan.weights, goal, plan.duration_s)


def rollout_plan(
    plan: MotionPlan,
    scene: SceneState,
    start_pose: FloatArray,
    dmp: CartesianDMP,
    rate_hz: float,
) -> AnchoredPlan:
    """Anchor and sample the DMP from ``start_pose`` at ``rate_hz``."""
    if plan.weights.shape[1] != dmp.n_basis:
        raise PlanningError(
            f"plan has {plan.weights.shape[1]} bases per DoF, the DMP has {dmp.n_basis}"
        )
    parameters = anchor_plan(plan, scene, float(start_pose[YAW]))
    try:
        trajectory = cartesian_rollout(parameters, start_pose, dmp, dt_s=1.0 / rate_hz)
    except InvalidInputError as error:
        raise PlanningError(f"{plan.label or 'plan'}: {error}") from None
    return AnchoredPlan(plan, parameters, trajectory)


def describe_execution(result: ExecutionResult) -> str:
    """One line about what happened while a trajectory ran, for judges and logs."""
    pose = result.measured_poses[-1] if len(result.measured_poses) else None
    parts = ["ran to its end" if result.completed else f"aborted: {result.aborted_reason}"]
    if pose is not None:
        parts.append(
            f"ended at (x {pose[0]:.3f}, y {pose[1]:.3f}, z {pose[2]:.3f}) m, "
            f"finger closure {pose[4]:.2f}"
        )
    touched = sorted({f"{c.body_a}-{c.body_b}" for c in result.contacts})
    if touched:
        parts.append("contacts: " + ", ".join(touched[:8]))
    return "; ".join(parts)
