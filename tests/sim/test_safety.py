"""The safety envelope refuses a trajectory through the table, with a report, or clamps it."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.errors import SafetyViolationError
from langmp.sim import SafetyEnvelope, SceneSpec, SimRobot, check_trajectory, clamp_trajectory
from langmp.sim.reference import min_jerk


def _through_table(start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    goal = start.copy()
    goal[2] = -0.05
    return start, goal


def test_check_reports_where_and_by_how_much() -> None:
    start = np.array([0.5, 0.0, 0.2, 0.0, 0.0])
    trajectory = min_jerk(*_through_table(start), duration_s=2.0)
    report = check_trajectory(trajectory, SafetyEnvelope())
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
    clamped, report = clamp_trajectory(fast, SafetyEnvelope())
    limits = set(report.worst())
    assert {"height above table (m)", "speed (m/s)"} <= limits
    assert check_trajectory(clamped, SafetyEnvelope()).ok
    assert clamped.positions[:, 2].min() >= 0.01
    assert clamped.duration_s > fast.duration_s


def test_start_jump_refused() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    far = robot.commanded_pose() + np.array([0.1, 0.0, 0.0, 0.0, 0.0])
    trajectory = min_jerk(far, far + np.array([0.0, 0.05, 0.0, 0.0, 0.0]), 1.0)
    with pytest.raises(SafetyViolationError, match="start offset"):
        robot.execute(trajectory)
