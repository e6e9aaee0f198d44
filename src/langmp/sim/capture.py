"""A look at the tabletop that another process renders: the state the cameras see, as data.

Rendering and perception hold Python's global lock for most of a look (MuJoCo's renderer does),
so a thread of the same process cannot take them off the control loop. ``CapturedState`` is
what a camera needs (the scene, the world's options, positions, velocities and the moved bodies'
poses), small and picklable; calling it rebuilds that world once per process and renders its
cameras there, with GL contexts of that process's own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from langmp.arrays import FloatArray
from langmp.robot import EndEffectorState, Observation
from langmp.sim.camera import CameraRenderer
from langmp.sim.scene_spec import SceneSpec
from langmp.sim.world import World, WorldConfig

_RENDERERS: dict[tuple[SceneSpec, WorldConfig], tuple[World, CameraRenderer]] = {}
"""This process's copy of the last world rendered (one: a look process serves one episode)."""


@dataclass(frozen=True)
class CapturedState:
    """The tabletop at ``time_s``: ``qpos``, ``qvel``, the bodies' poses in the model
    (``body_pos``, ``body_quat``: a scene script moves fixed objects there), the end effector
    and the arm's joints as measured; ``cameras`` to render."""

    scene: SceneSpec
    config: WorldConfig
    cameras: tuple[str, ...]
    time_s: float
    qpos: FloatArray = field(repr=False)
    qvel: FloatArray = field(repr=False)
    body_pos: FloatArray = field(repr=False)
    body_quat: FloatArray = field(repr=False)
    end_effector: EndEffectorState = field(repr=False)
    joint_positions_rad: FloatArray = field(repr=False)

    @classmethod
    def of(cls, world: World, cameras: tuple[str, ...], end_effector: EndEffectorState,
           joint_positions_rad: FloatArray) -> CapturedState:  # fmt: skip
        model, data = world.model, world.data
        return cls(
            world.scene,
            world.config,
            cameras,
            world.time_s,
            data.qpos.copy(),
            data.qvel.copy(),
            model.body_pos.copy(),
            model.body_quat.copy(),
            end_effector,
            np.asarray(joint_positions_rad, dtype=np.float64).copy(),
        )

    def __call__(self) -> Observation:
        """Render ``cameras`` in this process (its first call builds the world: a second)."""
        key = (self.scene, self.config)
        if key not in _RENDERERS:
            for _, renderer in _RENDERERS.values():
                renderer.close()
            _RENDERERS.clear()
            world = World(self.scene, self.config)
            renderer = CameraRenderer(
                world.model, self.config.cameras, world.geom_object_ids, self.scene.labels
            )
            _RENDERERS[key] = (world, renderer)
        world, renderer = _RENDERERS[key]
        model, data = world.model, world.data
        data.qpos[:], data.qvel[:] = self.qpos, self.qvel
        model.body_pos[:], model.body_quat[:] = self.body_pos, self.body_quat
        data.time = self.time_s
        mujoco.mj_forward(model, data)
        frames = {name: renderer.render(data, name) for name in self.cameras}
        return Observation(frames, self.end_effector, self.joint_positions_rad, self.time_s)
