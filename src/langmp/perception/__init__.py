"""Perception: from an RGB-D frame to labeled 3D object poses and the scene description.

``perceive(frame, end_effector)`` runs the default simulator-segmentation detector, back-projects
each mask through depth into the robot frame, estimates positions, top heights, oriented boxes
and yaws, and returns a ``SceneState``; ``describe_scene(state)`` renders it as text.
"""

from langmp.perception.depth_noise import DepthNoiseModel, apply_depth_noise, noisy_frame
from langmp.perception.detector import Detection, Detector
from langmp.perception.pipeline import (
    MissedDetection,
    PerceptionConfig,
    PerceptionResult,
    describe_scene,
    find_held_object,
    perceive,
    perceive_frame,
)
from langmp.perception.scene import SceneObject, SceneState
from langmp.perception.sim_segmentation import SimSegmentationDetector

__all__ = [
    "DepthNoiseModel",
    "Detection",
    "Detector",
    "MissedDetection",
    "PerceptionConfig",
    "PerceptionResult",
    "SceneObject",
    "SceneState",
    "SimSegmentationDetector",
    "apply_depth_noise",
    "describe_scene",
    "find_held_object",
    "noisy_frame",
    "perceive",
    "perceive_frame",
]
