"""The same end-to-end tasks on both backends, through the one entry point ``run_agent``:
Algorithm 1 with the rule-based planner, judged by the scene's own checker
(``langmp.checkers.checker_for_scene``) through ``GroundTruthRobot``; and ``langmp run --robot``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from langmp.agent.config import AgentConfig
from langmp.checkers import SCENE_TASKS, checker_for_scene
from langmp.cli.main import main
from langmp.config import PolicySpec
from langmp.constants import GRIPPER
from langmp.pybullet import PyBulletRobot
from langmp.run import build_policies, run_agent
from langmp.sim import SceneSpec, SimRobot
from langmp.sim.builtin_scenes import get_scene
from langmp.video import VideoRecorder

BACKENDS: dict[str, Callable[[SceneSpec], Any]] = {"mujoco": SimRobot, "pybullet": PyBulletRobot}


@pytest.mark.parametrize("backend", sorted(BACKENDS))
@pytest.mark.parametrize("scene_name", ["pick-and-place", "banana-plate-obstacle"])
def test_rule_based_planner_succeeds_on_both_backends(
    scene_name: str, backend: str, tmp_path: Path
) -> None:
    robot = BACKENDS[backend](get_scene(scene_name, 0))
    policies = build_policies(PolicySpec.parse(), description=robot.description)
    outcome = run_agent(
        robot,
        SCENE_TASKS[scene_name].instruction,
        policies,
        out=tmp_path / "run",
        checker=checker_for_scene(scene_name),
        recorder=VideoRecorder(robot, "front", 4.0) if backend == "pybullet" else None,
        scene=scene_name,
        seed=0,
        plots=False,
    )
    result = outcome.result
    assert result.finished and result.error is None, result
    assert [s.action for s in result.completed] == ["GRASP", "PLACE"]
    assert outcome.summary.success, outcome.summary.check
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["robot"] == robot.description.name and summary["success"] is True
    tolerance = AgentConfig().settle_tolerance  # the settled tail is not sent
    assert tolerance is not None
    open_within = tolerance[GRIPPER]
    assert robot.end_effector_state().gripper_command == pytest.approx(0.0, abs=open_within)
    assert np.isfinite(robot.ground_truth_time_s()) and robot.ground_truth_time_s() > 5
    if backend == "pybullet":
        assert (tmp_path / "run" / "video.mp4").stat().st_size > 1000
    robot.close()


def test_langmp_run_on_the_pybullet_robot(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    argv = ["run", "put the cube on the plate", "--scene", "pick-and-place", "--seed", "1"]
    code = main(
        [*argv, "--robot", "langmp.pybullet:PyBulletRobot", "--no-video", "--out", str(out)]
    )
    text = capsys.readouterr().out
    assert code == 0, text
    assert "success" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robot"].startswith("PyBullet") and summary["success"] is True
