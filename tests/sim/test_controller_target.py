"""The IK target built from its quaternion is the rotation the controller documents."""

from __future__ import annotations

import mink
import numpy as np
import pytest

from langmp.sim.controller import tcp_rotation, tcp_target


@pytest.mark.parametrize("yaw_rad", [-3.1, -1.2, 0.0, 0.4, np.pi / 2, 2.9, 7.0])
def test_the_quaternion_target_is_the_downward_gripper_turned_by_yaw(yaw_rad: float) -> None:
    position = np.array([0.4, -0.1, 0.2, yaw_rad, 0.5])
    target = mink.SE3(tcp_target(position, yaw_rad)).as_matrix()
    np.testing.assert_allclose(target[:3, :3], tcp_rotation(yaw_rad), atol=1e-12)
    np.testing.assert_allclose(target[:3, 3], position[:3])


def test_the_hinge_limit_gives_mink_s_configuration_limit_inequalities() -> None:
    from langmp.sim.controller import _ik_model
    from langmp.sim.ik import HingeConfigurationLimit

    model = _ik_model()
    configuration = mink.Configuration(model)
    rng = np.random.default_rng(0)
    ours, theirs = HingeConfigurationLimit(model), mink.ConfigurationLimit(model)
    for _ in range(20):
        low, high = model.jnt_range[:, 0], model.jnt_range[:, 1]
        configuration.update(rng.uniform(low - 0.05, high + 0.05))
        a, b = (
            ours.compute_qp_inequalities(configuration, 0.002),
            theirs.compute_qp_inequalities(configuration, 0.002),
        )
        assert np.array_equal(a.G, b.G)
        assert np.array_equal(a.h, b.h)
