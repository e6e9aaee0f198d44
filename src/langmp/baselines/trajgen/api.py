"""The TrajGen API as typed messages: what a generated program may ask of the robot.

The sandboxed program (``_child.py``) sends each call as JSON; ``parse_call`` validates it
here, in the parent, before anything acts on it. A waypoint list becomes a
``CartesianTrajectory`` through ``waypoint_trajectory``, so it meets the same safety envelope
and tracking watchdog as a DMP.
"""

from __future__ import annotations

from typing import Annotated, Final, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError
from scipy.interpolate import PchipInterpolator

from langmp.angles import min_jerk_blend, unwrap_near
from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, YAW
from langmp.errors import InvalidInputError
from langmp.trajectory import CartesianTrajectory

MAX_WAYPOINTS: Final = 5000
"""More points than any motion of a tabletop task needs at the original's 100 per step."""
WAYPOINT_PERIOD_S: Final = 0.04
"""Time per waypoint: the original sets speed by the number of points (100 per step is its
default speed), so 100 points take 4 s."""
GRIPPER_MOTION_S: Final = 1.0
"""How long ``open_gripper`` and ``close_gripper`` take, the arm holding still."""

Pose = tuple[float, float, float, float]


class _Call(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class DetectObject(_Call):
    """Where the named object (or object part) is, as perception sees it."""

    kind: Literal["call"] = "call"
    name: Literal["detect_object"]
    object_or_object_part: str = Field(min_length=1, max_length=200)


class ExecuteTrajectory(_Call):
    """End-effector poses [x_m, y_m, z_m, yaw_rad] in the robot base frame, in order."""

    kind: Literal["call"] = "call"
    name: Literal["execute_trajectory"]
    trajectory: tuple[Pose, ...] = Field(min_length=2, max_length=MAX_WAYPOINTS)


class OpenGripper(_Call):
    kind: Literal["call"] = "call"
    name: Literal["open_gripper"]


class CloseGripper(_Call):
    kind: Literal["call"] = "call"
    name: Literal["close_gripper"]


class TaskCompleted(_Call):
    kind: Literal["call"] = "call"
    name: Literal["task_completed"]


class TaskFailed(_Call):
    kind: Literal["call"] = "call"
    name: Literal["task_failed"]


ApiCall = Annotated[
    DetectObject | ExecuteTrajectory | OpenGripper | CloseGripper | TaskCompleted | TaskFailed,
    Field(discriminator="name"),
]
API_NAMES: Final = (
    "detect_object",
    "execute_trajectory",
    "open_gripper",
    "close_gripper",
    "task_completed",
    "task_failed",
)
_ADAPTER: TypeAdapter[ApiCall] = TypeAdapter(ApiCall)


def parse_call(message: object) -> ApiCall:
    """The validated call, or ``InvalidInputError`` saying what is wrong with its arguments."""
    try:
        return _ADAPTER.validate_python(message)
    except ValidationError as error:
        name = message.get("name") if isinstance(message, dict) else None
        problems = "; ".join(
            f"{'.'.join(str(p) for p in e['loc'][1:]) or 'call'}: {e['msg']}"
            for e in error.errors()[:5]
        )
        raise InvalidInputError(
            f"{name if name in API_NAMES else 'the call'}: {problems} (functions: "
            f"{', '.join(API_NAMES)})"
        ) from None


def waypoint_trajectory(
    waypoints: FloatArray,
    start_pose: FloatArray,
    rate_hz: float,
    period_s: float = WAYPOINT_PERIOD_S,
) -> CartesianTrajectory:
    """The waypoints (k, 4) as a trajectory sampled at ``rate_hz``, gripper held at its start.

    The path is the monotone cubic (PCHIP) through the waypoints over their index, so it does
    not overshoot them; the index runs on a minimum-jerk clock over ``(k - 1) * period_s``, so
    the motion starts and ends at rest. Yaw is unwrapped from the start pose's yaw. Where the
    motion starts is not changed: a first waypoint away from ``start_pose`` is the envelope's
    to refuse.
    """
    points = np.asarray(waypoints, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 4 or len(points) < 2:
        raise InvalidInputError(
            f"waypoints must be (k >= 2, 4) as x, y, z, yaw; got shape {points.shape}"
        )
    points = points.copy()
    points[0, 3] = unwrap_near(float(points[0, 3]), float(start_pose[YAW]))
    points[:, 3] = np.unwrap(points[:, 3])
    duration_s = (len(points) - 1) * period_s
    n_samples = max(2, round(duration_s * rate_hz) + 1)
    times = np.linspace(0.0, duration_s, n_samples)
    blend, d_blend, dd_blend = min_jerk_blend(times / duration_s)
    scale = len(points) - 1
    index = blend * scale
    index_rate = d_blend * scale / duration_s
    index_accel = dd_blend * scale / duration_s**2
    path = PchipInterpolator(np.arange(len(points)), points, axis=0)
    first, second = path.derivative(1), path.derivative(2)
    n = len(times)
    positions = np.zeros((n, 5))
    velocities = np.zeros((n, 5))
    accelerations = np.zeros((n, 5))
    positions[:, :4] = path(index)
    velocities[:, :4] = first(index) * index_rate[:, None]
    accelerations[:, :4] = (
        second(index) * index_rate[:, None] ** 2 + first(index) * index_accel[:, None]
    )
    positions[:, GRIPPER] = start_pose[GRIPPER]
    return CartesianTrajectory(times, positions, velocities, accelerations)


def gripper_trajectory(
    start_pose: FloatArray, closure: float, rate_hz: float, duration_s: float = GRIPPER_MOTION_S
) -> CartesianTrajectory:
    """The arm holding ``start_pose`` while the gripper goes to ``closure`` (0 open, 1 closed)
    on a minimum-jerk profile."""
    if not 0.0 <= closure <= 1.0:
        raise InvalidInputError(f"closure must be in [0, 1], got {closure}")
    times = np.linspace(0.0, duration_s, max(2, round(duration_s * rate_hz) + 1))
    blend, d_blend, dd_blend = min_jerk_blend(times / duration_s)
    change = closure - float(start_pose[GRIPPER])
    positions = np.tile(np.asarray(start_pose, dtype=np.float64), (len(times), 1))
    positions[:, GRIPPER] += change * blend
    velocities = np.zeros_like(positions)
    accelerations = np.zeros_like(positions)
    velocities[:, GRIPPER] = change * d_blend / duration_s
    accelerations[:, GRIPPER] = change * dd_blend / duration_s**2
    return CartesianTrajectory(times, positions, velocities, accelerations)
