"""Mask pixels plus depth to robot-frame points, the step that makes positions camera-agnostic.

Pixels with no usable depth (0, negative, NaN or inf, or beyond ``max_depth_m``) are dropped and
counted, so callers can tell "not visible" apart from "visible but no depth".
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from langmp.arrays import FloatArray
from langmp.camera import CameraModel, backproject_pixels
from langmp.errors import InvalidInputError


@dataclass(frozen=True)
class MaskPoints:
    """Robot-frame points (N, 3) in meters of one mask, with how many pixels the mask had."""

    points_base_m: FloatArray = field(repr=False)
    n_mask_pixels: int

    @property
    def n_valid(self) -> int:
        return int(self.points_base_m.shape[0])


def backproject_mask(
    mask: NDArray[np.bool_],
    depth_m: NDArray[np.floating],
    camera: CameraModel,
    *,
    max_depth_m: float = np.inf,
) -> MaskPoints:
    """Back-project the pixels of ``mask`` (H, W) that have valid depth into the robot frame."""
    if mask.shape != depth_m.shape:
        raise InvalidInputError(f"mask shape {mask.shape} must equal depth shape {depth_m.shape}")
    width = mask.shape[1]
    flat_index = np.flatnonzero(mask)
    n_mask_pixels = int(flat_index.size)
    depth = depth_m.reshape(-1)[flat_index].astype(np.float64)
    # NaN and inf fail both comparisons, so this one test drops every kind of missing depth.
    valid = (depth > 0.0) & (depth < max_depth_m)
    flat_index = flat_index[valid]
    depth = depth[valid]
    uv_px = np.empty((flat_index.size, 2))
    uv_px[:, 0] = flat_index % width + 0.5
    uv_px[:, 1] = flat_index // width + 0.5
    points = backproject_pixels(uv_px, depth, camera) if depth.size else np.empty((0, 3))
    return MaskPoints(points_base_m=points, n_mask_pixels=n_mask_pixels)
