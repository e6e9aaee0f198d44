"""The safety envelope refuses a trajectory through the table, a jump, or a pose the arm cannot
reach, with a report, or clamps it."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from langmp.errors import SafetyViolationError
from langmp.safety import (
    SafetyEnvelope,
    check_trajectory,
    clamp_trajectory,
    clip_to_workspace,
    wrist_centers,
    wrist_reach_m,
)
from langmp.sim import SceneSpec, SimRobot
from langmp.sim.assets.panda import (
    JOINT_LIMITS_RAD,
    MAX_WRIST_DISTANCE_M,
    PANDA_ARM_REACH,
    PANDA_TABLETOP_ENVELOPE,
)
from langmp.sim.controller import _ik_model
from langmp.sim.reference import min_jerk
from langmp.sim.scene_spec import PlacementRegion
from langmp.trajectory import CartesianTrajectory


def _through_table(start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    goal = start.copy()
    goal[2] = -0.05
    return start, goal


def test_check_reports_where_and_by_how_much() -> None:
    start = np.array([0.5, 0.0, 0.2, 0.0, 0.0])
    trajectory = min_jerk(*_through_table(start), duration_s=2.0)
    report = check_trajectory(trajectory, PANDA_TABLETOP_ENVELOPE)
    assert not report.ok
    worst = report.worst()["height above table (m)"]
    assert worst.sample_index == trajectory.n_samples - 1
    assert worst.excess == pytest.approx(0.06, abs=1e-9)  # -0.05 vs 0.01
    first = min(v.sample_index for v in report.violations)
    assert trajectory.positions[first, 2] < 0.01 <= trajectory.positions[first - 1, 2]
    assert "height above table" in report.summary()


def test_robot_refuses_before_moving() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    start = robot.commanded_pose()
    before = robot.snapshot()
    with pytest.raises(SafetyViolationError) as info:
        robot.execute(min_jerk(*_through_table(start), duration_s=2.0))
    assert "height above table" in str(info.value)
    assert info.value.report.worst()["height above table (m)"].excess > 0.05  # type: ignore[attr-defined]
    assert robot.world.time_s == before.world.physics[0]  # nothing moved, no time passed


def test_clamp_keeps_above_table_and_slows_down() -> None:
    start = np.array([0.5, 0.0, 0.2, 0.0, 0.0])
    fast = min_jerk(start, np.array([0.5, 0.3, 0.0, 0.0, 0.0]), duration_s=0.2)
    clamped, report = clamp_trajectory(fast, PANDA_TABLETOP_ENVELOPE)
    limits = set(report.worst())
    assert {"height above table (m)", "speed (m/s)"} <= limits
    assert check_trajectory(clamped, PANDA_TABLETOP_ENVELOPE).ok
    assert clamped.positions[:, 2].min() >= 0.01
    assert clamped.duration_s > fast.duration_s


def test_start_jump_refused() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    far = robot.commanded_pose() + np.array([0.1, 0.0, 0.0, 0.0, 0.0])
    trajectory = min_jerk(far, far + np.array([0.0, 0.05, 0.0, 0.0, 0.0]), 1.0)
    with pytest.raises(SafetyViolationError, match="start offset"):
        robot.execute(trajectory)


def _jump(dt_s: float = 0.01) -> CartesianTrajectory:
    """30 cm in one 10 ms step, with velocities and accelerations claiming it stands still."""
    t = dt_s * np.arange(20)
    p = np.tile([0.4, 0.0, 0.3, 0.0, 0.0], (20, 1))
    p[10:, 0] += 0.3
    return CartesianTrajectory(t, p, np.zeros_like(p), np.zeros_like(p))


def test_speed_is_checked_on_the_positions_not_only_the_given_velocities() -> None:
    report = check_trajectory(_jump(), PANDA_TABLETOP_ENVELOPE)
    worst = report.worst()
    assert "speed (m/s)" not in worst  # the given velocities are all zero...
    assert worst["speed between samples (m/s)"].value == pytest.approx(30.0)  # ...the motion isn't
    assert worst["speed between samples (m/s)"].sample_index == 9
    assert worst["velocity mismatch with positions (m/s)"].value == pytest.approx(30.0)
    assert "acceleration between samples (m/s^2)" in worst
    robot = SimRobot(SceneSpec(objects=()))
    jump = _jump()
    shifted = CartesianTrajectory(
        jump.times_s,
        jump.positions + (robot.commanded_pose() - jump.positions[0]),
        jump.velocities,
        jump.accelerations,
    )
    with pytest.raises(SafetyViolationError, match="speed between samples"):
        robot.execute(shifted)


def test_velocities_that_do_not_belong_to_the_positions_are_refused() -> None:
    start, goal = np.array([0.4, 0.0, 0.3, 0.0, 0.0]), np.array([0.6, 0.1, 0.2, 0.5, 0.0])
    good = min_jerk(start, goal, 1.5)
    assert check_trajectory(good, PANDA_TABLETOP_ENVELOPE).ok  # exact derivatives: no false refusal
    still = CartesianTrajectory(
        good.times_s, good.positions, np.zeros_like(good.velocities), good.accelerations
    )
    worst = check_trajectory(still, PANDA_TABLETOP_ENVELOPE).worst()
    assert set(worst) == {
        "velocity mismatch with positions (m/s)",
        "yaw rate mismatch with positions (rad/s)",
    }
    peak_speed = float(np.linalg.norm(good.velocities[:, :3], axis=1).max())
    assert worst["velocity mismatch with positions (m/s)"].value == pytest.approx(
        peak_speed, rel=0.01
    )
    assert worst["velocity mismatch with positions (m/s)"].bound == pytest.approx(12.0 * 0.01 / 2)


def test_clamp_slows_a_jump_until_the_positions_fit() -> None:
    clamped, report = clamp_trajectory(_jump(), PANDA_TABLETOP_ENVELOPE)
    assert not report.ok
    assert check_trajectory(clamped, PANDA_TABLETOP_ENVELOPE).ok
    assert clamped.duration_s > 0.3  # at most 1 m/s over the 30 cm
    assert np.array_equal(clamped.positions, _jump().positions)


def test_high_far_poses_are_refused_by_the_wrist_reach() -> None:
    envelope = PANDA_TABLETOP_ENVELOPE
    high_far = np.array([0.6, 0.0, 0.7, 0.0, 0.0])
    assert np.hypot(*high_far[:2]) < envelope.max_reach_m  # the old xy reach let it through
    assert envelope.x_range_m[0] <= high_far[0] <= envelope.x_range_m[1]
    assert high_far[2] <= envelope.z_max_m
    home = np.array([0.307, 0.0, 0.487, 0.0, 0.0])
    report = check_trajectory(min_jerk(home, high_far, 2.0), envelope)
    assert set(report.worst()) == {"wrist reach from shoulder (m)"}
    # The limit is real: without it the controller cannot put the TCP there.
    loose = SafetyEnvelope()  # no arm reach: the box and the xy reach alone
    robot = SimRobot(SceneSpec(objects=()), envelope=loose)
    robot.move_to(high_far, 2.0)
    robot.hold(0.3)
    assert np.linalg.norm(robot.end_effector_state().pose[:3] - high_far[:3]) > 0.02
    # Clipped onto the reach limit, it is tracked.
    clipped = clip_to_workspace(high_far, envelope)[0]
    assert wrist_reach_m(clipped[None], PANDA_ARM_REACH)[0] == pytest.approx(
        PANDA_ARM_REACH.max_wrist_reach_m
    )
    robot = SimRobot(SceneSpec(objects=()))
    robot.move_to(clipped, 2.0)
    robot.hold(0.3)
    assert np.linalg.norm(robot.end_effector_state().pose[:3] - clipped[:3]) < 0.002


def test_above_every_placement_the_wrist_reach_passes() -> None:
    """Objects stand in the placement region; the arm must reach 35 cm above any of them."""
    envelope, region = PANDA_TABLETOP_ENVELOPE, PlacementRegion()
    x, y, z = np.meshgrid(
        np.linspace(*region.x_range_m, 12), np.linspace(*region.y_range_m, 12), [0.01, 0.2, 0.35]
    )
    poses = np.column_stack([x.ravel(), y.ravel(), z.ravel(), np.zeros((x.size, 2))])
    inside = np.array([region.contains(p[:2]) for p in poses])
    assert inside.sum() > 200
    assert wrist_reach_m(poses[inside], PANDA_ARM_REACH).max() <= PANDA_ARM_REACH.max_wrist_reach_m
    assert clip_to_workspace(poses[inside], envelope) == pytest.approx(poses[inside])


def test_wrist_model_matches_the_arm() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    model, data = robot.world.model, robot.world.data
    poses = ([0.6, 0.0, 0.3, 0.0, 0.0], [0.5, 0.3, 0.05, 1.0, 0.0], [0.4, -0.3, 0.4, -1.5, 0.0])
    for pose in poses:
        robot.move_to(np.array(pose), 2.5)
        robot.hold(0.2)
        tcp = robot.end_effector_state().pose
        shoulder = data.xpos[model.body("panda_link2").id]
        assert shoulder == pytest.approx([0.0, 0.0, 0.333])
        wrist = data.xpos[model.body("panda_link5").id]
        assert np.linalg.norm(wrist_centers(tcp[None], PANDA_ARM_REACH)[0] - wrist) < 0.02, pose
        # The model takes the wrist offset towards the shoulder: never farther than the arm's.
        actual = float(np.linalg.norm(wrist - shoulder))
        assert actual - 0.005 < wrist_reach_m(tcp[None], PANDA_ARM_REACH)[0] <= actual + 1e-4, pose


def test_full_stretch_of_the_chain() -> None:
    """``MAX_WRIST_DISTANCE_M`` is the chain's: the reach limit stays below it."""
    model = _ik_model()
    data = mujoco.MjData(model)
    longest = 0.0
    for q4 in np.linspace(JOINT_LIMITS_RAD[3, 0], JOINT_LIMITS_RAD[3, 1], 2000):
        data.qpos[:] = 0.0
        data.qpos[3] = q4
        mujoco.mj_kinematics(model, data)
        wrist = data.xpos[model.body("panda_link5").id] - data.xpos[model.body("panda_link2").id]
        longest = max(longest, float(np.linalg.norm(wrist)))
    assert longest == pytest.approx(MAX_WRIST_DISTANCE_M, abs=2e-4)
    assert PANDA_ARM_REACH.max_wrist_reach_m < longest - 0.015
