"""PyBulletRobot as a Robot: protocol, envelope refusal, snapshot/restore, contacts, listeners."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from langmp.errors import UnknownNameError
from langmp.ground_truth import GroundTruthRobot
from langmp.pybullet import PyBulletRobot
from langmp.robot import Robot
from langmp.safety import EnvelopeViolationError, Limit
from langmp.sim import ObjectSpec, SceneSpec, min_jerk
from langmp.sim.reference import circle_trajectory, sample_at


def test_it_is_a_robot_and_a_ground_truth_robot() -> None:
    with PyBulletRobot(SceneSpec((ObjectSpec("can", "can", (0.5, 0.0)),))) as robot:
        assert isinstance(robot, Robot) and isinstance(robot, GroundTruthRobot)
        description = robot.description
        assert description.table_height_m == description.envelope.table_height_m == 0.0
        assert description.tool.max_opening_m == pytest.approx(0.08)
        assert 0 < description.tool.finger_below_tcp_m < 0.02
        obs = robot.observe()
        assert set(obs.frames) == {"front"} and obs.joint_positions_rad.shape == (7,)
        assert obs.end_effector.gripper_width_m > 0.075  # starts open
        assert obs.end_effector.pose[2] == pytest.approx(0.485, abs=0.005)  # home, 0.48 m up
        assert abs(obs.end_effector.yaw_rad) < 1e-3  # home is yaw 0: fingers close along y
        assert robot.ground_truth_object_poses()["can"].position_m == pytest.approx(
            [0.5, 0.0, 0.0], abs=2e-3
        )


def test_yaw_zero_closes_the_fingers_along_base_y() -> None:
    with PyBulletRobot(SceneSpec(objects=())) as robot:
        for yaw in (0.0, np.pi / 2):
            robot.move_to(np.array([0.5, 0.0, 0.2, yaw, 0.0]), 1.0)
            left, right = (
                np.array(pb.getLinkState(robot._arm, link, physicsClientId=robot._client)[4])
                for link in (9, 10)
            )
            axis = (left - right) / np.linalg.norm(left - right)
            expected = np.array([0.0, 1.0, 0.0]) if yaw == 0.0 else np.array([1.0, 0.0, 0.0])
            assert abs(axis @ expected) > 0.99, (yaw, axis)


def test_envelope_violation_is_refused_before_anything_moves() -> None:
    with PyBulletRobot(SceneSpec((ObjectSpec("box", "box", (0.5, 0.0)),))) as robot:
        start = robot.commanded_pose()
        time_before = robot.ground_truth_time_s()
        below_table = start.copy()
        below_table[2] = -0.05
        box_before = robot.ground_truth_object_poses()["box"].position_m
        with pytest.raises(EnvelopeViolationError) as refused:
            robot.execute(min_jerk(start, below_table, 2.0))
        assert {v.limit for v in refused.value.report.violations} == {Limit.HEIGHT_ABOVE_TABLE}
        assert robot.ground_truth_time_s() == time_before
        assert np.array_equal(robot.ground_truth_object_poses()["box"].position_m, box_before)
        assert np.array_equal(robot.commanded_pose(), start)


def test_tracks_the_circle_within_a_few_millimetres() -> None:
    """The honest tracking number, measured as for SimRobot (bench/pybullet_tracking.py)."""
    with PyBulletRobot(SceneSpec(objects=())) as robot:
        trajectory, _ = circle_trajectory((0.45, 0.0, 0.3), 0.08, 0.4, laps=1)
        robot.move_to(trajectory.positions[0], 1.5)
        result = robot.execute(trajectory)
        assert result.completed and result.abort is None  # the watchdog never trips
        times = trajectory.times_s[0] + np.arange(1, len(result.measured_poses) + 1) / 240.0
        error = np.linalg.norm(
            result.measured_poses[:, :3] - sample_at(trajectory, times)[:, :3], axis=1
        )
        assert error.mean() < 0.003 and error.max() < 0.005, (error.mean(), error.max())


def _pick(robot: PyBulletRobot, x: float, y: float) -> np.ndarray:
    poses = []
    for target, duration in (
        ([x, y, 0.025, 0.0, 0.0], 1.2),
        ([x, y, 0.025, 0.0, 1.0], 0.5),
        ([x, y, 0.15, 0.0, 1.0], 0.8),
    ):
        poses.append(robot.move_to(np.array(target), duration).measured_poses)
    return np.concatenate(poses)


def test_grasp_and_lift_a_box_and_restore_bit_identically() -> None:
    scene = SceneSpec(
        (ObjectSpec("box", "box", (0.5, 0.05)), ObjectSpec("can", "can", (0.6, -0.15)))
    )
    with PyBulletRobot(scene) as robot:
        robot.move_to(np.array([0.5, 0.05, 0.12, 0.0, 0.0]), 0.8)
        snap = robot.snapshot()
        first = _pick(robot, 0.5, 0.05)
        first_objects = robot.ground_truth_object_poses()
        first_time = robot.ground_truth_time_s()
        assert first_objects["box"].position_m[2] > 0.1  # lifted off the table
        assert robot.end_effector_state().gripper_width_m == pytest.approx(0.05, abs=0.01)
        robot.move_to(np.array([0.4, -0.2, 0.3, 0.5, 0.0]), 1.0)  # wander off and drop it
        robot.restore(snap)
        second = _pick(robot, 0.5, 0.05)
        assert robot.ground_truth_time_s() == first_time
        assert np.array_equal(first, second)
        for name, pose in first_objects.items():
            again = robot.ground_truth_object_poses()[name]
            assert np.array_equal(pose.position_m, again.position_m)
            assert np.array_equal(pose.quat_wxyz, again.quat_wxyz)


def test_contacts_name_the_bodies_that_touched() -> None:
    with PyBulletRobot(SceneSpec((ObjectSpec("can", "can", (0.55, 0.0)),))) as robot:
        robot.move_to(np.array([0.42, 0.0, 0.06, 0.0, 1.0]), 1.5)
        result = robot.move_to(np.array([0.62, 0.0, 0.06, 0.0, 1.0]), 1.5)
        robot_hits = [
            c for c in result.contacts if c.body_a == "can" and c.body_b.startswith("panda_")
        ]
        assert robot_hits, result.contacts
        assert all(c.max_force_n > 0 for c in robot_hits)
        assert robot.ground_truth_object_poses()["can"].position_m[0] > 0.57  # pushed
        assert ("can", "table") in {(c.entity_a, c.entity_b) for c in robot.ground_truth_contacts()}
        quiet = robot.move_to(np.array([0.45, 0.2, 0.3, 0.0, 1.0]), 1.0)
        assert not [
            c for c in quiet.contacts if c.body_a == "can" and c.body_b.startswith("panda_")
        ]


def test_listeners_are_called_at_their_rate_and_removed() -> None:
    with PyBulletRobot(SceneSpec(objects=())) as robot:
        frames: list[np.ndarray] = []
        ticks: list[float] = []
        robot.add_frame_listener(frames.append, camera="front", every_s=0.1)
        robot.add_tick_listener(lambda r: ticks.append(r.ground_truth_time_s()), 0.05)
        robot.hold(0.5)
        assert len(frames) == 5 and frames[0].shape == (240, 320, 3) and frames[0].dtype == np.uint8
        assert len(ticks) == 10 and np.allclose(np.diff(ticks), 0.05)
        robot.remove_frame_listener(frames.append)
        robot.hold(0.2)
        assert len(frames) == 5
        with pytest.raises(UnknownNameError, match="cameras: front"):
            robot.add_frame_listener(frames.append, camera="wrist", every_s=0.1)


def test_unsupported_kind_is_refused_with_the_supported_ones() -> None:
    with pytest.raises(UnknownNameError, match=r"supported kinds: .*banana"):
        PyBulletRobot(SceneSpec((ObjectSpec("toaster", "toaster", (0.5, 0.0)),)))
