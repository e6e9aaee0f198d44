"""The same end-to-end tasks on both backends: Algorithm 1 with the rule-based planner, judged
by the scene's own checker (``langmp.tasks.checker_for_scene``) through ``GroundTruthRobot``.

Driven by ``LMPAgent`` directly, as ``langmp.agent.session.run_scene`` builds it, until the
backend-agnostic ``langmp.app.run_agent`` lands.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from langmp.agent.config import AgentConfig
from langmp.agent.execution import envelope_check
from langmp.agent.loop import LMPAgent
from langmp.dmp import CartesianDMP
from langmp.policy.rule_based.decomposer import RuleBasedDecomposer
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.pybullet import PyBulletRobot
from langmp.sim import SceneSpec, SimRobot
from langmp.sim.builtin_scenes import get_scene
from langmp.tasks import SCENE_TASKS, checker_for_scene

BACKENDS: dict[str, Callable[[SceneSpec], Any]] = {"mujoco": SimRobot, "pybullet": PyBulletRobot}


@pytest.mark.parametrize("backend", sorted(BACKENDS))
@pytest.mark.parametrize("scene_name", ["pick-and-place", "banana-plate-obstacle"])
def test_rule_based_planner_succeeds_on_both_backends(scene_name: str, backend: str) -> None:
    robot = BACKENDS[backend](get_scene(scene_name, 0))
    checker = checker_for_scene(scene_name)
    assert checker is not None
    checker.attach(robot)
    dmp = CartesianDMP()
    agent = LMPAgent(
        robot,
        RuleBasedDecomposer(),
        RuleBasedGenerator(dmp),
        None,
        config=AgentConfig(use_judge=False),
        dmp=dmp,
        safety=envelope_check(robot.description.envelope),
        plots=False,
        on_restore=getattr(checker, "restart", None),
    )
    result = agent.run(SCENE_TASKS[scene_name].instruction)
    assert result.finished and result.error is None, result
    assert [s.action for s in result.completed] == ["GRASP", "PLACE"]
    check = checker.check(robot)
    assert check.success, check.details
    assert check.metrics["height_m"] < 0.03  # resting on the plate, released
    assert robot.end_effector_state().gripper_command == pytest.approx(0.0)
    assert np.isfinite(robot.ground_truth_time_s()) and robot.ground_truth_time_s() > 5
    robot.close()
