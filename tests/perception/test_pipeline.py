"""The pipeline on exact synthetic frames: occlusion, duplicates, held object, odd inputs."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from langmp.camera import CameraModel, RGBDFrame
from langmp.errors import UnknownObjectError
from langmp.perception import (
    Detection,
    PerceptionConfig,
    SimSegmentationDetector,
    describe_scene,
    perceive,
    perceive_frame,
)
from langmp.robot import EndEffectorState

from .synthetic import Box, Cylinder, render


class _ShuffledDetector:
    """Sim segmentation whose detections come back in reversed order (a different detector)."""

    def detect(self, frame: RGBDFrame) -> list[Detection]:
        return SimSegmentationDetector().detect(frame)[::-1]


def test_partly_occluded_object_is_found_with_a_sensible_center(
    oblique_camera: CameraModel, open_gripper: EndEffectorState
) -> None:
    # A tall box between the camera (at x = -0.1) and a low block hides the block's right half.
    tall = Box("wall", (0.42, -0.06), (0.04, 0.12, 0.25))
    block = Box("block", (0.52, 0.0), (0.08, 0.08, 0.04))
    frame = render(oblique_camera, [tall, block])
    alone = render(oblique_camera, [block])
    assert frame.segmentation is not None and alone.segmentation is not None
    visible = int(np.count_nonzero(frame.segmentation == 1))
    assert 0 < visible < 0.8 * np.count_nonzero(alone.segmentation == 0)
    scene = perceive(frame, open_gripper)
    found = scene.get("block")
    # The center of what is visible: inside the true footprint, shifted toward the visible
    # (left, +y) half by at most a quarter of the block's width, and right along x.
    offset = found.position_m[:2] - block.center_m[:2]
    assert abs(offset[0]) < 0.005
    assert 0.0 < offset[1] <= 0.025
    assert found.top_height_m == pytest.approx(0.04, abs=1e-3)


def test_duplicate_labels_are_numbered_left_to_right(
    oblique_camera: CameraModel, open_gripper: EndEffectorState
) -> None:
    ys = (-0.15, 0.12, 0.0)
    shapes = [Cylinder("can", (0.5, y), 0.03, 0.1) for y in ys] + [
        Box("box", (0.65, 0.0), (0.1, 0.05, 0.04), 0.4)
    ]
    scene = perceive(render(oblique_camera, shapes), open_gripper)
    assert scene.names == ("box", "can 1", "can 2", "can 3")
    lateral = [scene.get(f"can {i}").position_m[1] for i in (1, 2, 3)]
    np.testing.assert_allclose(lateral, [0.12, 0.0, -0.15], atol=0.005)
    with pytest.raises(UnknownObjectError, match="ambiguous"):
        scene.get("can")
    assert scene.get("box").label == "box"
    lines = describe_scene(scene).splitlines()
    can_3 = next(line for line in lines if line.startswith("- can 3: there is a can located at"))
    y_text = can_3.split(", y ")[1].split(",")[0]
    assert float(y_text) == pytest.approx(-0.15, abs=0.005)


def test_description_is_deterministic(
    oblique_camera: CameraModel, open_gripper: EndEffectorState
) -> None:
    shapes = [
        Cylinder("can", (0.45, -0.1), 0.03, 0.1),
        Cylinder("can", (0.55, 0.1), 0.03, 0.1),
        Box("sponge", (0.6, -0.05), (0.09, 0.06, 0.03), np.radians(-35)),
    ]
    frame = render(oblique_camera, shapes)
    first = describe_scene(perceive(frame, open_gripper))
    again = describe_scene(perceive(render(oblique_camera, shapes), open_gripper))
    reordered = describe_scene(perceive(frame, open_gripper, detector=_ShuffledDetector()))
    assert first == again == reordered
    assert "x forward, y left, z up" in first
    assert "- sponge: there is a sponge located at" in first
    assert "oriented with yaw -35.0 deg" in first
    assert "round, with no defined yaw" in first
    assert "open (commanded closure 0.00, measured closure 0.00" in first
    assert "holding nothing" in first
    lines = first.splitlines()
    assert [line.split(":")[0] for line in lines if line.startswith("- ")] == [
        "- can 1",
        "- can 2",
        "- sponge",
    ]


def test_held_object_is_inferred_from_a_closed_gripper_at_the_object(
    oblique_camera: CameraModel,
) -> None:
    block = Box("block", (0.5, 0.1), (0.05, 0.05, 0.05))
    other = Box("other", (0.5, -0.1), (0.05, 0.05, 0.05))
    frame = render(oblique_camera, [block, other])

    def gripper(x: float, y: float, z: float, command: float, width_m: float) -> EndEffectorState:
        measured = 1.0 - width_m / 0.08  # fingers stopped on the object measure part-closed
        pose = np.array([x, y, z, 0.0, measured])
        return EndEffectorState(pose, np.zeros(5), width_m, command)

    assert perceive(frame, gripper(0.5, 0.1, 0.03, 1.0, 0.05)).held_object == "block"
    assert perceive(frame, gripper(0.5, 0.1, 0.03, 0.0, 0.08)).held_object is None  # open
    assert perceive(frame, gripper(0.5, 0.1, 0.03, 1.0, 0.0)).held_object is None  # on air
    assert perceive(frame, gripper(0.5, 0.1, 0.3, 1.0, 0.05)).held_object is None  # far above
    scene = perceive(frame, gripper(0.5, -0.1, 0.03, 1.0, 0.05))
    assert scene.held_object == "other"
    assert "closed (commanded closure 1.00, measured closure 0.38" in describe_scene(scene)
    assert "holding the other" in describe_scene(scene)


def test_object_outside_the_frame_is_reported_not_visible(
    oblique_camera: CameraModel, open_gripper: EndEffectorState
) -> None:
    shapes = [Box("block", (0.5, 0.0), (0.05, 0.05, 0.05)), Box("far", (0.5, 5.0), (0.05,) * 3)]
    result = perceive_frame(render(oblique_camera, shapes), open_gripper)
    assert result.scene.names == ("block",)
    assert [(m.label, m.reason) for m in result.missed] == [("far", "not visible (empty mask)")]


def test_nan_and_zero_depth_give_clear_misses(
    oblique_camera: CameraModel, open_gripper: EndEffectorState
) -> None:
    shapes = [Box("block", (0.5, 0.1), (0.05,) * 3), Box("cube", (0.5, -0.1), (0.05,) * 3)]
    frame = render(oblique_camera, shapes)
    assert frame.segmentation is not None
    depth = frame.depth_m.copy()
    depth[frame.segmentation == 0] = np.nan
    depth[frame.segmentation == 1] = 0.0
    result = perceive_frame(replace(frame, depth_m=depth), open_gripper)
    assert result.scene.objects == ()
    reasons = {m.label: m.reason for m in result.missed}
    assert set(reasons) == {"block", "cube"}
    assert all(reason.startswith("only 0 of ") for reason in reasons.values())
    assert "Objects: none detected." in describe_scene(result.scene)


def test_partly_invalid_depth_keeps_the_object(
    oblique_camera: CameraModel, open_gripper: EndEffectorState
) -> None:
    block = Box("block", (0.5, 0.0), (0.06, 0.06, 0.05))
    frame = render(oblique_camera, [block])
    rng = np.random.default_rng(3)
    depth = frame.depth_m.copy()
    holes = rng.random(depth.shape) < 0.3
    depth[holes] = np.where(rng.random(int(holes.sum())) < 0.5, 0.0, np.nan)
    found = perceive(replace(frame, depth_m=depth), open_gripper).get("block")
    np.testing.assert_allclose(found.position_m, block.center_m, atol=0.004)


def test_min_points_threshold(oblique_camera: CameraModel, open_gripper: EndEffectorState) -> None:
    frame = render(oblique_camera, [Box("pea", (0.5, 0.0), (0.01, 0.01, 0.01))])
    assert frame.segmentation is not None
    n = int(np.count_nonzero(frame.segmentation == 0))
    assert perceive(frame, open_gripper, config=PerceptionConfig(min_points=n)).names == ("pea",)
    strict = perceive_frame(frame, open_gripper, config=PerceptionConfig(min_points=n + 1))
    assert strict.scene.objects == ()
    assert strict.missed[0].reason == f"only {n} of {n} mask pixels have valid depth (need {n + 1})"
