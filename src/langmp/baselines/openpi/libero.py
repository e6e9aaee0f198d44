"""Observations and actions in the layout of openpi's LIBERO example (``examples/libero/main.py``).

LIBERO rather than DROID because its actions are end-effector deltas, which this project's robot
interface tracks (DROID's are joint velocities). Observation: ``observation/image`` (the fixed
camera) and ``observation/wrist_image``, uint8 (224, 224, 3) by ``resize_with_pad``;
``observation/state`` (8,): TCP position (m), hand orientation as an axis-angle (rad) and the
two finger joints (m, as robosuite's Panda reports them: +w/2, -w/2); ``prompt``: the
instruction. Action (7,) per step, as robosuite's OSC_POSE controller reads it at LIBERO's
20 Hz: clipped to [-1, 1], then position delta x 0.05 m and rotation delta x 0.5 rad; only the
rotation about base z acts (the tool points down); gripper > 0 closes.
"""

from __future__ import annotations

from typing import Any, Final

import numpy as np
from numpy.typing import NDArray
from PIL import Image
from scipy.interpolate import CubicSpline, PchipInterpolator
from scipy.spatial.transform import Rotation

from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, YAW
from langmp.errors import PolicyServerError
from langmp.robot import EndEffectorState, Observation
from langmp.trajectory import CartesianTrajectory

IMAGE_SIZE_PX: Final = 224
ACTION_DIM: Final = 7
ACTION_STEP_S: Final = 0.05
"""LIBERO's control period (robosuite at 20 Hz): one action per step."""
POSITION_SCALE_M: Final = 0.05
ROTATION_SCALE_RAD: Final = 0.5
REPLAN_STEPS: Final = 5
"""Actions executed from each chunk before the next query, as the LIBERO example does."""


def resize_with_pad(image: NDArray[np.uint8], size_px: int = IMAGE_SIZE_PX) -> NDArray[np.uint8]:
    """openpi's ``image_tools.resize_with_pad`` (bilinear, aspect kept, zero bars)."""
    height, width = image.shape[:2]
    if (height, width) == (size_px, size_px):
        return image
    ratio = max(width / size_px, height / size_px)
    resized = Image.fromarray(image).resize(
        (int(width / ratio), int(height / ratio)), resample=Image.Resampling.BILINEAR
    )
    canvas = Image.new(resized.mode, (size_px, size_px), 0)
    canvas.paste(resized, ((size_px - resized.width) // 2, (size_px - resized.height) // 2))
    return np.asarray(canvas, dtype=np.uint8)


def hand_axis_angle_rad(yaw_rad: float) -> FloatArray:
    """The pointing-down hand at ``yaw_rad`` as a rotation vector: Rz(yaw) Rx(pi)."""
    rotation = Rotation.from_euler("z", yaw_rad) * Rotation.from_euler("x", np.pi)
    return np.asarray(rotation.as_rotvec(), dtype=np.float64)


def libero_state(observation: Observation) -> NDArray[np.float32]:
    return libero_state_of(observation.end_effector)


def libero_state_of(ee: EndEffectorState) -> NDArray[np.float32]:
    """(8,) float32: TCP position (m), hand axis-angle (rad), finger joints (+w/2, -w/2 m)."""
    half_m = ee.gripper_width_m / 2
    return np.concatenate(
        [ee.position_m, hand_axis_angle_rad(ee.yaw_rad), [half_m, -half_m]]
    ).astype(np.float32)


def libero_observation(
    observation: Observation, instruction: str, *, camera: str, wrist_camera: str | None
) -> dict[str, Any]:
    """The request the LIBERO example sends; a robot without ``wrist_camera`` sends a black
    wrist image, as openpi pads a missing view."""
    image = resize_with_pad(observation.frames[camera].rgb)
    wrist = (
        resize_with_pad(observation.frames[wrist_camera].rgb)
        if wrist_camera is not None and wrist_camera in observation.frames
        else np.zeros_like(image)
    )
    return {
        "observation/image": image,
        "observation/wrist_image": wrist,
        "observation/state": libero_state(observation),
        "prompt": instruction,
    }


def action_chunk(reply: dict[Any, Any]) -> FloatArray:
    """The (H, 7) chunk of a server's reply, or ``PolicyServerError`` naming what is wrong."""
    if "actions" not in reply:
        raise PolicyServerError(f"the reply has no 'actions'; keys: {sorted(map(str, reply))}")
    actions = np.asarray(reply["actions"])
    if actions.ndim != 2 or actions.shape[0] < 1 or actions.shape[1] != ACTION_DIM:
        raise PolicyServerError(
            f"'actions' must be (H, {ACTION_DIM}) LIBERO actions (dx, dy, dz, drx, dry, drz, "
            f"gripper), got shape {actions.shape}"
        )
    if not np.issubdtype(actions.dtype, np.number) or not np.all(np.isfinite(actions)):
        raise PolicyServerError("'actions' must be finite numbers")
    return np.asarray(actions, dtype=np.float64)


def chunk_poses(actions: FloatArray, start_pose: FloatArray) -> FloatArray:
    """(n + 1, 5) poses: ``start_pose`` then one per action, each the previous moved by the
    action's scaled delta, with the gripper's closure set by the action's sign."""
    a = np.clip(actions, -1.0, 1.0)
    steps = np.zeros((len(a), 5))
    steps[:, :3] = a[:, :3] * POSITION_SCALE_M
    steps[:, YAW] = a[:, 5] * ROTATION_SCALE_RAD
    poses = np.vstack([start_pose, start_pose + np.cumsum(steps, axis=0)])
    poses[1:, GRIPPER] = (a[:, 6] > 0).astype(np.float64)
    return poses


def chunk_trajectory(
    poses: FloatArray, rate_hz: float, start_velocity: FloatArray
) -> CartesianTrajectory:
    """The poses one ``ACTION_STEP_S`` apart as a reference at ``rate_hz``: a cubic spline
    leaving at ``start_velocity`` (the arm's, so chunks join without a jolt) and ending at the
    last step's velocity; the gripper by a monotone spline, so it never leaves [0, 1]."""
    knots_s = np.arange(len(poses)) * ACTION_STEP_S
    t = np.linspace(0.0, knots_s[-1], round(knots_s[-1] * rate_hz) + 1)
    end_velocity = (poses[-1, :GRIPPER] - poses[-2, :GRIPPER]) / ACTION_STEP_S
    arm = CubicSpline(
        knots_s,
        poses[:, :GRIPPER],
        bc_type=((1, start_velocity[:GRIPPER]), (1, end_velocity)),
    )
    gripper = PchipInterpolator(knots_s, poses[:, GRIPPER])
    return CartesianTrajectory(
        times_s=t,
        positions=np.column_stack([arm(t), gripper(t)]),
        velocities=np.column_stack([arm(t, 1), gripper(t, 1)]),
        accelerations=np.column_stack([arm(t, 2), gripper(t, 2)]),
    )
