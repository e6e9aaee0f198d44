"""The detector seam and the simulator-segmentation detector."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from langmp.camera import CameraModel
from langmp.errors import InvalidInputError
from langmp.perception import Detection, Detector, SimSegmentationDetector

from .synthetic import Box, render


def test_sim_detector_gives_one_mask_per_id(oblique_camera: CameraModel) -> None:
    shapes = [Box("a", (0.5, 0.1), (0.05,) * 3), Box("a", (0.5, -0.1), (0.05,) * 3)]
    frame = render(oblique_camera, [*shapes, Box("gone", (9.0, 0.0), (0.05,) * 3)])
    detector = SimSegmentationDetector()
    assert isinstance(detector, Detector)
    detections = detector.detect(frame)
    assert [d.label for d in detections] == ["a", "a", "gone"]
    assert detections[0].n_pixels > 0
    assert detections[1].n_pixels > 0
    assert detections[2].n_pixels == 0
    assert not np.any(detections[0].mask & detections[1].mask)
    visible_only = SimSegmentationDetector(include_invisible=False).detect(frame)
    assert [d.label for d in visible_only] == ["a", "a"]


def test_sim_detector_needs_segmentation(oblique_camera: CameraModel) -> None:
    frame = replace(render(oblique_camera, []), segmentation=None)
    with pytest.raises(InvalidInputError, match="segmentation"):
        SimSegmentationDetector().detect(frame)


def test_sim_detector_rejects_ids_without_labels(oblique_camera: CameraModel) -> None:
    frame = render(oblique_camera, [Box("a", (0.5, 0.0), (0.05,) * 3)])
    with pytest.raises(InvalidInputError, match=r"ids \[0\]"):
        SimSegmentationDetector().detect(replace(frame, segmentation_labels=()))


def test_detection_validates_its_fields() -> None:
    with pytest.raises(InvalidInputError, match="label"):
        Detection(label=" ", mask=np.zeros((2, 2), bool))
    with pytest.raises(InvalidInputError, match=r"\(H, W\)"):
        Detection(label="a", mask=np.zeros(4, bool))
    with pytest.raises(InvalidInputError, match="score"):
        Detection(label="a", mask=np.zeros((2, 2), bool), score=1.5)
    assert Detection(label="a", mask=np.ones((2, 2), int)).mask.dtype == np.bool_
