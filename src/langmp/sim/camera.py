"""Simulated RGB-D cameras: placement in the model, OpenCV-convention parameters, rendering.

MuJoCo cameras look along their -z axis with y up; ``langmp.camera`` uses OpenCV's convention
(x right, y down, z forward), so the camera-to-base rotation is MuJoCo's camera frame times
diag(1, -1, -1). Depth comes from the OpenGL depth buffer, linearised by ``mujoco.Renderer``: it
is the planar z distance in the camera frame (what RGB-D drivers report), not the ray length.
Segmentation maps rendered geoms to scene-object ids (the order of the scene spec); robot, table
and background are -1. Shadows and multisampling are off by default for speed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import mujoco
import numpy as np
from numpy.typing import NDArray

from langmp.arrays import FloatArray
from langmp.camera import CameraExtrinsics, CameraIntrinsics, CameraModel, RGBDFrame
from langmp.errors import RendererClosedError, UnknownNameError
from langmp.sim.assets.panda import HAND_BODY

MJ_TO_CV: Final = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class CameraSpec:
    """Where a camera sits and what it sees.

    ``pos_m`` and ``lookat_m`` are in the frame of body ``mount`` (None: the world, which is the
    robot base frame); ``up`` is a hint for the image's upward direction in that frame.
    """

    name: str
    pos_m: tuple[float, float, float]
    lookat_m: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    fovy_deg: float = 55.0
    width_px: int = 320
    height_px: int = 240
    mount: str | None = None


FRONT_CAMERA: Final = CameraSpec("front", pos_m=(1.3, 0.0, 0.85), lookat_m=(0.5, 0.0, 0.0))
"""Fixed camera across the table facing the robot, like the paper's mounted Orbbec."""
WRIST_CAMERA: Final = CameraSpec(
    "wrist",
    pos_m=(0.06, 0.0, 0.02),
    lookat_m=(0.0, 0.0, 0.3),
    up=(1.0, 0.0, 0.0),
    fovy_deg=70.0,
    mount=HAND_BODY,
)
"""Optional camera on the hand looking past the fingers."""


def lookat_quat(pos: FloatArray, lookat: FloatArray, up: FloatArray) -> FloatArray:
    """MuJoCo camera quaternion (w, x, y, z) that looks from ``pos`` at ``lookat``."""
    forward = np.asarray(lookat, float) - np.asarray(pos, float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    rotation = np.column_stack((right, true_up, -forward))
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, rotation.reshape(-1))
    return quat


def add_camera(spec: mujoco.MjSpec, camera: CameraSpec) -> None:
    """Add ``camera`` to the model being built."""
    parent = spec.worldbody if camera.mount is None else spec.body(camera.mount)
    parent.add_camera(
        name=camera.name,
        pos=list(camera.pos_m),
        quat=list(
            lookat_quat(np.array(camera.pos_m), np.array(camera.lookat_m), np.array(camera.up))
        ),
        fovy=camera.fovy_deg,
    )


def intrinsics_from_fovy(fovy_deg: float, width_px: int, height_px: int) -> CameraIntrinsics:
    """Pinhole intrinsics of a MuJoCo camera: square pixels, principal point at the centre."""
    f = 0.5 * height_px / np.tan(np.radians(fovy_deg) / 2)
    return CameraIntrinsics(width_px, height_px, f, f, width_px / 2, height_px / 2)


def camera_model(model: mujoco.MjModel, data: mujoco.MjData, camera: CameraSpec) -> CameraModel:
    """Current intrinsics and camera-to-base extrinsics (world = robot base frame)."""
    cam_id = model.camera(camera.name).id
    transform = np.eye(4)
    transform[:3, :3] = data.cam_xmat[cam_id].reshape(3, 3) @ MJ_TO_CV
    transform[:3, 3] = data.cam_xpos[cam_id]
    return CameraModel(
        name=camera.name,
        intrinsics=intrinsics_from_fovy(
            float(model.cam_fovy[cam_id]), camera.width_px, camera.height_px
        ),
        extrinsics=CameraExtrinsics(transform),
    )


def _segmentation_of_last_render(renderer: mujoco.Renderer) -> NDArray[np.int32] | None:
    """(object id, object type) per pixel, as ``mujoco.Renderer``'s segmentation mode gives
    them, read from the frame its depth mode just drew: that mode draws segmentation colours
    (for depth accuracy), so depth and segmentation cost one render, not two. None when this
    MuJoCo's renderer keeps its context elsewhere (then render segmentation on its own)."""
    context = getattr(renderer, "_mjr_context", None)
    rect = getattr(renderer, "_rect", None)
    if context is None or rect is None or getattr(renderer, "_gl_context", None) is None:
        return None
    colours = np.empty((renderer.height, renderer.width, 3), dtype=np.uint8)
    mujoco.mjr_readPixels(colours, None, rect, context)
    colours = np.flipud(colours)  # OpenGL's rows run bottom-up
    wide = colours.astype(np.uint32)
    segment = wide[:, :, 0] + wide[:, :, 1] * (2**8) + wide[:, :, 2] * (2**16)
    scene = renderer.scene
    to_output = np.full((scene.ngeom + 1, 2), -1, dtype=np.int32)  # segment 0: background
    visible = [g for g in scene.geoms[: scene.ngeom] if g.segid != -1]
    segments = np.array([g.segid + 1 for g in visible], np.int32)
    to_output[segments, 0] = [g.objid for g in visible]
    to_output[segments, 1] = [g.objtype for g in visible]
    return to_output[segment]


class CameraRenderer:
    """Renders RGB, metric depth and object segmentation for a set of cameras."""

    def __init__(
        self,
        model: mujoco.MjModel,
        cameras: tuple[CameraSpec, ...],
        geom_object_ids: NDArray[np.int32],
        labels: tuple[str, ...],
    ) -> None:
        self._model = model
        self._cameras = {c.name: c for c in cameras}
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._geom_object_ids = geom_object_ids
        self._labels = labels
        self._closed = False

    @property
    def camera_names(self) -> tuple[str, ...]:
        return tuple(self._cameras)

    @property
    def labels(self) -> tuple[str, ...]:
        return self._labels

    def camera(self, name: str) -> CameraSpec:
        try:
            return self._cameras[name]
        except KeyError:
            raise UnknownNameError(
                f"unknown camera {name!r}; cameras: {', '.join(self._cameras)}"
            ) from None

    def _renderer(self, camera: CameraSpec) -> mujoco.Renderer:
        key = (camera.height_px, camera.width_px)
        if key not in self._renderers:
            self._renderers[key] = mujoco.Renderer(self._model, camera.height_px, camera.width_px)
        return self._renderers[key]

    def render(
        self, data: mujoco.MjData, name: str, *, depth: bool = True, segmentation: bool = True
    ) -> RGBDFrame:
        """One frame from camera ``name``; depth 0 where nothing is within the far plane."""
        if self._closed:
            raise RendererClosedError(
                f"cannot render camera {name!r}: the renderer was closed; make a new SimRobot"
            )
        camera = self.camera(name)
        renderer = self._renderer(camera)
        renderer.update_scene(data, camera=name)
        rgb = renderer.render()
        h, w = camera.height_px, camera.width_px
        depth_m = np.zeros((h, w), dtype=np.float32)
        seg = None
        if depth or segmentation:
            renderer.enable_depth_rendering()
            rendered_depth = renderer.render()
            renderer.disable_depth_rendering()
            if depth:
                depth_m = rendered_depth
                far = self._model.vis.map.zfar * self._model.stat.extent
                depth_m[depth_m >= 0.999 * far] = 0.0
            if segmentation:
                raw = _segmentation_of_last_render(renderer)
                if raw is None:
                    renderer.enable_segmentation_rendering()
                    raw = renderer.render()
                    renderer.disable_segmentation_rendering()
                seg = np.full((h, w), -1, dtype=np.int32)
                is_geom = raw[:, :, 1] == int(mujoco.mjtObj.mjOBJ_GEOM)
                seg[is_geom] = self._geom_object_ids[raw[:, :, 0][is_geom]]
        return RGBDFrame(
            rgb=rgb,
            depth_m=depth_m,
            camera=camera_model(self._model, data, camera),
            time_s=float(data.time),
            segmentation=seg,
            segmentation_labels=self._labels,
        )

    def close(self) -> None:
        """Free every GL context (idempotent); rendering afterwards raises."""
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()
        self._closed = True
