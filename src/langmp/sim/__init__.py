"""The simulated Franka tabletop in MuJoCo.

Public API (stable; other subpackages build on it):

- ``SimRobot(scene, config=None, envelope=None)``: implements ``langmp.robot.Robot``
  (``description``, ``observe``, ``execute(trajectory, on_step=None, clamp=False)``,
  ``snapshot``, ``restore``, the frame hook) and ``langmp.ground_truth.GroundTruthRobot``
  (checker-only ``ground_truth_*`` and tick listeners), plus ``reset(scene)`` (new poses
  without recompiling), ``move_to``, ``hold``, ``render``, ``commanded_pose``, ``close`` (also a
  context manager). Its envelope defaults to ``PANDA_TABLETOP_ENVELOPE``.
- Scenes: ``SceneSpec``, ``ObjectSpec``, ``randomize_poses``, the object ``LIBRARY``, and the
  registry ``get_scene(name, seed)`` (every scene: ``builtin_scenes()`` in the module of that
  name, which is what ``langmp.sim.builtin_scenes`` names).
- Safety, re-exported from ``langmp.safety``: ``SafetyEnvelope``, ``check_trajectory``,
  ``clamp_trajectory``, ``clip_to_workspace``, ``SafetyReport``, ``Violation`` and its ``Limit``,
  ``EnvelopeViolationError``.
- Cameras: ``CameraSpec``, ``FRONT_CAMERA``, ``WRIST_CAMERA``; frames are
  ``langmp.camera.RGBDFrame``.
- ``WorldConfig`` (timestep, cameras, shadows off by default), ``min_jerk`` moves.
- Gymnasium: ``langmp/Tabletop-v0`` (``TabletopEnv``), registered when ``langmp.sim`` is imported
  with Gymnasium loaded (``gymnasium.make("langmp.sim:langmp/Tabletop-v0")``), by
  ``langmp.sim.gym_env``, or by ``register()``.
- Video, re-exported from ``langmp.video``: ``VideoRecorder(robot)`` as a context manager,
  ``write_mp4``/``write_gif``/``write_png``.

Names load lazily (PEP 562), so importing the package or one of its modules loads only what that
module needs (no Gymnasium, no mink for ``scene_spec``); headless rendering is chosen here, before
any module of the package imports MuJoCo.
"""

from __future__ import annotations

import importlib
import sys
from typing import TYPE_CHECKING, Any, Final

from langmp.sim.headless import use_headless_rendering

if TYPE_CHECKING:
    from langmp.safety import (
        EnvelopeViolationError,
        Limit,
        SafetyEnvelope,
        SafetyReport,
        Violation,
        check_trajectory,
        clamp_trajectory,
        clip_to_workspace,
    )
    from langmp.sim.builtin_scenes import BuiltinScene, get_scene
    from langmp.sim.camera import FRONT_CAMERA, WRIST_CAMERA, CameraSpec
    from langmp.sim.gym_env import TabletopEnv
    from langmp.sim.gym_registration import ENV_ID, register
    from langmp.sim.objects import LIBRARY, ObjectKind
    from langmp.sim.reference import min_jerk
    from langmp.sim.robot import SimRobot, SimSnapshot
    from langmp.sim.scene_spec import ObjectSpec, PlacementRegion, SceneSpec, randomize_poses
    from langmp.sim.world import World, WorldConfig
    from langmp.video import VideoRecorder, write_gif, write_mp4, write_png

_EXPORTS: Final = {
    "EnvelopeViolationError": "langmp.safety",
    "Limit": "langmp.safety",
    "SafetyEnvelope": "langmp.safety",
    "SafetyReport": "langmp.safety",
    "Violation": "langmp.safety",
    "check_trajectory": "langmp.safety",
    "clamp_trajectory": "langmp.safety",
    "clip_to_workspace": "langmp.safety",
    "BuiltinScene": "langmp.sim.builtin_scenes",
    "get_scene": "langmp.sim.builtin_scenes",
    "FRONT_CAMERA": "langmp.sim.camera",
    "WRIST_CAMERA": "langmp.sim.camera",
    "CameraSpec": "langmp.sim.camera",
    "TabletopEnv": "langmp.sim.gym_env",
    "ENV_ID": "langmp.sim.gym_registration",
    "register": "langmp.sim.gym_registration",
    "LIBRARY": "langmp.sim.objects",
    "ObjectKind": "langmp.sim.objects",
    "min_jerk": "langmp.sim.reference",
    "SimRobot": "langmp.sim.robot",
    "SimSnapshot": "langmp.sim.robot",
    "ObjectSpec": "langmp.sim.scene_spec",
    "PlacementRegion": "langmp.sim.scene_spec",
    "SceneSpec": "langmp.sim.scene_spec",
    "randomize_poses": "langmp.sim.scene_spec",
    "World": "langmp.sim.world",
    "WorldConfig": "langmp.sim.world",
    "VideoRecorder": "langmp.video",
    "write_gif": "langmp.video",
    "write_mp4": "langmp.video",
    "write_png": "langmp.video",
}
"""Each public name and the module that defines it (``__all__`` lists the same names)."""

__all__ = [
    "ENV_ID",
    "FRONT_CAMERA",
    "LIBRARY",
    "WRIST_CAMERA",
    "BuiltinScene",
    "CameraSpec",
    "EnvelopeViolationError",
    "Limit",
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
    "check_trajectory",
    "clamp_trajectory",
    "clip_to_workspace",
    "get_scene",
    "min_jerk",
    "randomize_poses",
    "register",
    "write_gif",
    "write_mp4",
    "write_png",
]


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'langmp.sim' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name]), name)
    globals()[name] = value  # later lookups skip this hook
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


use_headless_rendering()
if "gymnasium" in sys.modules:  # gymnasium.make("langmp.sim:...") imports this package
    from langmp.sim.gym_registration import register as _register

    _register()
