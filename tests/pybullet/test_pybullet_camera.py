"""The PyBullet camera in langmp.camera's conventions: ground truth projects onto its own
segmentation, depth is metric, and the perception pipeline finds every object within 2 cm."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from langmp.camera import backproject_pixels, project_points
from langmp.perception import perceive
from langmp.perception.sim_segmentation import SimSegmentationDetector
from langmp.pybullet import PyBulletRobot
from langmp.sim.builtin_scenes import get_scene


@pytest.fixture(scope="module")
def robot() -> Iterator[PyBulletRobot]:
    with PyBulletRobot(get_scene("fruits", seed=0)) as robot:
        yield robot


def test_ground_truth_projects_into_its_own_segment(robot: PyBulletRobot) -> None:
    frame = robot.render("front")
    assert frame.segmentation is not None
    assert frame.segmentation_labels == robot.scene.labels
    for index, obj in enumerate(robot.scene.objects):
        size = obj.resolved_size_m
        centre = robot.ground_truth_object_poses()[obj.name].position_m + np.array(
            [0, 0, size[2] / 2]
        )
        uv, depth = project_points(centre[None], frame.camera)
        u, v = (int(c) for c in uv[0])
        assert frame.segmentation[v, u] == index, (obj.name, uv[0])
        # the object's surface is in front of its centre, by at most its half-size
        assert 0 < depth[0] - frame.depth_m[v, u] < max(size) / 2 + 0.01, obj.name


def test_table_depth_backprojects_onto_the_table_plane(robot: PyBulletRobot) -> None:
    frame = robot.render("front")
    assert frame.segmentation is not None
    rows, cols = np.nonzero((frame.segmentation == -1) & (frame.depth_m > 0))
    picks = np.linspace(0, len(rows) - 1, 200).astype(int)
    uv = np.column_stack((cols[picks] + 0.5, rows[picks] + 0.5))
    points = backproject_pixels(uv, frame.depth_m[rows[picks], cols[picks]], frame.camera)
    on_table = points[np.abs(points[:, 1]) < 0.6]
    on_table = on_table[(on_table[:, 0] > 0.1) & (on_table[:, 0] < 0.95) & (on_table[:, 2] < 0.05)]
    assert len(on_table) > 50
    assert np.abs(on_table[:, 2]).max() < 0.004  # the table top is z = 0


def test_perception_finds_every_object_within_2_cm(robot: PyBulletRobot) -> None:
    obs = robot.observe()
    scene = perceive(obs.frames["front"], obs.end_effector, SimSegmentationDetector())
    truth = robot.ground_truth_object_poses()
    assert {o.label for o in scene.objects} == set(robot.scene.labels)
    for spec in robot.scene.objects:
        found = next(o for o in scene.objects if o.label == spec.resolved_label)
        error = np.linalg.norm(found.position_m[:2] - truth[spec.name].position_m[:2])
        assert error < 0.02, (spec.name, error)
        assert found.top_height_m == pytest.approx(spec.resolved_size_m[2], abs=0.02), spec.name
