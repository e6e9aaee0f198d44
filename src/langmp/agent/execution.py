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
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from langmp.angles import unwrap_near
from langmp.constants import YAW
from langmp.dmp import (
    CartesianDMP,
    DMPParameters,
    OrientationParameters,
    cartesian_rollout,
    oriented_rollout,
)
from langmp.errors import (
    InvalidInputError,
    PlanningError,
    SafetyViolationError,
    UnknownObjectError,
)
from langmp.orientation import heading_rad, quaternion_exp, quaternion_multiply, tool_quaternion
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.generator import MotionPlan
from langmp.policy.goal import anchor_pose, offset_goal
from langmp.robot import ContactEvent, ExecutionResult, Robot, StepCallback
from langmp.safety import EnvelopeViolationError, check_trajectory
from langmp.trajectory import CartesianTrajectory, without_settled_tail

FloatArray = NDArray[np.float64]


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
        pose, plan.dz_m, plan.dyaw_rad, start_yaw_rad, plan.dx_m, plan.dy_m, plan.offset_frame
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


ROBOT_PARTS: Final = {
    "panda_left_finger": "the left finger",
    "panda_right_finger": "the right finger",
    "panda_hand": "the hand",
    "table": "the table",
    "world": "the table",
}
"""What the description calls the robot's parts and the table; arm links read "arm link N"."""
ARM_LINK_PREFIX: Final = "panda_link"


def _box_distance_m(obj: SceneObject, point_m: FloatArray) -> float:
    """Distance from a point to the object's oriented box (0 inside it)."""
    offset = np.asarray(point_m, dtype=np.float64) - obj.position_m
    yaw = obj.yaw_rad or 0.0
    local = np.array(
        [
            offset[0] * np.cos(yaw) + offset[1] * np.sin(yaw),
            -offset[0] * np.sin(yaw) + offset[1] * np.cos(yaw),
            offset[2],
        ]
    )
    if obj.yaw_rad is None:
        local = np.array([float(np.hypot(local[0], local[1])), 0.0, local[2]])
        half = np.array([0.5 * float(max(obj.extent_m[:2])), 0.0, 0.5 * float(obj.extent_m[2])])
    else:
        half = 0.5 * obj.extent_m
    return float(np.linalg.norm(np.maximum(np.abs(local) - half, 0.0)))


def contact_names(contact: ContactEvent, scene: SceneState | None) -> tuple[str, str]:
    """The two bodies of a contact as the scene description names them.

    Robot parts and the table by ``ROBOT_PARTS``; an object by the scene's object nearest where
    the contact began, among those whose label the robot's name for it contains when there are
    any ("bottle 2" is one of the bottles, numbered as the scene numbers them; "cube" is the
    nearest object of any label). Without a scene or a contact position, objects keep the
    robot's own names.
    """
    named: list[str | None] = []
    for body in (contact.body_a, contact.body_b):
        if body in ROBOT_PARTS:
            named.append(ROBOT_PARTS[body])
        elif body.startswith(ARM_LINK_PREFIX):
            named.append(f"arm link {body.removeprefix(ARM_LINK_PREFIX)}")
        else:
            named.append(None)
    if scene is None or contact.position_m is None or not scene.objects:
        return (named[0] or contact.body_a, named[1] or contact.body_b)
    point = np.asarray(contact.position_m, dtype=np.float64)
    taken: set[str] = set()
    for index, body in enumerate((contact.body_a, contact.body_b)):
        if named[index] is not None:
            continue
        free = [o for o in scene.objects if o.name not in taken]
        alike = [o for o in free if o.label.lower() in body.lower()]
        choice = min(alike or free, key=lambda o: _box_distance_m(o, point), default=None)
        named[index] = body if choice is None else choice.name
        taken.add(named[index] or body)
    return (named[0] or contact.body_a, named[1] or contact.body_b)


def describe_execution(result: ExecutionResult, scene: SceneState | None = None) -> str:
    """One line about what happened while a trajectory ran, for judges and logs; contacts name
    objects as ``scene`` (the look the motion was planned from) does."""
    pose = result.measured_poses[-1] if len(result.measured_poses) else None
    parts = ["ran to its end" if result.completed else f"aborted: {result.aborted_reason}"]
    if pose is not None:
        parts.append(
            f"ended at (x {pose[0]:.3f}, y {pose[1]:.3f}, z {pose[2]:.3f}) m, "
            f"finger closure {pose[4]:.2f}"
        )
    touched = sorted({"-".join(sorted(contact_names(c, scene))) for c in result.contacts})
    if touched:
        parts.append("contacts: " + ", ".join(touched[:8]))
    return "; ".join(parts)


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
    robot: Robot[Any],
    trajectory: CartesianTrajectory,
    start_pose: FloatArray,
    on_step: StepCallback | None = None,
) -> CheckedExecution:
    """Check ``trajectory`` against the robot's envelope from ``start_pose`` (the pose the robot
    reports now, in the policy's view) and execute it if it passes; ``on_step`` may replace the
    rest of it while it runs (LMP-Adapt; the robot checks each replacement too)."""
    # An oriented trajectory's first orientation is held to the tool's measured one too.
    orientation = robot.end_effector_state().orientation_wxyz if trajectory.oriented else None
    report = check_trajectory(trajectory, robot.description.envelope, start_pose, orientation)
    if not report.ok:
        return CheckedExecution(None, report.summary(), report.feedback())
    started = time.monotonic()
    try:
        result = (
            robot.execute(trajectory)
            if on_step is None
            else robot.execute(trajectory, on_step=on_step)
        )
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
