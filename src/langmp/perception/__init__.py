"""Perception: from an RGB-D frame to labeled 3D object poses and the scene description.

``perceive(frame, end_effector)`` runs the default simulator-segmentation detector, back-projects
each mask through depth into the robot frame, estimates positions, top heights, oriented boxes
and yaws, and returns a ``SceneState``; ``track_scene(last, new)`` merges it into the last look
(held, hidden and unmoved objects); ``describe_scene(state)`` renders it as text.
Other detectors: ``VLMLabelerDetector`` (a VLM names and points, masks grow from the points) and
``open_vocab.OpenVocabularyDetector`` (OWLv2 + SAM, an optional extra).
"""

from langmp.perception.depth_noise import DepthNoiseModel, apply_depth_noise, noisy_frame
from langmp.perception.detector import Detection, Detector
from langmp.perception.memory import track_scene
from langmp.perception.pipeline import (
    MissedDetection,
    PerceptionConfig,
    PerceptionResult,
    describe_scene,
    find_held_object,
    perceive,
    perceive_frame,
)
from langmp.perception.point_segment import DepthRegionSegmenter, PointSegmenter, SurfaceLimits
from langmp.perception.scene import SceneObject, SceneState
from langmp.perception.sim_segmentation import SimSegmentationDetector
from langmp.perception.vlm_labeler import (
    LabelingResult,
    PointedObject,
    PointingReply,
    SkippedPoint,
    VLMLabelerDetector,
)

__all__ = [
    "DepthNoiseModel",
    "DepthRegionSegmenter",
    "Detection",
    "Detector",
    "LabelingResult",
    "MissedDetection",
    "PerceptionConfig",
    "PerceptionResult",
    "PointSegmenter",
    "PointedObject",
    "PointingReply",
    "SceneObject",
    "SceneState",
    "SimSegmentationDetector",
    "SkippedPoint",
    "SurfaceLimits",
    "VLMLabelerDetector",
    "apply_depth_noise",
    "describe_scene",
    "find_held_object",
    "noisy_frame",
    "perceive",
    "perceive_frame",
    "track_scene",
]
