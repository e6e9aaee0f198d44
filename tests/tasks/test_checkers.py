"""The built-in scenes' checkers fail when the task is not done, and say why."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from langmp.agent.session import run_scene
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene
from langmp.tasks import SCENE_TASKS, checker_for_scene, default_task


def test_untouched_scenes_fail_their_checks() -> None:
    for name in SCENE_TASKS:
        robot = SimRobot(get_scene(name, 0))
        checker = checker_for_scene(name)
        assert checker is not None
        checker.attach(robot)
        robot.hold(0.5)
        result = checker.check(robot)
        assert not result.success
        assert result.details
    assert checker_for_scene("fruits") is None and default_task("fruits") is None


def test_knocking_the_obstacle_over_fails_the_banana_task(tmp_path: Path) -> None:
    outcome = run_scene(
        "knock over the bottle",
        "banana-plate-obstacle",
        seed=0,
        out=tmp_path,
        video=False,
        plots=False,
    )
    assert outcome.result.finished
    assert outcome.summary.success is False
    assert "bottle was knocked over" in outcome.summary.check
