"""Oriented trajectories (the quaternion option): validated like every trajectory, held by the
envelope to its tilt and angular-rate limits, and clamped without losing their orientation."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.constants import YAW
from langmp.errors import InvalidInputError
from langmp.orientation import (
    heading_rad,
    quaternion_exp,
    quaternion_multiply,
    tilt_rad,
    tool_quaternion,
)
from langmp.safety import Limit, SafetyEnvelope, check_trajectory, clamp_trajectory
from langmp.trajectory import CartesianTrajectory, without_settled_tail


def _turning(angle_rad: float, duration_s: float, n: int = 101) -> CartesianTrajectory:
    """At rest at (0.5, 0, 0.3), the tool tilting about base x from 0 to ``angle_rad`` along a
    minimum-jerk profile."""
    t = np.linspace(0.0, duration_s, n)
    s = t / duration_s
    angle = angle_rad * (10 * s**3 - 15 * s**4 + 6 * s**5)
    q = quaternion_multiply(
        quaternion_exp(np.column_stack((angle, 0 * angle, 0 * angle))), tool_quaternion(0.0)
    )
    p = np.zeros((n, 5))
    p[:, :3] = [0.5, 0.0, 0.3]
    p[:, YAW] = heading_rad(q)
    return CartesianTrajectory(t, p, np.zeros_like(p), np.zeros_like(p), q)


def test_orientations_are_validated_with_clear_messages() -> None:
    good = _turning(0.3, 2.0)
    assert good.oriented and good.orientations is not None
    t, p, z = good.times_s, good.positions, np.zeros_like(good.positions)
    with pytest.raises(InvalidInputError, match=r"shape \(101, 4\)"):
        CartesianTrajectory(t, p, z, z, good.orientations[:, :3])
    with pytest.raises(InvalidInputError, match="unit quaternions; sample 0"):
        CartesianTrajectory(t, p, z, z, 2 * good.orientations)
    with pytest.raises(InvalidInputError, match="finite"):
        CartesianTrajectory(t, p, z, z, np.full((101, 4), np.nan))
    turned = p.copy()
    turned[:, YAW] += 0.5
    with pytest.raises(InvalidInputError, match="yaw column must be the orientations' heading"):
        CartesianTrajectory(t, turned, z, z, good.orientations)


def test_envelope_refuses_tilt_and_fast_rotation_and_the_five_dof_path_is_untouched() -> None:
    envelope = SafetyEnvelope()
    assert check_trajectory(_turning(0.3, 2.0), envelope).ok
    steep = check_trajectory(_turning(0.8, 4.0), envelope)
    assert {v.limit for v in steep.violations} == {Limit.TILT}
    assert "rx and ry weights" in steep.feedback()
    fast = check_trajectory(_turning(0.45, 0.15), envelope)
    limits = {v.limit for v in fast.violations}
    assert Limit.ANGULAR_SPEED_BETWEEN in limits
    assert Limit.ANGULAR_ACCEL_BETWEEN in limits
    assert "rotates too fast" in fast.feedback()
    # The first orientation must be the robot's, tilt included.
    start = np.array([0.5, 0.0, 0.3, 0.0, 0.0])
    report = check_trajectory(_turning(0.3, 2.0), envelope, start, tool_quaternion(0.0))
    assert report.ok
    tilted_robot = quaternion_multiply(
        quaternion_exp(np.array([0.3, 0.0, 0.0])), tool_quaternion(0)
    )
    refused = check_trajectory(_turning(0.3, 2.0), envelope, start, tilted_robot)
    assert [v.limit for v in refused.violations] == [Limit.START_ORIENTATION_OFFSET]
    # A five-DoF trajectory starts pointing down: from a tilted tool it is refused too.
    plain = CartesianTrajectory(
        np.array([0.0, 1.0]), np.tile(start, (2, 1)), np.zeros((2, 5)), np.zeros((2, 5))
    )
    assert not check_trajectory(plain, envelope, start, tilted_robot).ok
    assert check_trajectory(plain, envelope, start).ok


def test_clamp_slows_a_fast_rotation_and_keeps_its_orientations() -> None:
    envelope = SafetyEnvelope()
    fast = _turning(0.45, 0.15)
    clamped, report = clamp_trajectory(fast, envelope)
    assert not report.ok
    assert clamped.orientations is not None
    np.testing.assert_allclose(clamped.orientations, fast.orientations)
    assert clamped.duration_s > fast.duration_s
    assert check_trajectory(clamped, envelope).ok
    assert float(tilt_rad(clamped.orientations[-1])) == pytest.approx(0.45)


def test_settled_tail_waits_for_the_rotation_to_settle() -> None:
    turning = _turning(0.3, 2.0)
    tolerance = np.array([5e-4, 5e-4, 5e-4, 1e-3, 1e-3])
    kept = without_settled_tail(turning, tolerance)
    # Positions never move: only the rotation keeps the samples.
    assert kept.orientations is not None
    assert kept.duration_s > 0.8 * turning.duration_s
