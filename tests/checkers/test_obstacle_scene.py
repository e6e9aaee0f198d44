"""banana-plate-obstacle: the camera sees all three objects, and its checker fails a run in
which the arm or the carried banana touches the bottle, even when the bottle does not move."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from langmp.agent import LMPAgent
from langmp.checkers import CheckResult, ObjectOnTargetChecker, checker_for_scene
from langmp.perception import perceive
from langmp.policy import RuleBasedDecomposer, RuleBasedGenerator
from langmp.sim import SceneSpec, SimRobot
from langmp.sim.builtin_scenes import get_scene
from langmp.sim.scene_spec import ObjectSpec

SCENE = "banana-plate-obstacle"


def _agent(robot: SimRobot) -> LMPAgent:
    return LMPAgent(
        robot,  # type: ignore[arg-type]
        RuleBasedDecomposer(),
        RuleBasedGenerator(),
        None,
    )


def _bottle_stayed(result: CheckResult) -> None:
    """The old criteria alone would have passed: the bottle stands where it stood."""
    assert result.metrics["bottle_shift_m"] < 0.005
    assert "knocked over" not in result.details and "pushed" not in result.details


def test_the_camera_sees_banana_bottle_and_plate_for_every_seed() -> None:
    for seed in range(10):
        robot = SimRobot(get_scene(SCENE, seed))
        observation = robot.observe()
        scene = perceive(observation.frames["front"], observation.end_effector)
        truth = robot.ground_truth_object_poses()
        assert set(scene.names) == {"banana", "bottle", "plate"}, (seed, scene.names)
        for obj in scene.objects:
            error = np.linalg.norm(obj.position_m[:2] - truth[obj.name].position_m[:2])
            assert error < 0.02, (seed, obj.name, error)


def test_the_hand_grazing_the_bottle_fails_the_task() -> None:
    """A layout tighter than the built-in one: the banana lies across the way, so the hand,
    long across its fingers, grazes the bottle while grasping; the banana still lands."""
    scene = SceneSpec(
        (
            ObjectSpec("banana", "banana", (0.475, -0.212), 3.19),
            ObjectSpec("plate", "plate", (0.468, 0.156), 1.59),
            ObjectSpec("bottle", "bottle", (0.467, -0.077), 1.59),
        ),
        SCENE,
    )
    robot = SimRobot(scene)
    checker = checker_for_scene(SCENE)
    assert checker is not None
    checker.attach(robot)
    assert _agent(robot).run("put the banana on the plate").finished
    result = checker.check(robot)
    assert not result.success
    assert result.details == "the bottle was touched by panda_hand (no collisions allowed)"
    assert result.metrics["offset_m"] < 0.03  # on the plate: only the collision fails it
    _bottle_stayed(result)


def test_the_carried_banana_touching_the_bottle_fails_unless_the_scene_was_restored() -> None:
    robot = SimRobot(get_scene(SCENE, 0))
    checker = checker_for_scene(SCENE)
    assert checker is not None
    checker.attach(robot)
    assert _agent(robot).run("pick up the banana").finished
    poses = robot.ground_truth_object_poses()
    assert poses["banana"].position_m[2] > 0.08  # lifted, hanging below the bottle's top
    snapshot = robot.snapshot()
    assert checker.check(robot).metrics["bottle_touches"] == 0
    # carry it sideways until its tip presses 6 mm into the bottle, then back
    offset = poses["bottle"].position_m[:2] - poses["banana"].position_m[:2]
    reach = float(np.linalg.norm(offset)) - 0.09 - 0.0325 + 0.006
    held = robot.commanded_pose()
    nudge = held.copy()
    nudge[:2] += offset / np.linalg.norm(offset) * reach
    robot.move_to(nudge, 2.0)
    robot.move_to(held, 2.0)
    result = checker.check(robot)
    assert "the bottle was touched by banana (no collisions allowed)" in result.details
    _bottle_stayed(result)
    # Algorithm 1's reset undoes the attempt: the touch it undid no longer counts
    robot.restore(snapshot)
    assert isinstance(checker, ObjectOnTargetChecker)
    checker.restart()
    after = checker.check(robot)
    assert "touched" not in after.details and after.metrics["bottle_touches"] == 0
