"""What a judge sees of the motion itself, not only its end: key frames and a path trace.

Before and after images can be identical although the motion did its job (a wipe returns the
sponge to where it started), so every judge also gets camera frames taken during the motion and
the end effector's measured path drawn over the scene image as a top-down trace: the path's
shadow on the table (its x, y at table height), projected through the camera that took the
image (``camera.project_points``), blue at the start to red at the end, with a square where
the gripper closed and a ring where it opened.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from langmp.arrays import FloatArray
from langmp.camera import CameraModel, project_points
from langmp.constants import GRIPPER
from langmp.errors import InvalidInputError

KEY_FRAMES_PER_MOTION = 3
"""Frames taken during each DMP, evenly in time: enough to see a wipe or a push happen."""
MAX_KEY_FRAMES = 6
"""Frames one judge sees at most (the decomposer-free judge sees all DMPs of a task at once)."""
TRACE_WIDTH_PX = 3
CLOSED_ABOVE = 0.5
"""A gripper command above this counts as closed, for the trace's markers."""


@dataclass(frozen=True)
class MotionEvidence:
    """Frames (H, W, 3) taken during the motion, oldest first, and the trace image (None when
    nothing was measured)."""

    key_frames: tuple[NDArray[np.uint8], ...] = field(default=(), repr=False)
    trace: NDArray[np.uint8] | None = field(default=None, repr=False)


def draw_path_trace(
    rgb: NDArray[np.uint8],
    camera: CameraModel,
    poses: FloatArray,
    table_height_m: float,
) -> NDArray[np.uint8]:
    """``rgb`` with the path of ``poses`` (N, >=3; base frame, closure in column 4 if present)
    drawn as its shadow on the table, seen through ``camera``."""
    path = np.asarray(poses, dtype=np.float64)
    if path.ndim != 2 or path.shape[1] < 3 or len(path) == 0:
        raise InvalidInputError(f"poses must have shape (N, >=3) with N >= 1, got {path.shape}")
    shadow = np.column_stack((path[:, :2], np.full(len(path), table_height_m)))
    uv, depth_m = project_points(shadow, camera)
    image = Image.fromarray(np.ascontiguousarray(rgb))
    draw = ImageDraw.Draw(image)
    visible = depth_m > 0
    n = len(path)
    for k in range(n - 1):
        if visible[k] and visible[k + 1]:
            draw.line(
                [tuple(uv[k]), tuple(uv[k + 1])],
                fill=_gradient(k / max(n - 2, 1)),
                width=TRACE_WIDTH_PX,
            )
    if path.shape[1] > GRIPPER:
        closed = path[:, GRIPPER] > CLOSED_ABOVE
        for switch in np.flatnonzero(np.diff(closed.astype(np.int8))) + 1:
            if visible[switch]:
                u, v = uv[switch]
                box = (u - 5, v - 5, u + 5, v + 5)
                if closed[switch]:
                    draw.rectangle(box, outline=(255, 255, 0), width=2)
                else:
                    draw.ellipse(box, outline=(255, 255, 0), width=2)
    for k, color in ((0, _gradient(0.0)), (n - 1, _gradient(1.0))):
        if visible[k]:
            u, v = uv[k]
            draw.ellipse((u - 4, v - 4, u + 4, v + 4), fill=color, outline=(255, 255, 255))
    return np.asarray(image, dtype=np.uint8)


def _gradient(fraction: float) -> tuple[int, int, int]:
    return (round(255 * fraction), 40, round(255 * (1 - fraction)))


def pick_evenly(frames: list[NDArray[np.uint8]], count: int) -> tuple[NDArray[np.uint8], ...]:
    """At most ``count`` of ``frames``, spread evenly, the last one kept (a judge of several DMPs
    sees all of them, not only the first)."""
    if len(frames) <= count:
        return tuple(frames)
    indices = np.linspace(0, len(frames) - 1, count).round().astype(int)
    return tuple(frames[i] for i in indices)
