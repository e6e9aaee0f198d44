"""Back-projection of exact synthetic depth: a plane and a box with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.camera import CameraModel
from langmp.errors import InvalidInputError
from langmp.perception.backproject import backproject_mask

from .synthetic import Box, render


def test_table_plane_backprojects_to_z_zero(oblique_camera: CameraModel) -> None:
    frame = render(oblique_camera, [])
    mask = frame.depth_m > 0
    points = backproject_mask(mask, frame.depth_m, frame.camera)
    assert points.n_valid == points.n_mask_pixels > 0.5 * mask.size
    np.testing.assert_allclose(points.points_base_m[:, 2], 0.0, atol=1e-5)
    # The camera looks forward, so the visible table lies ahead of the camera (x > -0.1 m).
    assert points.points_base_m[:, 0].min() > -0.1


def test_box_points_lie_on_the_box_surface(oblique_camera: CameraModel) -> None:
    box = Box("box", (0.5, 0.05), (0.12, 0.06, 0.05), yaw_rad=np.radians(25))
    frame = render(oblique_camera, [box])
    assert frame.segmentation is not None
    points = backproject_mask(frame.segmentation == 0, frame.depth_m, frame.camera).points_base_m
    c, s = np.cos(box.yaw_rad), np.sin(box.yaw_rad)
    local = (points - box.center_m) @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    half = np.array(box.size_m) / 2
    # Inside the box (up to float32 depth rounding) and on one of its faces.
    assert np.all(np.abs(local) <= half + 1e-5)
    distance_to_surface = np.min(half - np.abs(local), axis=1)
    np.testing.assert_allclose(distance_to_surface, 0.0, atol=1e-5)
    top = np.abs(local[:, 2] - half[2]) < 1e-5
    assert top.sum() > 0.3 * len(points)  # the oblique camera sees mostly the top face


def test_invalid_depth_is_dropped_and_counted(oblique_camera: CameraModel) -> None:
    frame = render(oblique_camera, [])
    depth = frame.depth_m.copy()
    mask = np.zeros(depth.shape, dtype=bool)
    mask[100:104, 100:105] = True  # 20 pixels
    depth[100, 100:105] = 0.0
    depth[101, 100:105] = np.nan
    depth[102, 100:105] = np.inf
    points = backproject_mask(mask, depth, frame.camera)
    assert (points.n_mask_pixels, points.n_valid) == (20, 5)
    assert np.all(np.isfinite(points.points_base_m))


def test_empty_mask_gives_no_points(oblique_camera: CameraModel) -> None:
    frame = render(oblique_camera, [])
    points = backproject_mask(np.zeros(frame.depth_m.shape, bool), frame.depth_m, frame.camera)
    assert (points.n_mask_pixels, points.n_valid) == (0, 0)
    assert points.points_base_m.shape == (0, 3)


def test_mask_shape_mismatch_is_rejected(oblique_camera: CameraModel) -> None:
    frame = render(oblique_camera, [])
    with pytest.raises(InvalidInputError, match="mask shape"):
        backproject_mask(np.ones((3, 3), bool), frame.depth_m, frame.camera)
