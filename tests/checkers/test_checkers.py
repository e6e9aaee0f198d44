"""The built-in scenes' checkers fail when the task is not done, and say why."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from langmp.checkers import SCENE_TASKS, checker_for_scene, default_task
from langmp.checkers.wipe import WipeChecker
from langmp.run import run_scene
from langmp.sim import ObjectSpec, SceneSpec, SimRobot
from langmp.sim.builtin_scenes import get_scene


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
        video_fps=None,
        plots=False,
    )
    assert outcome.result.finished
    assert outcome.summary.success is False
    assert "bottle was knocked over" in outcome.summary.check


def test_a_restore_keeps_the_wiping_done_before_the_snapshot() -> None:
    """Drag a grasped cube over the table (the "surface" here: resting height, 1 m radius) in
    two strokes; restoring to the snapshot between them undoes only the second stroke."""
    robot = SimRobot(
        SceneSpec(
            (ObjectSpec("cube", "box", (0.45, 0.1)), ObjectSpec("plate", "plate", (0.5, -0.25)))
        )
    )
    resting_m = float(robot.ground_truth_object_poses()["cube"].position_m[2])
    checker = WipeChecker("cube", "plate", surface_top_m=resting_m, surface_radius_m=1.0)
    checker.attach(robot)
    x, y = robot.ground_truth_object_poses()["cube"].position_m[:2]
    robot.move_to(np.array([x, y, 0.10, 0.0, 0.0]))
    robot.move_to(np.array([x, y, 0.02, 0.0, 0.0]))
    robot.move_to(np.array([x, y, 0.02, 0.0, 1.0]), duration_s=1.0)  # close on it
    assert checker.path_m < 0.01  # grasped where it lay
    robot.move_to(np.array([x + 0.08, y, 0.02, 0.0, 1.0]))
    first_stroke_m = checker.path_m
    assert first_stroke_m > 0.05
    snapshot = robot.snapshot()
    robot.move_to(np.array([x + 0.16, y, 0.02, 0.0, 1.0]))
    assert checker.path_m > first_stroke_m + 0.05
    robot.restore(snapshot)
    checker.restart()
    assert checker.path_m == first_stroke_m
    assert checker.check(robot).metrics["wiped_path_m"] == first_stroke_m
