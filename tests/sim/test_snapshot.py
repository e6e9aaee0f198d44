"""Restoring a snapshot and re-running the same commands gives bit-identical results."""

from __future__ import annotations

import numpy as np

from langmp.sim import ObjectSpec, SceneSpec, SimRobot


def _pick(robot: SimRobot, x: float, y: float) -> np.ndarray:
    poses = []
    for target, duration in (
        ([x, y, 0.025, 0.0, 0.0], 1.2),
        ([x, y, 0.025, 0.0, 1.0], 0.4),
        ([x, y, 0.15, 0.0, 1.0], 0.8),
    ):
        poses.append(robot.move_to(np.array(target), duration).measured_poses)
    return np.concatenate(poses)


def test_restore_and_rerun_is_bit_identical() -> None:
    scene = SceneSpec(
        objects=(ObjectSpec("box", "box", (0.5, 0.05), 0.3), ObjectSpec("can", "can", (0.6, -0.15)))
    )
    robot = SimRobot(scene)
    robot.move_to(np.array([0.5, 0.05, 0.12, 0.0, 0.0]), 0.8)
    snap = robot.snapshot()
    first = _pick(robot, 0.5, 0.05)
    first_objects = robot.ground_truth_object_poses()
    first_time = robot.world.time_s
    robot.move_to(np.array([0.4, -0.2, 0.3, 0.5, 1.0]), 1.0)  # wander off before restoring
    robot.restore(snap)
    second = _pick(robot, 0.5, 0.05)
    second_objects = robot.ground_truth_object_poses()
    assert robot.world.time_s == first_time
    assert np.array_equal(first, second)
    for name, pose in first_objects.items():
        assert np.array_equal(pose.position_m, second_objects[name].position_m)
        assert np.array_equal(pose.quat_wxyz, second_objects[name].quat_wxyz)
    assert first_objects["box"].position_m[2] > 0.1  # the run did something physical
