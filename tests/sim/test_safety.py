"""The safety envelope refuses a trajectory through the table, a jump, or a pose the arm cannot
reach, with a report, or clamps it."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from langmp.dmp import CartesianDMP, DMPParameters, cartesian_rollout
from langmp.errors import SafetyViolationError
from langmp.safety import (
    Limit,
    SafetyEnvelope,
    check_trajectory,
    clamp_trajectory,
    clip_to_workspace,
    hermite_critical_poses,
    wrist_centers,
    wrist_reach_m,
    yaw_from_azimuth_rad,
)
from langmp.sim import SceneSpec, SimRobot
from langmp.sim.assets.panda import (
    JOINT_LIMITS_RAD,
    MAX_WRIST_DISTANCE_M,
    PANDA_ARM_REACH,
    PANDA_TABLETOP_ENVELOPE,
    PANDA_WRIST_YAW_RANGE_RAD,
)
from langmp.sim.controller import _ik_model
from langmp.sim.reference import min_jerk, sample_at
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
    worst = report.worst()[Limit.HEIGHT_ABOVE_TABLE]
    assert worst.sample_index == trajectory.n_samples - 1
    assert worst.excess == pytest.approx(0.06, abs=1e-9)  # -0.05 vs 0.01
    first = min(v.sample_index for v in report.violations if not v.between)
    assert trajectory.positions[first, 2] < 0.01 <= trajectory.positions[first - 1, 2]
    assert "height above table" in report.summary()


def test_robot_refuses_before_moving() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    start = robot.commanded_pose()
    before = robot.snapshot()
    with pytest.raises(SafetyViolationError) as info:
        robot.execute(min_jerk(*_through_table(start), duration_s=2.0))
    assert "height above table" in str(info.value)
    assert info.value.report.worst()[Limit.HEIGHT_ABOVE_TABLE].excess > 0.05  # type: ignore[attr-defined]
    assert robot.world.time_s == before.world.physics[0]  # nothing moved, no time passed


def test_clamp_keeps_above_table_and_slows_down() -> None:
    start = np.array([0.5, 0.0, 0.2, 0.0, 0.0])
    fast = min_jerk(start, np.array([0.5, 0.3, 0.0, 0.0, 0.0]), duration_s=0.2)
    clamped, report = clamp_trajectory(fast, PANDA_TABLETOP_ENVELOPE)
    limits = set(report.worst())
    assert {Limit.HEIGHT_ABOVE_TABLE, Limit.SPEED} <= limits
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
    assert Limit.SPEED not in worst  # the given velocities are all zero...
    assert worst[Limit.SPEED_BETWEEN].value == pytest.approx(30.0)  # ...the motion isn't
    assert worst[Limit.SPEED_BETWEEN].sample_index == 9
    assert worst[Limit.VELOCITY_MISMATCH].value == pytest.approx(30.0)
    assert Limit.ACCEL_BETWEEN in worst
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
        Limit.VELOCITY_MISMATCH,
        Limit.YAW_RATE_MISMATCH,
    }
    peak_speed = float(np.linalg.norm(good.velocities[:, :3], axis=1).max())
    assert worst[Limit.VELOCITY_MISMATCH].value == pytest.approx(peak_speed, rel=0.01)
    assert worst[Limit.VELOCITY_MISMATCH].bound == pytest.approx(12.0 * 0.01 / 2)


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
    assert set(report.worst()) == {Limit.WRIST_REACH}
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


def _floor_dip() -> CartesianTrajectory:
    """Three samples on the floor, inside every limit there, whose velocities (within the
    mismatch bound) make the tracked cubic dip 0.125 mm under it between samples 0 and 1."""
    floor = PANDA_TABLETOP_ENVELOPE.floor_m
    p = np.tile([0.5, 0.0, floor, 0.0, 0.0], (3, 1))
    v = np.zeros((3, 5))
    v[:, 2] = [-0.05, 0.05, 0.0]
    return CartesianTrajectory(np.array([0.0, 0.01, 0.02]), p, v, np.zeros((3, 5)))


def test_check_finds_a_dip_between_samples() -> None:
    trajectory = _floor_dip()
    assert check_trajectory(trajectory, PANDA_TABLETOP_ENVELOPE).ok is False
    worst = check_trajectory(trajectory, PANDA_TABLETOP_ENVELOPE).worst()[Limit.HEIGHT_ABOVE_TABLE]
    assert worst.between and worst.sample_index == 0
    assert worst.excess == pytest.approx(1.25e-4, rel=1e-3)
    assert 0.0 < worst.time_s < 0.01
    assert "after sample 0" in worst.describe()


def test_critical_poses_hold_the_tracked_extremes() -> None:
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.005, 0.02, 30))
    trajectory = CartesianTrajectory(
        t, rng.normal(size=(30, 5)), rng.normal(size=(30, 5)) * 20, np.zeros((30, 5))
    )
    _, times, poses = hermite_critical_poses(trajectory)
    dense = sample_at(trajectory, np.linspace(t[0], t[-1], 200_001))
    both = np.vstack((trajectory.positions, poses))
    assert np.allclose(both.min(axis=0), dense.min(axis=0), atol=1e-6)
    assert np.allclose(both.max(axis=0), dense.max(axis=0), atol=1e-6)
    assert np.allclose(sample_at(trajectory, times), poses, atol=1e-9)


def test_clamped_rollouts_stay_above_the_table_at_the_tracked_rate() -> None:
    """The reproduction: random DMP rollouts through the floor, clamped; at the 500 Hz the
    robot tracks, none may dip under the table clearance (before: 1,310 of 2,618 did)."""
    rng = np.random.default_rng(0)
    dmp = CartesianDMP()
    envelope = PANDA_TABLETOP_ENVELOPE
    clamped_count = 0
    for _ in range(150):
        weights = rng.uniform(-1, 1, (5, 11)) * np.array(dmp.weight_bounds)[:, None]
        start = np.array([*rng.uniform((0.3, -0.4, 0.02), (0.7, 0.4, 0.3)), 0.0, 0.0])
        goal = np.array([*rng.uniform((0.2, -0.5, -0.05), (0.8, 0.5, 0.1)), rng.uniform(-2, 2)])
        parameters = DMPParameters(weights, goal, rng.uniform(1, 4))
        rollout = cartesian_rollout(parameters, start, dmp, dt_s=0.01)
        clamped, report = clamp_trajectory(rollout, envelope)
        if report.ok:
            continue
        clamped_count += 1
        assert check_trajectory(clamped, envelope).ok
        tracked = sample_at(clamped, np.arange(clamped.times_s[0], clamped.times_s[-1], 0.002))
        assert tracked[:, 2].min() >= envelope.floor_m - 1e-9
        box = dataclasses.replace(envelope, yaw_from_azimuth_range_rad=None)
        assert clip_to_workspace(tracked, box) == pytest.approx(tracked, abs=1e-6)
        low, high = PANDA_WRIST_YAW_RANGE_RAD
        assert low - 1e-6 <= yaw_from_azimuth_rad(tracked).min()
        assert yaw_from_azimuth_rad(tracked).max() <= high + 1e-6
    assert clamped_count > 100


def test_feedback_names_what_the_generator_can_change() -> None:
    envelope = PANDA_TABLETOP_ENVELOPE
    start = np.array([0.5, 0.0, 0.2, 0.0, 0.0])
    low = check_trajectory(min_jerk(start, np.array([0.5, 0.0, -0.02, 0.0, 0.0]), 2.0), envelope)
    text = low.feedback()
    assert "increase dz by at least 0.03 m" in text
    fast = check_trajectory(min_jerk(start, np.array([0.5, 0.4, 0.2, 0.0, 0.0]), 0.5), envelope)
    assert "increase duration_s about 1.5 times" in fast.feedback()  # 1.5 m/s peak vs 1.0
    assert fast.feedback().count("too fast") == 1
    wrist = check_trajectory(min_jerk(start, np.array([0.5, 0.0, 0.2, -2.5, 0.0]), 4.0), envelope)
    assert "smaller yaw weights" in wrist.feedback() and "joint limit" in wrist.feedback()
    elsewhere = check_trajectory(min_jerk(start, start + 0.03, 2.0), envelope, start - 0.03)
    assert not elsewhere.ok
    for report in (low, fast, wrist, elsewhere):
        assert "sample" not in report.feedback() and "offset" not in report.feedback()
