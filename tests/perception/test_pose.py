"""Pose estimation: rectangles, yaw of rotated boxes, roundness, degenerate inputs."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.camera import CameraModel
from langmp.errors import InvalidInputError
from langmp.perception.backproject import backproject_mask
from langmp.perception.pose import (
    convex_hull_2d,
    estimate_pose,
    fit_circle,
    min_area_rectangle,
    principal_axis,
    wrap_half_turn,
)

from .synthetic import Box, Cylinder, Shape, Sphere, render


def _points(camera: CameraModel, *shapes: Shape) -> np.ndarray:
    """Visible points of all ``shapes`` together, as one object."""
    frame = render(camera, list(shapes))
    assert frame.segmentation is not None
    return backproject_mask(frame.segmentation >= 0, frame.depth_m, camera).points_base_m


def _camera_position(camera: CameraModel) -> np.ndarray:
    return camera.extrinsics.base_from_camera[:3, 3]


def _yaw_error_deg(estimate: float, truth: float, period_rad: float = np.pi) -> float:
    diff = np.mod(estimate - truth + period_rad / 2, period_rad) - period_rad / 2
    return float(np.degrees(abs(diff)))


@pytest.mark.parametrize("yaw_deg", [-89.0, -45.0, 0.0, 17.0, 60.0, 90.0, 135.0])
def test_min_area_rectangle_of_rotated_rectangle_is_exact(yaw_deg: float) -> None:
    yaw = np.radians(yaw_deg)
    corners = np.array([[0.1, 0.03], [-0.1, 0.03], [-0.1, -0.03], [0.1, -0.03]])
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    rng = np.random.default_rng(0)
    inside = rng.uniform([-0.1, -0.03], [0.1, 0.03], size=(500, 2))
    points = np.vstack((corners, inside)) @ rot.T + np.array([0.4, -0.2])
    rect = min_area_rectangle(convex_hull_2d(points))
    np.testing.assert_allclose(rect.center_m, [0.4, -0.2], atol=1e-9)
    assert rect.length_m == pytest.approx(0.2)
    assert rect.width_m == pytest.approx(0.06)
    assert -np.pi / 2 < rect.yaw_rad <= np.pi / 2
    assert _yaw_error_deg(rect.yaw_rad, yaw) < 1e-6


@pytest.mark.parametrize("yaw_deg", [-70.0, -30.0, 0.0, 15.0, 45.0, 80.0])
def test_yaw_of_rotated_box_from_rendered_depth(
    oblique_camera: CameraModel, yaw_deg: float
) -> None:
    box = Box("box", (0.5, 0.05), (0.12, 0.05, 0.04), yaw_rad=np.radians(yaw_deg))
    points = _points(oblique_camera, box)
    pose = estimate_pose(points)
    assert pose.yaw_rad is not None
    seen = estimate_pose(points, camera_position_m=_camera_position(oblique_camera))
    assert seen.yaw_rad == pose.yaw_rad, "a box seen from the side is not taken for a disk"
    assert _yaw_error_deg(pose.yaw_rad, box.yaw_rad) < 2.0
    np.testing.assert_allclose(pose.position_m, box.center_m, atol=0.005)
    assert pose.top_height_m == pytest.approx(0.04, abs=1e-4)
    np.testing.assert_allclose(pose.extent_m[:2], [0.12, 0.05], atol=0.006)


def test_cylinder_is_round_and_square_box_is_not(top_camera: CameraModel) -> None:
    can = estimate_pose(_points(top_camera, Cylinder("can", (0.5, 0.0), 0.035, 0.12)))
    assert can.yaw_rad is None
    assert can.footprint_spread < 1.2
    assert 0.7 < can.footprint_fill < 0.9
    np.testing.assert_allclose(can.position_m[:2], [0.5, 0.0], atol=0.003)
    assert can.top_height_m == pytest.approx(0.12, abs=1e-4)
    cube = estimate_pose(_points(top_camera, Box("cube", (0.5, 0.0), (0.05, 0.05, 0.05), 0.3)))
    assert cube.yaw_rad is not None
    assert cube.footprint_spread > 1.5
    assert _yaw_error_deg(cube.yaw_rad, 0.3, period_rad=np.pi / 2) < 2.0


def test_top_down_view_without_sides_still_gives_the_top(top_camera: CameraModel) -> None:
    """Seen straight from above only the top face shows: its height and footprint stay right."""
    box = Box("box", (0.5, 0.0), (0.10, 0.04, 0.06), yaw_rad=0.5)
    pose = estimate_pose(_points(top_camera, box))
    assert pose.top_height_m == pytest.approx(0.06, abs=1e-4)
    np.testing.assert_allclose(pose.position_m[:2], box.center_m[:2], atol=0.003)


def test_wrap_half_turn_range() -> None:
    angles = np.array([-np.pi, -np.pi / 2, 0.0, np.pi / 2, np.pi, 3.0, -3.0])
    wrapped = wrap_half_turn(angles)
    assert np.all(wrapped > -np.pi / 2)
    assert np.all(wrapped <= np.pi / 2)
    np.testing.assert_allclose(np.sin(wrapped - angles), 0.0, atol=1e-12)
    assert float(wrap_half_turn(-np.pi / 2)) == pytest.approx(np.pi / 2)


def test_degenerate_points_do_not_crash() -> None:
    line = np.column_stack((np.linspace(0, 0.1, 20), np.zeros(20), np.full(20, 0.02)))
    pose = estimate_pose(line)
    assert pose.extent_m[0] == pytest.approx(0.1)
    assert pose.extent_m[1] == pytest.approx(0.0)
    same = np.tile([0.3, 0.1, 0.05], (5, 1))
    assert np.allclose(estimate_pose(same).position_m, [0.3, 0.1, 0.05])
    with pytest.raises(InvalidInputError, match="at least"):
        estimate_pose(np.zeros((2, 3)))
    with pytest.raises(InvalidInputError, match="NaN"):
        estimate_pose(np.full((5, 3), np.nan))


def test_bottom_snaps_to_the_table_when_its_lowest_strip_is_hidden(
    oblique_camera: CameraModel,
) -> None:
    box = Box("box", (0.5, 0.0), (0.08, 0.08, 0.06))
    points = _points(oblique_camera, box)
    upper = points[points[:, 2] > 0.012]  # the side's lowest 12 mm hidden behind a neighbor
    snapped = estimate_pose(upper, table_height_m=0.0)
    assert snapped.bottom_height_m == 0.0
    assert snapped.position_m[2] == pytest.approx(0.03, abs=1e-3)
    unsnapped = estimate_pose(upper)
    assert unsnapped.bottom_height_m > 0.012
    lifted = estimate_pose(points + np.array([0.0, 0.0, 0.05]), table_height_m=0.0)
    assert lifted.bottom_height_m == pytest.approx(0.05, abs=6e-3)  # held in the air: no snap


def test_principal_axis_of_a_rotated_rectangle_is_exact() -> None:
    yaw = np.radians(25.0)
    corners = np.array([[0.1, 0.03], [-0.1, 0.03], [-0.1, -0.03], [0.1, -0.03]])[::-1]
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    hull = convex_hull_2d(corners @ rot.T + np.array([0.5, 0.2]))
    axis, ratio = principal_axis(hull)
    assert axis == pytest.approx(yaw, abs=1e-9)
    assert ratio == pytest.approx((0.2 / 0.06) ** 2)
    assert principal_axis(hull[:2])[1] == np.inf


@pytest.mark.parametrize("yaw_deg", [60.0, 90.0, 130.0, 180.0, -60.0, -120.0])
def test_mug_yaw_follows_its_handle(oblique_camera: CameraModel, yaw_deg: float) -> None:
    """A round body with a handle: the smallest rectangle sits ~30-45 deg off, the rule does not.

    The camera looks along +x, so yaws near 0 would hide the handle behind the body.
    """
    yaw = np.radians(yaw_deg)
    direction = np.array([np.cos(yaw), np.sin(yaw)])
    body_xy = np.array([0.5, 0.0])
    handle_xy = body_xy + 0.055 * direction
    body = Cylinder("mug", (0.5, 0.0), 0.04, 0.09)
    handle = Box("mug", (float(handle_xy[0]), float(handle_xy[1])), (0.03, 0.012, 0.055), yaw,
                 base_z_m=0.02)  # fmt: skip
    points = _points(oblique_camera, body, handle)
    rectangle = min_area_rectangle(convex_hull_2d(points[:, :2]))
    assert _yaw_error_deg(rectangle.yaw_rad, yaw) > 15.0  # the case the rule is for
    pose = estimate_pose(points, camera_position_m=_camera_position(oblique_camera))
    assert pose.yaw_rad is not None
    assert _yaw_error_deg(pose.yaw_rad, yaw) < 3.0
    assert pose.extent_m[0] == pytest.approx(0.11, abs=0.008)
    assert pose.extent_m[1] == pytest.approx(0.08, abs=0.006)


@pytest.mark.parametrize("xy", [(0.5, 0.1), (0.35, -0.15), (0.7, 0.0)])
def test_a_ball_seen_from_the_side_is_round_and_centered(
    oblique_camera: CameraModel, xy: tuple[float, float]
) -> None:
    ball = Sphere("ball", xy, 0.04)
    points = _points(oblique_camera, ball)
    camera_m = _camera_position(oblique_camera)
    pose = estimate_pose(points, table_height_m=0.0, camera_position_m=camera_m)
    assert pose.yaw_rad is None
    np.testing.assert_allclose(pose.position_m, ball.center_m, atol=0.002)
    np.testing.assert_allclose(pose.extent_m, [0.08, 0.08, 0.08], atol=0.004)
    # Without knowing where the camera is, the middle of the visible half lies toward it.
    blind = estimate_pose(points, table_height_m=0.0)
    toward_camera = camera_m[:2] - ball.center_m[:2]
    toward_camera /= np.linalg.norm(toward_camera)
    assert (blind.position_m[:2] - ball.center_m[:2]) @ toward_camera > 0.005


def test_a_ball_lifted_off_the_table_keeps_its_height(oblique_camera: CameraModel) -> None:
    ball = Sphere("ball", (0.5, 0.0), 0.04, base_z_m=0.1)
    pose = estimate_pose(
        _points(oblique_camera, ball),
        table_height_m=0.0,
        camera_position_m=_camera_position(oblique_camera),
    )
    assert pose.bottom_height_m > 0.1
    np.testing.assert_allclose(pose.position_m[:2], ball.center_m[:2], atol=0.002)


def test_fit_circle_on_a_third_of_a_circle() -> None:
    rng = np.random.default_rng(0)
    angles = rng.uniform(0.0, 2 * np.pi / 3, 200)
    points = np.column_stack((np.cos(angles), np.sin(angles))) * 0.05 + np.array([0.4, -0.1])
    center, radius = fit_circle(points + rng.normal(0.0, 2e-4, points.shape))
    np.testing.assert_allclose(center, [0.4, -0.1], atol=1e-3)
    assert radius == pytest.approx(0.05, abs=1e-3)
    line = np.column_stack((np.linspace(0, 0.1, 10), np.zeros(10)))
    center, radius = fit_circle(line)
    assert not np.all(np.isfinite(center)) or radius > 1.0


@pytest.mark.parametrize("yaw_deg", [30.0, -50.0, 75.0])
def test_spoon_yaw_follows_its_length(top_camera: CameraModel, yaw_deg: float) -> None:
    """A thin handle with a wide bowl at one end: the smallest rectangle tilts, the axis not."""
    yaw = np.radians(yaw_deg)
    bowl_xy = np.array([0.5, 0.0]) + 0.06 * np.array([np.cos(yaw), np.sin(yaw)])
    handle = Box("spoon", (0.5, 0.0), (0.1, 0.01, 0.012), yaw)
    bowl = Cylinder("spoon", (float(bowl_xy[0]), float(bowl_xy[1])), 0.02, 0.012)
    points = _points(top_camera, handle, bowl)
    assert _yaw_error_deg(min_area_rectangle(convex_hull_2d(points[:, :2])).yaw_rad, yaw) > 3.0
    pose = estimate_pose(points)
    assert pose.yaw_rad is not None
    assert _yaw_error_deg(pose.yaw_rad, yaw) < 1.0
