"""A tiny exact ray caster for perception tests: a table plane, yawed boxes, upright cylinders
and spheres.

Every pixel's ray is intersected analytically with each shape, so depth and segmentation are
exact and the right answers (centers, tops, yaws) are known.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from langmp.camera import CameraExtrinsics, CameraIntrinsics, CameraModel, RGBDFrame, pixel_grid

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Box:
    label: str
    center_xy_m: tuple[float, float]
    size_m: tuple[float, float, float]  # length along yaw, width, height; bottom at base_z_m
    yaw_rad: float = 0.0
    base_z_m: float = 0.0

    @property
    def center_m(self) -> FloatArray:
        return np.array([*self.center_xy_m, self.base_z_m + self.size_m[2] / 2])


@dataclass(frozen=True)
class Cylinder:
    label: str
    center_xy_m: tuple[float, float]
    radius_m: float
    height_m: float
    base_z_m: float = 0.0

    @property
    def center_m(self) -> FloatArray:
        return np.array([*self.center_xy_m, self.base_z_m + self.height_m / 2])


@dataclass(frozen=True)
class Sphere:
    label: str
    center_xy_m: tuple[float, float]
    radius_m: float
    base_z_m: float = 0.0

    @property
    def center_m(self) -> FloatArray:
        return np.array([*self.center_xy_m, self.base_z_m + self.radius_m])


Shape = Box | Cylinder | Sphere


def look_at_camera(
    position_m: tuple[float, float, float],
    target_m: tuple[float, float, float],
    width_px: int = 320,
    height_px: int = 240,
    fov_y_deg: float = 50.0,
) -> CameraModel:
    """A pinhole camera at ``position_m`` looking at ``target_m`` (OpenCV axes: x right, y down)."""
    eye = np.asarray(position_m, dtype=np.float64)
    forward = np.asarray(target_m, dtype=np.float64) - eye
    forward /= np.linalg.norm(forward)
    up_hint = np.array([0.0, 0.0, 1.0]) if abs(forward[2]) < 0.99 else np.array([1.0, 0.0, 0.0])
    right = np.cross(forward, up_hint)
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    transform = np.eye(4)
    transform[:3, :3] = np.column_stack((right, down, forward))
    transform[:3, 3] = eye
    f_px = height_px / 2 / np.tan(np.radians(fov_y_deg) / 2)
    intrinsics = CameraIntrinsics(width_px, height_px, f_px, f_px, width_px / 2, height_px / 2)
    return CameraModel("synthetic", intrinsics, CameraExtrinsics(transform))


def _hit_box(origin: FloatArray, dirs: FloatArray, box: Box) -> FloatArray:
    """Ray parameter t of the first hit (inf for a miss); rays are origin + t * dirs."""
    c, s = np.cos(box.yaw_rad), np.sin(box.yaw_rad)
    rot = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])  # base -> box frame
    o = rot @ (origin - box.center_m)
    d = dirs @ rot.T
    half = np.asarray(box.size_m) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - o) / d
        t2 = (half - o) / d
    t_near = np.nanmax(np.minimum(t1, t2), axis=1)
    t_far = np.nanmin(np.maximum(t1, t2), axis=1)
    hit = (t_near <= t_far) & (t_near > 0)
    return np.where(hit, t_near, np.inf)


def _hit_cylinder(origin: FloatArray, dirs: FloatArray, cyl: Cylinder) -> FloatArray:
    o = origin - np.array([*cyl.center_xy_m, 0.0])
    z_lo, z_hi = cyl.base_z_m, cyl.base_z_m + cyl.height_m
    a = dirs[:, 0] ** 2 + dirs[:, 1] ** 2
    b = 2 * (o[0] * dirs[:, 0] + o[1] * dirs[:, 1])
    cc = o[0] ** 2 + o[1] ** 2 - cyl.radius_m**2
    disc = b * b - 4 * a * cc
    with np.errstate(divide="ignore", invalid="ignore"):
        t_side = (-b - np.sqrt(disc)) / (2 * a)
        z_side = o[2] + t_side * dirs[:, 2]
        side_ok = (disc >= 0) & (t_side > 0) & (z_side >= z_lo) & (z_side <= z_hi)
        t_top = (z_hi - o[2]) / dirs[:, 2]
        top_xy = o[:2] + t_top[:, None] * dirs[:, :2]
        top_ok = (t_top > 0) & (np.sum(top_xy**2, axis=1) <= cyl.radius_m**2)
    t = np.full(dirs.shape[0], np.inf)
    t = np.where(side_ok, t_side, t)
    return np.where(top_ok & (t_top < t), t_top, t)


def _hit_sphere(origin: FloatArray, dirs: FloatArray, sphere: Sphere) -> FloatArray:
    o = origin - sphere.center_m
    a = np.sum(dirs**2, axis=1)
    b = 2 * dirs @ o
    c = o @ o - sphere.radius_m**2
    disc = b * b - 4 * a * c
    with np.errstate(invalid="ignore"):
        t = (-b - np.sqrt(disc)) / (2 * a)
    return np.where((disc >= 0) & (t > 0), t, np.inf)


def render(
    camera: CameraModel, shapes: tuple[Shape, ...] | list[Shape], *, table: bool = True
) -> RGBDFrame:
    """Exact depth (camera z) and segmentation of a table and shapes; ids follow ``shapes``."""
    k = camera.intrinsics
    uv = pixel_grid(k).reshape(-1, 2)
    rays_camera = np.column_stack(
        ((uv[:, 0] - k.cx_px) / k.fx_px, (uv[:, 1] - k.cy_px) / k.fy_px, np.ones(len(uv)))
    )
    rotation = camera.extrinsics.base_from_camera[:3, :3]
    origin = camera.extrinsics.base_from_camera[:3, 3]
    dirs = rays_camera @ rotation.T  # unnormalized, so t equals camera depth
    best_t = np.full(len(uv), np.inf)
    best_id = np.full(len(uv), -1, dtype=np.int32)
    if table:
        with np.errstate(divide="ignore", invalid="ignore"):
            t_table = -origin[2] / dirs[:, 2]
        best_t = np.where(t_table > 0, t_table, np.inf)
    for index, shape in enumerate(shapes):
        if isinstance(shape, Box):
            t = _hit_box(origin, dirs, shape)
        elif isinstance(shape, Cylinder):
            t = _hit_cylinder(origin, dirs, shape)
        else:
            t = _hit_sphere(origin, dirs, shape)
        closer = t < best_t
        best_t = np.where(closer, t, best_t)
        best_id = np.where(closer, index, best_id)
    depth = np.where(np.isfinite(best_t), best_t, 0.0).reshape(k.height_px, k.width_px)
    return RGBDFrame(
        rgb=np.zeros((k.height_px, k.width_px, 3), dtype=np.uint8),
        depth_m=depth.astype(np.float32),
        camera=camera,
        segmentation=best_id.reshape(k.height_px, k.width_px),
        segmentation_labels=tuple(shape.label for shape in shapes),
    )
