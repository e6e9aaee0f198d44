"""One look at the world for Algorithm 1: the observation, the scene perception derives from it
(merged with the last look), its description and the camera image."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from langmp.agent.config import AgentConfig
from langmp.camera import CameraModel
from langmp.errors import PlanningError
from langmp.perception import describe_scene, perceive
from langmp.perception.memory import track_scene
from langmp.perception.pipeline import PerceptionConfig
from langmp.perception.scene import SceneState
from langmp.robot import Observation, Robot


@dataclass(frozen=True)
class Perceived:
    """One look at the world: the observation, the scene, its text and the RGB image."""

    observation: Observation
    scene: SceneState
    description: str
    image: NDArray[np.uint8]
    camera: CameraModel


def observe_scene(
    robot: Robot[Any],
    config: AgentConfig,
    perception: PerceptionConfig,
    last: SceneState | None = None,
) -> Perceived:
    """One look through ``config.camera``: the observation, and the scene that ``perception``
    with ``config.detector`` derives from it and the measured end effector, merged with the
    ``last`` look (``track_scene``: held and hidden objects keep their estimates)."""
    return perceive_observation(robot.observe(), config, perception, last)


def perceive_observation(
    observation: Observation,
    config: AgentConfig,
    perception: PerceptionConfig,
    last: SceneState | None = None,
) -> Perceived:
    """``observe_scene`` of an observation already taken (say, rendered on another thread)."""
    if config.camera not in observation.frames:
        raise PlanningError(
            f"camera {config.camera!r} not on this robot; cameras: " + ", ".join(observation.frames)
        )
    frame = observation.frames[config.camera]
    looked = perceive(frame, observation.end_effector, config.detector, perception)
    scene = track_scene(last, looked, perception)
    return Perceived(observation, scene, describe_scene(scene), frame.rgb, frame.camera)
