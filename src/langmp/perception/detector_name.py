"""How a run's summary names the detector it perceived with."""

from __future__ import annotations

from langmp.perception.detector import Detector
from langmp.perception.sim_segmentation import SimSegmentationDetector
from langmp.perception.vlm_labeler import VLMLabelerDetector


def describe_detector(detector: Detector) -> str:
    """How summary.json names the detector an agent perceives with."""
    if isinstance(detector, SimSegmentationDetector):
        return "sim (labels from the scene spec, masks from the segmentation render)"
    if isinstance(detector, VLMLabelerDetector):
        vocabulary = f"{len(detector.labels)} labels" if detector.labels else "open"
        return f"vlm:{detector.model.name} (VLM labeler, vocabulary: {vocabulary})"
    return type(detector).__name__
