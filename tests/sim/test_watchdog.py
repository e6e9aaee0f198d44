"""The tracking watchdog stops the real arm when it leaves its reference or a link hits
something; a wrist turned past joint 7's range is refused before it moves; an arm held off its
reference by contact can move again."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from langmp.errors import SafetyViolationError
from langmp.robot import TRACKING_POSITION_BOUND_M, AbortKind
from langmp.safety import check_trajectory
from langmp.sim import ObjectSpec, SceneSpec, SimRobot
from langmp.sim.assets.panda import JOINT_LIMITS_RAD, PANDA_TABLETOP_ENVELOPE
from langmp.sim.reference import min_jerk

PAST_JOINT_7 = np.array([0.4, 0.3, 0.2, -2.8, 0.0])
"""Yaw -2.8 rad at azimuth 0.64 rad: joint 7 would need about 4.2 rad (limit 2.90)."""


def test_wrist_past_joint_7_loses_tracking_and_the_watchdog_stops_it() -> None:
    unlimited = dataclasses.replace(PANDA_TABLETOP_ENVELOPE, yaw_from_azimuth_range_rad=None)
    robot = SimRobot(SceneSpec(objects=()), envelope=unlimited)
    result = robot.move_to(PAST_JOINT_7, 2.0)
    assert result.abort is not None and result.abort.kind is AbortKind.WATCHDOG
    assert not result.completed and "tracking lost" in (result.aborted_reason or "")
    assert TRACKING_POSITION_BOUND_M < result.abort.position_error_m < 0.04  # caught early
    # It stopped where it was, at rest, and the reference rests there too.
    assert np.linalg.norm(robot.end_effector_state().velocity[:3]) < 0.01
    assert np.allclose(robot.commanded_pose()[:3], robot.end_effector_state().pose[:3], atol=1e-3)
    assert result.measured_poses[:, 2].min() > robot.envelope.floor_m
    assert "yaw weights" in result.abort.feedback()


def test_wrist_past_joint_7_is_refused_and_clamped_inside_the_range() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    with pytest.raises(SafetyViolationError, match="wrist yaw from azimuth"):
        robot.move_to(PAST_JOINT_7, 2.0)
    result = robot.move_to(PAST_JOINT_7, 2.0, clamp=True)
    assert result.completed
    q7 = robot.controller.arm_qpos(robot.world.data)[6]
    assert JOINT_LIMITS_RAD[6, 0] + 0.1 < q7 < JOINT_LIMITS_RAD[6, 1] - 0.1
    assert np.linalg.norm(result.measured_poses[-1, :3] - PAST_JOINT_7[:3]) < 0.002


def test_a_link_touching_an_object_stops_the_arm() -> None:
    wall = ObjectSpec("wall", "box", (0.5, 0.0), size_m=(0.04, 0.3, 0.6), mass_kg=50.0)
    robot = SimRobot(SceneSpec((wall,)))
    robot.move_to(np.array([0.35, 0.0, 0.3, 0.0, 0.0]), 1.5)
    result = robot.move_to(np.array([0.6, 0.0, 0.3, 0.0, 0.0]), 2.0)
    assert result.abort is not None and result.abort.kind is AbortKind.COLLISION
    assert result.abort.bodies is not None and result.abort.bodies[1] == "wall"
    assert result.abort.bodies[0].startswith("panda_link")
    assert result.measured_poses[-1, 0] < 0.5  # stopped before it went through
    assert "hit" in result.abort.feedback() and "tick" not in result.abort.feedback()
    assert robot.move_to(np.array([0.35, 0.0, 0.3, 0.0, 0.0]), 1.5).completed


def test_free_motion_runs_to_its_end() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    result = robot.move_to(np.array([0.6, -0.3, 0.05, 1.0, 0.5]), 1.5)
    assert result.completed and result.abort is None


def test_a_hand_pressed_on_a_box_top_can_move_again() -> None:
    """The can-top case: contact holds the hand > 1 cm off its reference, within the watchdog's
    bound; the next motion, planned from the measured pose, must run."""
    box = ObjectSpec("box", "box", (0.5, 0.0), size_m=(0.05, 0.05, 0.15), mass_kg=0.5)
    robot = SimRobot(SceneSpec((box,)))
    robot.move_to(np.array([0.5, 0.0, 0.25, 0.0, 1.0]), 1.5)  # close above the box
    pressed = robot.move_to(np.array([0.5, 0.0, 0.14, 0.0, 1.0]), 1.5)
    assert pressed.completed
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
    with pytest.raises(SafetyViolationError):
        robot.execute(min_jerk(start, through_table, 1.5))
    assert np.array_equal(robot.commanded_pose(), commanded)
    result = robot.execute(trajectory)
    assert result.completed
    assert result.measured_poses[-1, 2] == pytest.approx(0.3, abs=0.002)
