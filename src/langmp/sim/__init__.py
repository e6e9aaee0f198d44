"""The simulated Franka tabletop in MuJoCo.

Public API (stable; other subpackages build on it):

- ``SimRobot(scene, config=None, envelope=None)``: implements ``langmp.robot.Robot``
  (``description``, ``observe``, ``execute(trajectory, on_step=None, clamp=False)``,
  ``snapshot``, ``restore``, the frame hook) and ``langmp.ground_truth.GroundTruthRobot``
  (checker-only ``ground_truth_*`` and tick listeners), plus ``reset(scene)`` (new poses
  without recompiling), ``move_to``, ``hold``, ``render``, ``commanded_pose``, ``close`` (also a
  context manager). Its envelope defaults to ``PANDA_TABLETOP_ENVELOPE``.
- Scenes: ``SceneSpec``, ``ObjectSpec``, ``randomize_poses``, the object ``LIBRARY``, and the
  registry ``builtin_scenes()`` / ``get_scene(name, seed)``.
- Safety, re-exported from ``langmp.safety``: ``SafetyEnvelope``, ``check_trajectory``,
  ``clamp_trajectory``, ``clip_to_workspace``, ``SafetyReport``, ``EnvelopeViolationError``.
- Cameras: ``CameraSpec``, ``FRONT_CAMERA``, ``WRIST_CAMERA``; frames are
  ``langmp.camera.RGBDFrame``.
- ``WorldConfig`` (timestep, cameras, shadows off by default), ``min_jerk`` moves.
- Gymnasium: importing ``langmp.sim`` registers ``langmp/Tabletop-v0`` (``TabletopEnv``).
- Video, re-exported from ``langmp.video``: ``VideoRecorder(robot)`` as a context manager,
  ``write_mp4``/``write_gif``/``write_png``.
"""

from langmp.safety import (
    EnvelopeViolationError,
    SafetyEnvelope,
    SafetyReport,
    Violation,
    check_trajectory,
    clamp_trajectory,
    clip_to_workspace,
)
from langmp.sim.builtin_scenes import BuiltinScene, builtin_scenes, get_scene
from langmp.sim.camera import FRONT_CAMERA, WRIST_CAMERA, CameraSpec
from langmp.sim.gym_env import ENV_ID, TabletopEnv, register
from langmp.sim.objects import LIBRARY, ObjectKind
from langmp.sim.reference import min_jerk
from langmp.sim.robot import SimRobot, SimSnapshot
from langmp.sim.scene_spec import ObjectSpec, PlacementRegion, SceneSpec, randomize_poses
from langmp.sim.world import World, WorldConfig
from langmp.video import VideoRecorder, write_gif, write_mp4, write_png

register()

__all__ = [
    "ENV_ID",
    "FRONT_CAMERA",
    "LIBRARY",
    "WRIST_CAMERA",
    "BuiltinScene",
    "CameraSpec",
    "EnvelopeViolationError",
    "ObjectKind",
    "ObjectSpec",
    "PlacementRegion",
    "SafetyEnvelope",
    "SafetyReport",
    "SceneSpec",
    "SimRobot",
    "SimSnapshot",
    "TabletopEnv",
    "VideoRecorder",
    "Violation",
    "World",
    "WorldConfig",
    "builtin_scenes",
    "check_trajectory",
    "clamp_trajectory",
    "clip_to_workspace",
    "get_scene",
    "min_jerk",
    "randomize_poses",
    "write_gif",
    "write_mp4",
    "write_png",
]
