"""The depth noise model: seeded, distance-dependent, holes at edges, perception still works."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.camera import CameraModel
from langmp.errors import InvalidInputError
from langmp.perception import DepthNoiseModel, noisy_frame, perceive
from langmp.perception.depth_noise import apply_depth_noise, depth_edges
from langmp.robot import EndEffectorState

from .synthetic import Box, render


def test_noise_grows_with_distance_and_is_seeded() -> None:
    model = DepthNoiseModel(edge_dropout_prob=0.0, random_dropout_prob=0.0)
    depth = np.concatenate((np.full((200, 200), 0.5), np.full((200, 200), 2.0)), axis=1)
    noisy = apply_depth_noise(depth, model, np.random.default_rng(7))
    near_std = float(np.std(noisy[:, :200] - 0.5))
    far_std = float(np.std(noisy[:, 200:] - 2.0))
    assert near_std == pytest.approx(float(model.sigma_m(np.array(0.5))), rel=0.05)
    assert far_std == pytest.approx(float(model.sigma_m(np.array(2.0))), rel=0.05)
    assert far_std > 3 * near_std
    again = apply_depth_noise(depth, model, np.random.default_rng(7))
    np.testing.assert_array_equal(noisy, again)
    assert not np.array_equal(noisy, apply_depth_noise(depth, model, np.random.default_rng(8)))


def test_holes_appear_at_depth_edges_and_missing_stays_missing() -> None:
    depth = np.full((50, 50), 1.0)
    depth[20:30, 20:30] = 0.9  # a 10 cm step: its border is an edge
    depth[0, 0] = np.nan
    model = DepthNoiseModel(edge_dropout_prob=1.0, random_dropout_prob=0.0)
    noisy = apply_depth_noise(depth, model, np.random.default_rng(0))
    edges = depth_edges(depth, model.edge_jump_m)
    assert np.all(noisy[edges] == 0.0)
    assert noisy[0, 0] == 0.0
    assert np.all(noisy[~edges & np.isfinite(depth)] > 0.0)
    assert edges[19, 25] and edges[20, 25] and not edges[25, 25]


def test_bad_parameters_are_rejected() -> None:
    with pytest.raises(InvalidInputError, match="edge_dropout_prob"):
        DepthNoiseModel(edge_dropout_prob=1.5)
    with pytest.raises(InvalidInputError, match="sigma_base_m"):
        DepthNoiseModel(sigma_base_m=-1.0)


def test_perception_survives_default_noise(
    oblique_camera: CameraModel, open_gripper: EndEffectorState
) -> None:
    box = Box("box", (0.5, 0.05), (0.12, 0.06, 0.05), np.radians(30))
    frame = noisy_frame(render(oblique_camera, [box]), DepthNoiseModel(), seed=1)
    found = perceive(frame, open_gripper).get("box")
    np.testing.assert_allclose(found.position_m, box.center_m, atol=0.01)
    assert found.yaw_rad is not None
    assert abs(np.degrees(found.yaw_rad) - 30.0) < 5.0
