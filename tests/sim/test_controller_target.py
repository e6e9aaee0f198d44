"""The IK target built from its quaternion is the rotation the controller documents."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.sim.controller import tcp_rotation, tcp_target


@pytest.mark.parametrize("yaw_rad", [-3.1, -1.2, 0.0, 0.4, np.pi / 2, 2.9, 7.0])
def test_the_quaternion_target_is_the_downward_gripper_turned_by_yaw(yaw_rad: float) -> None:
    position = np.array([0.4, -0.1, 0.2, yaw_rad, 0.5])
    target = tcp_target(position, yaw_rad).as_matrix()
    np.testing.assert_allclose(target[:3, :3], tcp_rotation(yaw_rad), atol=1e-12)
    np.testing.assert_allclose(target[:3, 3], position[:3])
