"""Pinhole camera model shared by every RGB-D source: the simulator and a real camera driver.

Conventions (those of OpenCV and of most RGB-D drivers, not MuJoCo's): the camera frame has
x right, y down, z forward along the optical axis; depth is the metric z coordinate in that frame,
not the ray length. The robot base frame has x forward, y left, z up, with z = 0 on the table top.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from langmp.arrays import FloatArray
from langmp.errors import InvalidInputError


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics in pixels; (cx_px, cy_px) is measured from the top-left pixel's corner."""

    width_px: int
    height_px: int
    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float

    @property
    def matrix(self) -> FloatArray:
        """The 3x3 calibration matrix K."""
        return np.array(
            [[self.fx_px, 0.0, self.cx_px], [0.0, self.fy_px, self.cy_px], [0.0, 0.0, 1.0]]
        )


@dataclass(frozen=True)
class CameraExtrinsics:
    """Rigid transform from the camera frame to the robot base frame, as a 4x4 matrix."""

    base_from_camera: FloatArray = field(repr=False)

    def __post_init__(self) -> None:
        transform = np.asarray(self.base_from_camera, dtype=np.float64)
        if transform.shape != (4, 4) or not np.all(np.isfinite(transform)):
            raise InvalidInputError(
                f"base_from_camera must be a finite 4x4 matrix, got shape {transform.shape}"
            )
        object.__setattr__(self, "base_from_camera", transform)

    @property
    def camera_from_base(self) -> FloatArray:
        rotation = self.base_from_camera[:3, :3]
        inverse = np.eye(4)
        inverse[:3, :3] = rotation.T
        inverse[:3, 3] = -rotation.T @ self.base_from_camera[:3, 3]
        return inverse


@dataclass(frozen=True)
class CameraModel:
    """Everything needed to move between pixels and robot-frame points."""

    name: str
    intrinsics: CameraIntrinsics
    extrinsics: CameraExtrinsics


def project_points(points_base_m: FloatArray, camera: CameraModel) -> tuple[FloatArray, FloatArray]:
    """Project robot-frame points (N, 3) to pixel coordinates (N, 2) and camera depths (N,).

    Pixel (u, v) = (0.5, 0.5) is the center of the top-left pixel. Points behind the camera get
    a non-positive depth; their pixel coordinates are meaningless.
    """
    points = np.atleast_2d(np.asarray(points_base_m, dtype=np.float64))
    if points.shape[-1] != 3:
        raise InvalidInputError(f"points must have shape (N, 3), got {points.shape}")
    transform = camera.extrinsics.camera_from_base
    points_camera = points @ transform[:3, :3].T + transform[:3, 3]
    depth_m = points_camera[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        pixels = points_camera[:, :2] / depth_m[:, None]
    k = camera.intrinsics
    uv = np.column_stack((k.fx_px * pixels[:, 0] + k.cx_px, k.fy_px * pixels[:, 1] + k.cy_px))
    return uv, depth_m


def backproject_pixels(uv_px: FloatArray, depth_m: FloatArray, camera: CameraModel) -> FloatArray:
    """Lift pixel coordinates (N, 2) with camera depths (N,) to robot-frame points (N, 3)."""
    uv = np.atleast_2d(np.asarray(uv_px, dtype=np.float64))
    depth = np.asarray(depth_m, dtype=np.float64).reshape(-1)
    if uv.shape[-1] != 2 or uv.shape[0] != depth.shape[0]:
        raise InvalidInputError(
            f"uv_px must be (N, 2) and depth_m (N,), got {uv.shape} and {depth.shape}"
        )
    k = camera.intrinsics
    x = (uv[:, 0] - k.cx_px) / k.fx_px * depth
    y = (uv[:, 1] - k.cy_px) / k.fy_px * depth
    points_camera = np.column_stack((x, y, depth))
    transform = camera.extrinsics.base_from_camera
    return points_camera @ transform[:3, :3].T + transform[:3, 3]


def pixel_grid(intrinsics: CameraIntrinsics) -> FloatArray:
    """Pixel-center coordinates (H, W, 2) of every pixel, for back-projecting a whole image."""
    u = np.arange(intrinsics.width_px, dtype=np.float64) + 0.5
    v = np.arange(intrinsics.height_px, dtype=np.float64) + 0.5
    uu, vv = np.meshgrid(u, v)
    return np.stack((uu, vv), axis=-1)


@dataclass(frozen=True)
class RGBDFrame:
    """One RGB-D image with the camera that took it.

    ``depth_m`` holds camera-frame z in meters; 0 or NaN marks a pixel with no depth.
    ``segmentation`` (simulator only) holds an object id per pixel, -1 for background; the
    ids index ``segmentation_labels``.
    """

    rgb: NDArray[np.uint8] = field(repr=False)
    depth_m: NDArray[np.float32] = field(repr=False)
    camera: CameraModel
    time_s: float = 0.0
    segmentation: NDArray[np.int32] | None = field(default=None, repr=False)
    segmentation_labels: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        h, w = self.camera.intrinsics.height_px, self.camera.intrinsics.width_px
        if self.rgb.shape != (h, w, 3):
            raise InvalidInputError(f"rgb must be ({h}, {w}, 3), got {self.rgb.shape}")
        if self.depth_m.shape != (h, w):
            raise InvalidInputError(f"depth_m must be ({h}, {w}), got {self.depth_m.shape}")
        if self.segmentation is not None and self.segmentation.shape != (h, w):
            raise InvalidInputError(
                f"segmentation must be ({h}, {w}), got {self.segmentation.shape}"
            )
