"""One motion from plan to robot: check, execute, and turn what happened into feedback.

``langmp.policy.anchored`` anchors a generator's ``MotionPlan`` and samples it;
``execute_checked`` then checks any trajectory (a DMP's, or a baseline's waypoints)
against the robot's envelope (``langmp.safety``) and executes it, turning refusals and aborts
into the feedback a policy reads.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from langmp.arrays import FloatArray
from langmp.errors import (
    SafetyViolationError,
)
from langmp.perception.scene import SceneObject, SceneState
from langmp.robot import ContactEvent, ExecutionResult, Robot, StepCallback
from langmp.safety import EnvelopeViolationError, check_trajectory
from langmp.trajectory import CartesianTrajectory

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
