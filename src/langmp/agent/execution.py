"""One motion from plan to robot: anchor the goal, roll out at a fixed rate, check, execute.

``anchor_plan`` turns a generator's ``MotionPlan`` into ``DMPParameters`` using the goal
object's perceived pose; ``rollout_plan`` samples it from the measured start at the configured
rate. ``execute_checked`` then checks any trajectory (a DMP's, or a baseline's waypoints)
against the robot's envelope (``langmp.safety``) and executes it, turning refusals and aborts
into the feedback a policy reads.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from langmp.constants import GRIPPER, YAW
from langmp.dmp import CartesianDMP, DMPParameters, cartesian_rollout
from langmp.errors import (
    InvalidInputError,
    PlanningError,
    SafetyViolationError,
    UnknownObjectError,
)
from langmp.perception.scene import SceneState
from langmp.policy.generator import MotionPlan
from langmp.policy.goal import anchor_pose, offset_goal
from langmp.robot import EndEffectorState, ExecutionResult, Robot
from langmp.safety import EnvelopeViolationError, check_trajectory
from langmp.trajectory import CartesianTrajectory, without_settled_tail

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
    settle_tolerance: Sequence[float] | None = None,
) -> AnchoredPlan:
    """Anchor and sample the DMP from ``start_pose`` at ``rate_hz``; with ``settle_tolerance``
    the settled tail is left out (``without_settled_tail``)."""
    if plan.weights.shape[1] != dmp.n_basis:
        raise PlanningError(
            f"plan has {plan.weights.shape[1]} bases per DoF, the DMP has {dmp.n_basis}"
        )
    parameters = anchor_plan(plan, scene, float(start_pose[YAW]))
    try:
        trajectory = cartesian_rollout(parameters, start_pose, dmp, dt_s=1.0 / rate_hz)
    except InvalidInputError as error:
        raise PlanningError(f"{plan.label or 'plan'}: {error}") from None
    if settle_tolerance is not None:
        trajectory = without_settled_tail(trajectory, np.asarray(settle_tolerance))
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


def policy_view(end_effector: EndEffectorState) -> EndEffectorState:
    """The end effector as a policy knows it: the gripper at its last *command*.

    The measured closure of fingers stopped on an object is well below the command; starting
    a motion from it would open the gripper and drop the object.
    """
    pose = end_effector.pose.copy()
    pose[GRIPPER] = end_effector.gripper_command
    return replace(end_effector, pose=pose)


@dataclass(frozen=True)
class CheckedExecution:
    """A trajectory's run: the robot's result (None when refused before it moved), the full
    report of a refusal or an abort (``unsafe``), what a policy can change about it
    (``feedback``), and the time the robot took."""

    result: ExecutionResult | None
    unsafe: str | None = None
    feedback: str | None = None
    execution_s: float = 0.0


def execute_checked(
    robot: Robot[Any], trajectory: CartesianTrajectory, start_pose: FloatArray
) -> CheckedExecution:
    """Check ``trajectory`` against the robot's envelope from ``start_pose`` (the pose the robot
    reports now, in the policy's view) and execute it if it passes."""
    report = check_trajectory(trajectory, robot.description.envelope, start_pose)
    if not report.ok:
        return CheckedExecution(None, report.summary(), report.feedback())
    started = time.monotonic()
    try:
        result = robot.execute(trajectory)
    except EnvelopeViolationError as error:
        return CheckedExecution(
            None, str(error), error.report.feedback(), time.monotonic() - started
        )
    except SafetyViolationError as error:
        return CheckedExecution(None, str(error), str(error), time.monotonic() - started)
    execution_s = time.monotonic() - started
    if result.completed:
        return CheckedExecution(result, execution_s=execution_s)
    unsafe = f"the robot stopped the motion: {result.aborted_reason}"
    feedback = result.abort.feedback() if result.abort is not None else unsafe
    return CheckedExecution(result, unsafe, feedback, execution_s)
