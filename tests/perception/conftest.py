"""Shared cameras and states for the perception tests.

The VLM labeler's tests reuse the model layer's real HTTP test server (``tests/models``), which
pytest would put on ``sys.path`` only when it collects that folder; it is added here too.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from langmp.camera import CameraModel
from langmp.robot import EndEffectorState

from .synthetic import look_at_camera

MODELS_TESTS = str(Path(__file__).resolve().parents[1] / "models")
if MODELS_TESTS not in sys.path:
    sys.path.insert(0, MODELS_TESTS)


@pytest.fixture
def oblique_camera() -> CameraModel:
    """Behind and above the robot base, looking forward and down at the workspace."""
    return look_at_camera((-0.1, 0.0, 0.9), (0.5, 0.0, 0.0), width_px=320, height_px=240)


@pytest.fixture
def top_camera() -> CameraModel:
    """Straight above the workspace, looking down."""
    return look_at_camera((0.5, 0.0, 1.0), (0.5, 0.0, 0.0), width_px=320, height_px=240)


@pytest.fixture
def open_gripper() -> EndEffectorState:
    return EndEffectorState(np.array([0.3, 0.0, 0.4, 0.0, 0.0]), np.zeros(5), 0.08, 0.0)
