"""Masks grown from points on exact synthetic RGB-D frames: depth edges, colors, seeds, bounds."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from langmp.camera import CameraModel, RGBDFrame, project_points
from langmp.errors import InvalidInputError
from langmp.perception.point_segment import (
    DepthRegionSegmenter,
    SurfaceLimits,
    chromaticity,
    normalized_yx_to_pixels,
    pixel_index,
    pixels_to_normalized_yx,
)

from .synthetic import Box, Cylinder, Shape, render

COLORS = np.array([[200, 40, 40], [40, 60, 200], [220, 200, 40]], dtype=np.uint8)
TABLE = np.array([160, 130, 100], dtype=np.uint8)


def painted(camera: CameraModel, shapes: list[Shape], colors: np.ndarray = COLORS) -> RGBDFrame:
    """A rendered frame whose RGB paints each shape its color, with shading by depth."""
    frame = render(camera, shapes)
    assert frame.segmentation is not None
    rgb = np.where(
        (frame.segmentation >= 0)[..., None], colors[frame.segmentation % len(colors)], TABLE
    )
    shade = np.clip(1.4 - 0.5 * frame.depth_m, 0.3, 1.0)[..., None]  # brightness, not color
    return replace(frame, rgb=(rgb * shade).astype(np.uint8))


def center_uv(camera: CameraModel, shape: Shape) -> np.ndarray:
    """Pixel of a point just under the shape's top center (shapes rest on the table)."""
    height = 2 * shape.center_m[2]
    near_top = shape.center_m + np.array([0.0, 0.0, 0.45 * height])
    return project_points(near_top[None, :], camera)[0][0]


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.count_nonzero(a & b) / max(np.count_nonzero(a | b), 1))


def test_normalized_points_round_trip_and_index() -> None:
    uv = np.array([[0.5, 0.5], [319.5, 239.5], [160.0, 120.0]])
    yx = pixels_to_normalized_yx(uv, 320, 240)
    np.testing.assert_allclose(yx[2], [500.0, 500.0])
    np.testing.assert_allclose(normalized_yx_to_pixels(yx, 320, 240), uv)
    corners = normalized_yx_to_pixels(np.array([[0.0, 0.0], [1000.0, 1000.0]]), 320, 240)
    np.testing.assert_array_equal(pixel_index(corners, 320, 240), [[0, 0], [239, 319]])


def test_occluded_and_touching_objects_get_their_own_masks(oblique_camera: CameraModel) -> None:
    # The camera sits at x = -0.1: the tall box occludes the block behind it; the can touches
    # the block's side at the same depth but has another color.
    tall = Box("wall", (0.42, -0.07), (0.04, 0.12, 0.2))
    block = Box("block", (0.52, 0.0), (0.08, 0.08, 0.04))
    can = Cylinder("can", (0.52, 0.07), 0.03, 0.06)
    shapes: list[Shape] = [tall, block, can]
    frame = painted(oblique_camera, shapes)
    assert frame.segmentation is not None
    uv = np.array([center_uv(oblique_camera, s) for s in shapes])
    masks = DepthRegionSegmenter().segment(frame, uv)
    for index, mask in enumerate(masks):
        assert iou(mask, frame.segmentation == index) > 0.95, shapes[index].label


def test_touching_objects_of_one_color_split_between_their_seeds(
    oblique_camera: CameraModel,
) -> None:
    left = Box("left", (0.5, 0.04), (0.06, 0.08, 0.05))
    right = Box("right", (0.5, -0.04), (0.06, 0.08, 0.05))
    frame = painted(oblique_camera, [left, right], colors=COLORS[:1])
    assert frame.segmentation is not None
    uv = np.array([center_uv(oblique_camera, s) for s in (left, right)])
    alone = DepthRegionSegmenter().segment(frame, uv[:1])[0]
    assert iou(alone, frame.segmentation >= 0) > 0.95  # one surface, one color: one region
    first, second = DepthRegionSegmenter().segment(frame, uv)
    assert not np.any(first & second)
    assert iou(first, frame.segmentation == 0) > 0.9
    assert iou(second, frame.segmentation == 1) > 0.9


def test_depth_alone_separates_an_occluded_object(oblique_camera: CameraModel) -> None:
    tall = Box("wall", (0.42, -0.07), (0.04, 0.12, 0.2))
    block = Box("block", (0.52, 0.0), (0.08, 0.08, 0.04))
    frame = render(oblique_camera, [tall, block])  # black RGB: no color to go by
    assert frame.segmentation is not None
    segmenter = DepthRegionSegmenter(limits=SurfaceLimits(color_jump=None))
    masks = segmenter.segment(frame, np.array([center_uv(oblique_camera, block)]))
    assert iou(masks[0], frame.segmentation == 1) > 0.95


def test_seed_on_an_edge_moves_on_and_seed_on_the_table_gives_nothing(
    top_camera: CameraModel,
) -> None:
    block = Box("block", (0.5, 0.0), (0.08, 0.08, 0.04))
    frame = painted(top_camera, [block])
    assert frame.segmentation is not None
    rows, cols = np.nonzero(frame.segmentation == 0)
    just_outside = np.array([[cols.max() + 1.5 + 2, rows.mean()]])  # 2 px right of the block
    table = project_points(np.array([[0.3, 0.2, 0.0]]), top_camera)[0][0]
    near, nowhere = DepthRegionSegmenter().segment(frame, np.vstack((just_outside, table)))
    assert iou(near, frame.segmentation == 0) > 0.95
    assert not nowhere.any()
    far_off = np.array([[cols.max() + 1.5 + 8, rows.mean()]])
    assert not DepthRegionSegmenter().segment(frame, far_off)[0].any()


def test_masks_stay_within_the_box_around_the_point(top_camera: CameraModel) -> None:
    slab = Box("slab", (0.5, 0.0), (0.3, 0.3, 0.02))
    frame = painted(top_camera, [slab])
    uv = np.array([center_uv(top_camera, slab)])
    small = DepthRegionSegmenter(max_object_size_m=0.05).segment(frame, uv)[0]
    reach = top_camera.intrinsics.fx_px * 0.05 / float(frame.depth_m[int(uv[0, 1]), int(uv[0, 0])])
    rows, cols = np.nonzero(small)
    assert cols.max() - cols.min() <= 2 * reach + 2
    assert rows.max() - rows.min() <= 2 * reach + 2
    assert np.count_nonzero(small) < np.count_nonzero(frame.segmentation == 0)


def test_no_depth_and_no_points_give_empty_results(top_camera: CameraModel) -> None:
    block = Box("block", (0.5, 0.0), (0.08, 0.08, 0.04))
    frame = painted(top_camera, [block])
    uv = np.array([center_uv(top_camera, block)])
    holes = replace(frame, depth_m=np.where(frame.segmentation == 0, np.nan, frame.depth_m))
    assert not DepthRegionSegmenter().segment(holes, uv)[0].any()
    assert DepthRegionSegmenter().segment(frame, np.empty((0, 2))) == []


def test_chromaticity_ignores_brightness() -> None:
    rgb = np.array([[[200, 40, 40], [100, 20, 20], [5, 1, 1]]], dtype=np.uint8)
    chroma, dark = chromaticity(rgb)
    np.testing.assert_allclose(chroma[0, 0], chroma[0, 1])
    assert dark.tolist() == [[False, False, True]]


@pytest.mark.parametrize(
    "kwargs",
    [
        {"max_object_size_m": 0.0},
        {"min_height_m": -0.01},
        {"seed_search_px": -1},
    ],
)
def test_bad_settings_are_rejected(kwargs: dict[str, float]) -> None:
    with pytest.raises(InvalidInputError):
        DepthRegionSegmenter(**kwargs)  # type: ignore[arg-type]


def test_bad_limits_are_rejected() -> None:
    with pytest.raises(InvalidInputError, match="depth_jump_m"):
        SurfaceLimits(depth_jump_m=float("nan"))
    with pytest.raises(InvalidInputError, match="color_jump"):
        SurfaceLimits(color_jump=0.0)
