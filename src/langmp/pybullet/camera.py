"""PyBullet cameras in ``langmp.camera``'s conventions (OpenCV frame, metric planar depth).

A ``langmp.sim.camera.CameraSpec`` (position, look-at point, up hint, vertical field of view)
becomes an OpenGL view and projection matrix for ``getCameraImage`` with the TinyRenderer (CPU,
no GL context). The OpenGL depth buffer d in [0, 1] is linearised to the camera-frame z,
``near * far / (far - (far - near) d)``; pixels at the far plane get depth 0 (no depth). The
segmentation buffer holds PyBullet body ids, mapped to scene-object ids (the scene spec's order);
robot, table and background are -1, as in ``langmp.sim.camera``.
"""

from __future__ import annotations

from typing import Final

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from langmp.arrays import FloatArray
from langmp.camera import CameraExtrinsics, CameraModel, RGBDFrame
from langmp.errors import InvalidInputError
from langmp.sim.camera import CameraSpec, intrinsics_from_fovy

NEAR_M: Final = 0.01
FAR_M: Final = 5.0


def base_from_camera(camera: CameraSpec) -> FloatArray:
    """Camera-to-base transform (4, 4) with OpenCV axes: x right, y down, z forward."""
    eye = np.asarray(camera.pos_m, dtype=np.float64)
    forward = np.asarray(camera.lookat_m, dtype=np.float64) - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    transform = np.eye(4)
    transform[:3, :3] = np.column_stack((right, np.cross(forward, right), forward))
    transform[:3, 3] = eye
    return transform


def camera_model(camera: CameraSpec) -> CameraModel:
    return CameraModel(
        name=camera.name,
        intrinsics=intrinsics_from_fovy(camera.fovy_deg, camera.width_px, camera.height_px),
        extrinsics=CameraExtrinsics(base_from_camera(camera)),
    )


def linear_depth_m(buffer: NDArray[np.float32], near_m: float, far_m: float) -> NDArray[np.float32]:
    """Camera-frame z (m) from an OpenGL depth buffer; 0 where nothing is nearer than far."""
    d = np.asarray(buffer, dtype=np.float64)
    depth = near_m * far_m / (far_m - (far_m - near_m) * d)
    depth[d >= 1.0 - 1e-7] = 0.0
    return depth.astype(np.float32)


class PyBulletCamera:
    """Renders RGB, metric depth and scene-object segmentation for one fixed camera."""

    def __init__(self, client: int, camera: CameraSpec, object_ids: dict[int, int]) -> None:
        if camera.mount is not None:
            raise InvalidInputError(
                f"camera {camera.name!r} is mounted on {camera.mount!r}; the PyBullet backend has "
                "fixed cameras only (mount=None)"
            )
        self.spec = camera
        self.model = camera_model(camera)
        self._client = client
        self._view = pb.computeViewMatrix(camera.pos_m, camera.lookat_m, camera.up)
        self._projection = pb.computeProjectionMatrixFOV(
            camera.fovy_deg, camera.width_px / camera.height_px, NEAR_M, FAR_M
        )
        size = max(object_ids, default=-1) + 2
        self._lookup = np.full(size, -1, dtype=np.int32)
        for body, index in object_ids.items():
            self._lookup[body] = index

    def render(
        self,
        time_s: float,
        labels: tuple[str, ...],
        *,
        depth: bool = True,
        segmentation: bool = True,
    ) -> RGBDFrame:
        flags = 0 if segmentation else pb.ER_NO_SEGMENTATION_MASK
        w, h = self.spec.width_px, self.spec.height_px
        _, _, rgba, depth_buffer, seg_buffer = pb.getCameraImage(
            w,
            h,
            viewMatrix=self._view,
            projectionMatrix=self._projection,
            renderer=pb.ER_TINY_RENDERER,
            flags=flags,
            physicsClientId=self._client,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()
        depth_m = (
            linear_depth_m(np.asarray(depth_buffer).reshape(h, w), NEAR_M, FAR_M)
            if depth
            else np.zeros((h, w), dtype=np.float32)
        )
        seg = None
        if segmentation:
            bodies = np.asarray(seg_buffer, dtype=np.int64).reshape(h, w)
            seg = np.full((h, w), -1, dtype=np.int32)
            known = (bodies >= 0) & (bodies < len(self._lookup))
            seg[known] = self._lookup[bodies[known]]
        return RGBDFrame(
            rgb=rgb,
            depth_m=depth_m,
            camera=self.model,
            time_s=time_s,
            segmentation=seg,
            segmentation_labels=labels,
        )
