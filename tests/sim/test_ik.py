"""``SiteIK`` is mink's IK step: the same velocity, bit for bit, as ``mink.build_ik`` solved by
``qpsolvers`` with DAQP, over random configurations and targets (five-DoF and tilted)."""

from __future__ import annotations

import mink
import numpy as np
import pytest
import qpsolvers

from langmp.sim.assets.panda import HOME_QPOS, TCP_SITE
from langmp.sim.controller import IK_DAMPING, POSTURE_COST, _ik_model, tcp_ik, tcp_target
from langmp.sim.ik import HingeConfigurationLimit, SiteIK

DT_S = 0.002


def _mink_velocity(
    configuration: mink.Configuration,
    tasks: list[mink.Task],
    limits: list[mink.Limit],
    target: mink.SE3,
) -> np.ndarray:
    tasks[0].set_target(target)
    problem = mink.build_ik(configuration, tasks, DT_S, damping=IK_DAMPING, limits=limits)
    result = qpsolvers.solve_problem(problem, solver="daqp")
    assert result.found
    return np.asarray(result.x) / DT_S


@pytest.mark.parametrize("tilted", [False, True])
def test_site_ik_gives_mink_s_velocity_bit_for_bit(tilted: bool) -> None:
    model = _ik_model()
    configuration = mink.Configuration(model)
    limit = HingeConfigurationLimit(model)
    reference_limit = mink.ConfigurationLimit(model, 0.95)
    frame = mink.FrameTask(TCP_SITE, "site", position_cost=1.0, orientation_cost=1.0)
    posture = mink.PostureTask(model, cost=POSTURE_COST)
    posture.set_target(HOME_QPOS)
    ours = tcp_ik(configuration)
    rng = np.random.default_rng(1 if tilted else 0)
    low, high = model.jnt_range[:, 0], model.jnt_range[:, 1]
    binding = 0
    for _ in range(200):
        # A fifth of the configurations within 2 mrad of a limit, where the QP's inequalities bind.
        q = rng.uniform(low + 0.02, high - 0.02)
        if rng.random() < 0.2:
            joint = rng.integers(len(q))
            q[joint] = high[joint] - 0.002 if rng.random() < 0.5 else low[joint] + 0.002
        configuration.update(q)
        here = configuration.get_transform_frame_to_world(TCP_SITE, "site").wxyz_xyz
        position = here[4:] + rng.normal(0.0, 0.02, 3)
        if tilted:
            wxyz = rng.normal(size=4)
            target = np.array([*(wxyz / np.linalg.norm(wxyz)), *position])
        else:
            target = tcp_target(position, float(rng.uniform(-np.pi, np.pi)))
        theirs = _mink_velocity(
            configuration, [frame, posture], [reference_limit], mink.SE3(target)
        )
        mine = ours.velocity(target, DT_S)
        assert np.array_equal(mine, theirs), mine - theirs
        slack = limit.upper_bounds(configuration.q) - limit.matrix @ (theirs * DT_S)
        binding += bool(np.any(slack < 1e-9))
    assert binding >= 5


def test_site_ik_refuses_a_model_with_free_joints() -> None:
    import mujoco

    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="b")
    body.add_freejoint()
    body.add_geom(size=[0.1, 0, 0])
    body.add_site(name="s")
    model = spec.compile()
    with pytest.raises(ValueError, match="hinge and slide"):
        HingeConfigurationLimit(model)
    with pytest.raises(ValueError, match="hinge and slide"):
        SiteIK(
            mink.Configuration(model),
            0,
            np.zeros(model.nq),
            HingeConfigurationLimit(_ik_model()),
            position_cost=1.0,
            orientation_cost=1.0,
            posture_cost=1e-3,
            damping=1e-6,
        )
