"""SimRobot behaviour: observation contents, mid-motion goal changes (accepted, clamped, refused
and stopped), and recorded contacts."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from langmp.robot import EndEffectorState, StepCallback
from langmp.sim import ObjectSpec, SceneSpec, SimRobot, check_trajectory, min_jerk
from langmp.trajectory import CartesianTrajectory


def test_observe_has_frames_pose_and_joints() -> None:
    robot = SimRobot(SceneSpec((ObjectSpec("can", "can", (0.5, 0.0)),)))
    obs = robot.observe()
    assert set(obs.frames) == {"front"}
    assert obs.end_effector.pose.shape == (5,)
    assert obs.end_effector.gripper_width_m > 0.07  # starts open
    assert obs.joint_positions_rad.shape == (7,)
    assert np.allclose(obs.end_effector.pose[:3], robot.commanded_pose()[:3], atol=1e-3)


def test_on_step_replaces_the_remaining_reference() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    start = robot.commanded_pose()
    first_goal = start + np.array([0.15, 0.0, 0.0, 0.0, 0.0])
    new_goal = start + np.array([0.0, 0.15, -0.1, 0.0, 0.0])
    replaced_at: list[int] = []

    def callback(tick: int, state: EndEffectorState) -> CartesianTrajectory | None:
        if tick == 250 and not replaced_at:
            replaced_at.append(tick)
            return min_jerk(state.pose, new_goal, 1.5)
        return None

    result = robot.execute(min_jerk(start, first_goal, 2.0), on_step=callback)
    assert result.completed and replaced_at == [250]
    assert len(result.measured_poses) == 251 + 750
    assert np.linalg.norm(result.measured_poses[-1, :3] - new_goal[:3]) < 0.003


def test_contacts_name_the_bodies_that_touched() -> None:
    robot = SimRobot(SceneSpec((ObjectSpec("can", "can", (0.55, 0.0)),)))
    robot.move_to(np.array([0.42, 0.0, 0.06, 0.0, 1.0]), 1.5)
    result = robot.move_to(np.array([0.62, 0.0, 0.06, 0.0, 1.0]), 1.5)
    pairs = {(c.body_a, c.body_b) for c in result.contacts}
    robot_hits = [c for c in result.contacts if c.body_a == "can" and c.body_b.startswith("panda_")]
    assert robot_hits, pairs
    assert all(c.max_force_n > 0 for c in robot_hits)
    assert robot.ground_truth_object_poses()["can"].position_m[0] > 0.57  # it was pushed
    robot.move_to(np.array([0.55, 0.0, 0.06, 0.0, 1.0]), 1.0)  # back off: the can settles
    quiet = robot.move_to(np.array([0.45, 0.2, 0.3, 0.0, 1.0]), 1.0)
    assert not [c for c in quiet.contacts if c.body_b.startswith("panda_") and c.body_a == "can"]


def _record_every_tick(robot: SimRobot) -> list[np.ndarray]:
    track: list[np.ndarray] = []
    robot.add_tick_listener(lambda r: track.append(r.end_effector_state().pose.copy()), 0.002)
    return track


def _replace_at(tick: int, make: Callable[[EndEffectorState], CartesianTrajectory]) -> StepCallback:
    def callback(k: int, state: EndEffectorState) -> CartesianTrajectory | None:
        return make(state) if k == tick else None

    return callback


def _off_start(state: EndEffectorState) -> CartesianTrajectory:
    """A replacement starting 5 cm beside the arm: no clamp can make that continuous."""
    start = state.pose + np.array([0.0, 0.05, 0.0, 0.0, 0.0])
    return min_jerk(start, start + np.array([0.0, 0.05, 0.0, 0.0, 0.0]), 1.0)


def test_refused_replacement_stops_smoothly_at_speed() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    envelope = robot.envelope
    start = robot.commanded_pose()
    track = _record_every_tick(robot)
    goal = start + np.array([0.3, 0.0, -0.1, 0.0, 0.0])
    result = robot.execute(min_jerk(start, goal, 1.0), on_step=_replace_at(250, _off_start))
    assert not result.completed
    assert result.aborted_reason is not None and "start offset" in result.aborted_reason
    dt = 1.0 / robot.control_rate_hz
    speed_at_abort = np.linalg.norm(result.measured_poses[250, :3] - result.measured_poses[249, :3])
    assert speed_at_abort / dt > 0.5  # refused at full speed
    assert len(result.measured_poses) > 251  # the stop is part of the run
    robot.hold(0.3)
    p = np.array(track)[:, :3]
    accel = np.linalg.norm(np.diff(p, 2, axis=0), axis=1) / dt**2
    assert accel.max() <= envelope.max_accel_m_s2  # a dead stop measured 53 m/s^2 here
    assert np.linalg.norm(robot.end_effector_state().velocity[:3]) < 1e-3
    assert robot.controller.state.velocity == pytest.approx(0.0)  # no stale feed-forward
    # It stopped along the way it was going, short of the old goal, still in the envelope.
    travelled = robot.commanded_pose()[:3] - result.measured_poses[250, :3]
    direction = (goal - start)[:3] / np.linalg.norm((goal - start)[:3])
    assert 0.01 < float(travelled @ direction) < 0.1


def test_refused_replacement_diving_to_the_table_stops_above_it() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    robot.move_to(np.array([0.5, 0.0, 0.3, 0.0, 0.0]), 1.0)
    track = _record_every_tick(robot)
    goal = np.array([0.5, 0.0, 0.012, 0.0, 0.0])
    # Straight on at 0.6 m/s would take the stop through the table: it slows along the path.
    result = robot.execute(
        min_jerk(robot.commanded_pose(), goal, 0.6), on_step=_replace_at(210, _off_start)
    )
    assert not result.completed
    robot.hold(0.3)
    p = np.array(track)[:, :3]
    accel = np.linalg.norm(np.diff(p, 2, axis=0), axis=1) * robot.control_rate_hz**2
    assert accel.max() <= robot.envelope.max_accel_m_s2
    assert p[:, 2].min() >= robot.envelope.min_height_m
    assert robot.commanded_pose()[2] > goal[2]  # stopped before the end of the old path


def test_clamp_does_not_excuse_a_replacement_that_starts_elsewhere() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    start = robot.commanded_pose()
    goal = start + np.array([0.15, 0.0, 0.0, 0.0, 0.0])
    result = robot.execute(
        min_jerk(start, goal, 1.0), on_step=_replace_at(100, _off_start), clamp=True
    )
    assert result.aborted_reason is not None and "start offset" in result.aborted_reason
    assert np.linalg.norm(robot.commanded_pose()[:3] - goal[:3]) > 0.02  # did not go on


def test_clamped_replacement_is_slowed_and_rechecked() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    start = robot.commanded_pose()
    new_goal = np.array([0.45, 0.2, 0.05, 0.0, 0.0])
    seen: list[CartesianTrajectory] = []

    def too_fast(state: EndEffectorState) -> CartesianTrajectory:
        seen.append(min_jerk(robot.commanded_pose(), new_goal, 0.2))  # peaks near 3 m/s
        return seen[-1]

    result = robot.execute(
        min_jerk(start, start + np.array([0.1, 0.0, 0.0, 0.0, 0.0]), 1.0),
        on_step=_replace_at(100, too_fast),
        clamp=True,
    )
    assert result.completed
    assert not check_trajectory(seen[0], robot.envelope).ok
    dt = 1.0 / robot.control_rate_hz
    after = result.measured_poses[101:, :3]
    assert len(after) * dt > 0.5  # stretched from 0.2 s
    speed = np.linalg.norm(np.diff(after, axis=0), axis=1) / dt
    assert speed.max() < robot.envelope.max_speed_m_s * 1.05
    assert np.linalg.norm(result.measured_poses[-1, :3] - new_goal[:3]) < 0.003


def test_hold_zeroes_the_velocity_feed_forward() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    start = robot.commanded_pose()
    full = min_jerk(start, start + np.array([0.2, 0.0, 0.0, 0.0, 0.0]), 1.0)
    n = 51  # the first half: it ends at peak speed
    half = CartesianTrajectory(
        full.times_s[:n], full.positions[:n], full.velocities[:n], full.accelerations[:n]
    )
    robot.execute(half)
    assert np.linalg.norm(robot.controller.state.velocity) > 0.1
    robot.hold(0.002)
    assert robot.controller.state.velocity == pytest.approx(0.0)
