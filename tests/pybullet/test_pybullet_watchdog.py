"""The PyBullet Panda follows the robot contract's watchdog, abort and held-arm rules: a wrist
past joint 7 or the hand on the table stops it smoothly where it is, a refused replacement
stops it inside the envelope, and a hand held off its reference by a box top can move again."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from langmp.errors import SafetyViolationError
from langmp.pybullet import PyBulletRobot
from langmp.pybullet.panda import PYBULLET_PANDA_ENVELOPE
from langmp.robot import (
    TRACKING_POSITION_BOUND_M,
    TRACKING_YAW_BOUND_RAD,
    AbortKind,
    EndEffectorState,
    ExecutionResult,
)
from langmp.safety import check_trajectory
from langmp.sim import ObjectSpec, SceneSpec
from langmp.sim.reference import min_jerk
from langmp.trajectory import CartesianTrajectory

PAST_JOINT_7 = np.array([0.4, 0.3, 0.2, -2.8, 0.0])
"""Yaw -2.8 rad at azimuth 0.64 rad: joint 7 would need about 4.2 rad (limit 2.97)."""

NO_WRIST_RANGE = dataclasses.replace(PYBULLET_PANDA_ENVELOPE, yaw_from_azimuth_range_rad=None)


def _at_abort(robot: PyBulletRobot, result: ExecutionResult, start_s: float) -> np.ndarray:
    """The measured pose at the abort tick."""
    assert result.abort is not None
    return result.measured_poses[round((result.abort.time_s - start_s) * robot.control_rate_hz) - 1]


def _at_rest_on_its_reference(robot: PyBulletRobot) -> None:
    state = robot.end_effector_state()
    assert np.linalg.norm(state.velocity[:3]) < 0.01
    assert np.allclose(robot.commanded_pose()[:4], state.pose[:4], atol=1e-3)


def test_wrist_past_joint_7_loses_tracking_and_the_watchdog_stops_it_where_it_is() -> None:
    with PyBulletRobot(SceneSpec(objects=()), envelope=NO_WRIST_RANGE) as robot:
        start_s = robot.ground_truth_time_s()
        result = robot.move_to(PAST_JOINT_7, 2.0)
        abort = result.abort
        assert abort is not None and abort.kind is AbortKind.WATCHDOG
        assert "tracking lost" in (result.aborted_reason or "")
        # Joint 7 stops at its limit, the IK swings the other joints: the yaw is lost first.
        assert TRACKING_YAW_BOUND_RAD < abort.yaw_error_rad < 0.25  # caught early
        assert abort.position_error_m < TRACKING_POSITION_BOUND_M
        _at_rest_on_its_reference(robot)
        stopped = _at_abort(robot, result, start_s)
        final = robot.end_effector_state().pose
        # Stopping from about 0.3 m/s at half the envelope's 12 m/s^2 takes about 2 cm.
        assert np.linalg.norm(final[:3] - stopped[:3]) < 0.04
        assert abs(final[3] - stopped[3]) < 0.1
        assert robot.move_to(np.array([0.4, 0.0, 0.3, 0.0, 0.0]), 2.0).completed


def test_the_envelope_refuses_the_wrist_past_joint_7_and_passes_its_range() -> None:
    with PyBulletRobot(SceneSpec(objects=())) as robot:
        with pytest.raises(SafetyViolationError, match="wrist yaw from azimuth"):
            robot.move_to(PAST_JOINT_7, 2.0)
        low, high = robot.envelope.yaw_from_azimuth_range_rad or (0.0, 0.0)
        for yaw in (high - 0.05, low + 0.05):
            # Not move_to: it would turn the shorter way round, past joint 7.
            start = robot.commanded_pose()
            result = robot.execute(min_jerk(start, np.array([0.5, 0.0, 0.35, yaw, 0.0]), 4.0))
            assert result.completed, (yaw, result.aborted_reason)
            assert robot.end_effector_state().yaw_rad == pytest.approx(yaw, abs=0.01)


def test_the_hand_driven_onto_the_table_stops_with_a_collision() -> None:
    """Over the table's back edge, the fingers hang past it and the hand comes down on it."""
    loose = dataclasses.replace(NO_WRIST_RANGE, x_range_m=(-0.5, 0.85), min_height_m=-0.1)
    with PyBulletRobot(SceneSpec(objects=()), envelope=loose) as robot:
        robot.move_to(np.array([0.0, 0.35, 0.3, np.pi / 2, 0.0]), 2.0)
        above_edge = np.array([-0.26, 0.3, 0.15, np.pi / 2, 0.0])
        assert robot.move_to(above_edge, 2.0).completed
        result = robot.move_to(np.array([-0.26, 0.3, -0.06, np.pi / 2, 0.0]), 2.0)
        abort = result.abort
        assert abort is not None and abort.kind is AbortKind.COLLISION, result.aborted_reason
        assert abort.bodies == ("panda_hand", "table")
        assert abort.position_error_m < 0.005  # the contact, not the tracking, stopped it
        assert "hit" in abort.feedback()
        assert result.measured_poses[:, 2].min() > -0.045  # the hand bottom is 0.039 m up
        _at_rest_on_its_reference(robot)
        # The hand still rests on the table: backing away from it is allowed, touching it anew
        # is not.
        assert robot.move_to(above_edge, 2.0).completed
        again = robot.move_to(np.array([-0.26, 0.3, -0.06, np.pi / 2, 0.0]), 2.0)
        assert again.abort is not None and again.abort.bodies == ("panda_hand", "table")


def test_a_refused_replacement_stops_inside_the_envelope() -> None:
    with PyBulletRobot(SceneSpec(objects=())) as robot:
        start = robot.commanded_pose()
        goal = np.array([0.5, 0.0, 0.2, 0.0, 0.0])

        def dive(k: int, state: EndEffectorState) -> CartesianTrajectory | None:
            if k != 120:
                return None
            here = robot.commanded_pose()
            return min_jerk(here, np.array([*here[:2], -0.05, *here[3:]]), 1.0)

        result = robot.execute(min_jerk(start, goal, 2.0), on_step=dive)
        assert result.abort is not None and result.abort.kind is AbortKind.REPLACEMENT_REFUSED
        assert "height above table" in (result.aborted_reason or "")
        assert result.measured_poses[:, 2].min() > robot.envelope.floor_m
        assert len(result.measured_poses) < 2.0 * robot.control_rate_hz
        assert np.linalg.norm(robot.end_effector_state().velocity[:3]) < 0.01


def test_a_hand_pressed_on_a_box_top_can_move_again() -> None:
    """Contact holds the hand > 1 cm off its reference, within the watchdog's bound; the next
    motion, planned from the measured pose, must run."""
    box = ObjectSpec("box", "box", (0.5, 0.0), size_m=(0.1, 0.1, 0.15), mass_kg=2.0)
    with PyBulletRobot(SceneSpec((box,))) as robot:
        robot.move_to(np.array([0.5, 0.0, 0.25, 0.0, 1.0]), 1.5)  # close above the box
        pressed = robot.move_to(np.array([0.5, 0.0, 0.143, 0.0, 1.0]), 1.5)
        assert pressed.completed, pressed.aborted_reason
        state = robot.end_effector_state()
        commanded = robot.commanded_pose()
        held_off = float(np.linalg.norm(state.pose[:3] - commanded[:3]))
        assert 0.01 < held_off < TRACKING_POSITION_BOUND_M
        start = state.pose.copy()
        start[4] = state.gripper_command
        lift = start.copy()
        lift[2] = 0.3
        trajectory = min_jerk(start, lift, 1.5)
        # From the commanded pose this start is too far: without settling it would be refused.
        assert not check_trajectory(trajectory, robot.envelope, commanded).ok
        # A refused motion from there changes nothing: the arm stays pressed, its reference too.
        through_table = lift.copy()
        through_table[2] = -0.05
        time_before = robot.ground_truth_time_s()
        with pytest.raises(SafetyViolationError):
            robot.execute(min_jerk(start, through_table, 1.5))
        assert np.array_equal(robot.commanded_pose(), commanded)
        assert robot.ground_truth_time_s() == time_before
        result = robot.execute(trajectory)
        assert result.completed, result.aborted_reason
        assert result.measured_poses[-1, 2] == pytest.approx(0.3, abs=0.002)
