"""What the scene tells the model is what the simulator holds: the held object, the measured
closure, contact names, occluded, fallen, contained and stacked objects (issue 16).

Each test looks through the agent (``LMPAgent.perceive``: one frame's perception merged into
the last look) while the real simulated arm grasps, carries and releases, and compares what it
says with the simulator's truth, which only the test reads.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import re

import mujoco
import numpy as np
import pytest

from langmp.agent import LMPAgent
from langmp.agent.execution import describe_execution
from langmp.perception import PerceptionConfig, find_held_object
from langmp.perception.scene import SceneObject, SceneState, SupportRelation, Visibility
from langmp.policy import RuleBasedDecomposer, RuleBasedGenerator
from langmp.sim import ObjectSpec, SceneSpec, SimRobot
from langmp.sim.assets.panda import MAX_GRIPPER_WIDTH_M
from langmp.sim.builtin_scenes import get_scene

HOVER_M = 0.15


def _agent(robot: SimRobot) -> LMPAgent:
    return LMPAgent(robot, RuleBasedDecomposer(), RuleBasedGenerator(), None)  # type: ignore[arg-type]


def _look(agent: LMPAgent) -> SceneState:
    return agent.perceive("test").scene


def _true_center(robot: SimRobot, spec: ObjectSpec) -> np.ndarray:
    pose = robot.ground_truth_object_poses()[spec.name]
    return pose.position_m + pose.up_axis * spec.resolved_size_m[2] / 2


def _one(scene: SceneState, label: str) -> SceneObject:
    found = [o for o in scene.objects if o.label == label]
    assert len(found) == 1, (label, scene.names)
    return found[0]


def _grasp(robot: SimRobot, xy: tuple[float, float], z_m: float, yaw_rad: float) -> None:
    robot.move_to(np.array([*xy, HOVER_M, yaw_rad, 0.0]), 1.0)
    robot.move_to(np.array([*xy, z_m, yaw_rad, 0.0]), 1.0)
    robot.move_to(np.array([*xy, z_m, yaw_rad, 1.0]), 0.5)
    robot.hold(0.2)


def _set_free_pose(robot: SimRobot, body: str, position_m: tuple, quat: np.ndarray) -> None:
    """Test setup only: put a free object somewhere, at rest."""
    model, data = robot.world.model, robot.world.data
    joint = model.body(body).jntadr[0]
    qpos, dof = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
    data.qpos[qpos : qpos + 3] = position_m
    data.qpos[qpos + 3 : qpos + 7] = quat
    data.qvel[dof : dof + 6] = 0.0
    mujoco.mj_forward(model, data)
    robot.hold(0.5)


SPONGE = ObjectSpec("sponge", "sponge", (0.45, -0.2), 0.3)
PLATE = ObjectSpec("plate", "plate", (0.55, 0.05))


@pytest.mark.slow
def test_a_sponge_wiped_over_the_plate_is_held_kept_whole_and_its_closure_measured() -> None:
    """Items 1, 2, 4: the held sponge, not the plate under it; its pre-grasp size; the
    measured closure from the finger joints, not the command."""
    robot = SimRobot(SceneSpec((SPONGE, PLATE)))
    agent = _agent(robot)
    size_before = _one(_look(agent), "sponge").extent_m.copy()
    _grasp(robot, SPONGE.xy_m, 0.015, 0.3)
    robot.move_to(np.array([*SPONGE.xy_m, HOVER_M, 0.3, 1.0]), 1.0)
    looks = [(agent.perceive("lifted"), _true_center(robot, SPONGE))]
    for dx in (0.0, 0.04, -0.04):
        robot.move_to(np.array([PLATE.xy_m[0] + dx, PLATE.xy_m[1], 0.034, 0.3, 1.0]), 1.0)
        looks.append((agent.perceive("wiping"), _true_center(robot, SPONGE)))
        # were the sponge hidden, the plate around the tool point would still not be "held"
        others = tuple(o for o in looks[-1][0].scene.objects if o.label != "sponge")
        state = robot.end_effector_state()
        assert find_held_object(others, state, PerceptionConfig()) is None
    width = robot.end_effector_state().gripper_width_m
    measured = 1.0 - width / MAX_GRIPPER_WIDTH_M
    assert measured < 0.5  # the fingers stopped on the sponge
    for look, truth in looks:
        assert look.scene.held_object == "sponge", look.description
        sponge = _one(look.scene, "sponge")
        assert sponge.visibility is Visibility.HELD
        np.testing.assert_allclose(sponge.extent_m, size_before, atol=0.005)
        assert np.linalg.norm(sponge.position_m - truth) < 0.02, look.description
        closure = re.search(r"measured closure ([0-9.]+)", look.description)
        assert closure is not None
        assert abs(float(closure.group(1)) - measured) < 0.02, look.description
        assert "holding the sponge" in look.description


@pytest.mark.slow
def test_contacts_name_objects_as_the_description_numbers_and_labels_them() -> None:
    """Item 3: the spec's "bottle 2" stands on the left, so the description calls it "bottle 1";
    the body "cube" is the description's "box"; fingers read as fingers."""
    left = ObjectSpec("bottle 2", "bottle", (0.5, 0.2))
    right = ObjectSpec("bottle 1", "bottle", (0.5, -0.2))
    cube = ObjectSpec("cube", "box", (0.45, 0.0), label="box")
    robot = SimRobot(SceneSpec((left, right, cube)))
    agent = _agent(robot)
    before = _look(agent)
    assert {o.name for o in before.objects} == {"bottle 1", "bottle 2", "box"}
    assert _one(before, "box").name == "box"
    robot.move_to(np.array([*cube.xy_m, HOVER_M, 0.0, 0.0]), 1.0)
    robot.move_to(np.array([*cube.xy_m, 0.02, 0.0, 0.0]), 1.0)
    result = robot.move_to(np.array([*cube.xy_m, 0.02, 0.0, 1.0]), 0.5)
    text = describe_execution(result, before)
    assert "box-the left finger" in text and "box-the right finger" in text, text
    assert "cube" not in text and "panda" not in text
    robot.move_to(np.array([*cube.xy_m, 0.3, 0.0, 0.0]), 1.0)
    robot.move_to(np.array([*left.xy_m, 0.3, 0.0, 0.0]), 1.0)
    robot.move_to(np.array([*left.xy_m, 0.185, 0.0, 0.0]), 1.0)
    result = robot.move_to(np.array([*left.xy_m, 0.185, 0.0, 1.0]), 0.5)
    text = describe_execution(result, before)
    assert "bottle 1-the" in text and "bottle 2" not in text, text


BANANA = ObjectSpec("banana", "banana", (0.45, -0.15), 0.0)


@pytest.mark.slow
def test_a_held_banana_stays_whole_follows_the_hand_and_is_found_again_after_release() -> None:
    """Item 4: no vanishing, shrinking or drifting while held; re-estimated after release."""
    robot = SimRobot(SceneSpec((BANANA, PLATE)))
    agent = _agent(robot)
    length_before = float(_one(_look(agent), "banana").extent_m[0])
    _grasp(robot, BANANA.xy_m, 0.015, 0.0)
    for target in ((0.45, -0.15, 0.12), (0.5, 0.0, 0.2), (0.55, 0.05, 0.06)):
        robot.move_to(np.array([*target, 0.0, 1.0]), 1.0)
        look = agent.perceive("carrying")
        assert look.scene.held_object == "banana", look.description
        banana = _one(look.scene, "banana")
        assert abs(float(banana.extent_m[0]) - length_before) < 0.005
        assert np.linalg.norm(banana.position_m - _true_center(robot, BANANA)) < 0.02
    robot.move_to(np.array([0.55, 0.05, 0.06, 0.0, 0.0]), 0.5)
    robot.hold(0.3)
    robot.move_to(np.array([0.4, -0.1, 0.35, 0.0, 0.0]), 1.0)
    after = _look(agent)
    banana = _one(after, "banana")
    assert after.held_object is None and banana.visibility is Visibility.SEEN
    assert np.linalg.norm(banana.position_m[:2] - _true_center(robot, BANANA)[:2]) < 0.015


@pytest.mark.slow
def test_a_ball_dropped_into_the_cup_is_in_the_cup() -> None:
    """Item 7: the ball the cup's wall hides stays in the scene, "in the cup"."""
    ball = ObjectSpec("ball", "ball", (0.45, -0.2))
    cup = ObjectSpec("cup", "cup", (0.5, 0.1))
    robot = SimRobot(SceneSpec((ball, cup)))
    agent = _agent(robot)
    _look(agent)
    _grasp(robot, ball.xy_m, 0.02, 0.0)
    robot.move_to(np.array([*ball.xy_m, 0.2, 0.0, 1.0]), 1.0)
    assert _look(agent).held_object == "ball"
    robot.move_to(np.array([*cup.xy_m, 0.2, 0.0, 1.0]), 1.5)
    robot.move_to(np.array([*cup.xy_m, 0.2, 0.0, 0.0]), 0.5)
    robot.hold(1.0)
    look = agent.perceive("dropped")
    found = _one(look.scene, "ball")
    assert found.support is not None and found.support.relation is SupportRelation.IN
    assert "ball in the cup" in look.description
    assert np.linalg.norm(found.position_m[:2] - _true_center(robot, ball)[:2]) < 0.02


def test_a_box_on_the_plate_is_on_the_plate_with_its_own_height() -> None:
    """Item 8: height measured from the plate, not the table; and an apple in a bowl."""
    box = ObjectSpec("cube", "box", (0.5, -0.2), label="box")
    robot = SimRobot(SceneSpec((box, PLATE)))
    _set_free_pose(robot, "cube", (*PLATE.xy_m, 0.016), np.array([1.0, 0, 0, 0]))
    look = _agent(robot).perceive("stacked")
    found = _one(look.scene, "box")
    assert found.support is not None and found.support.relation is SupportRelation.ON
    assert "box on the plate" in look.description
    assert abs(float(found.extent_m[2]) - box.resolved_size_m[2]) < 0.004
    assert abs(float(found.position_m[2]) - _true_center(robot, box)[2]) < 0.004


def test_an_apple_in_the_bowl_is_in_the_bowl() -> None:
    apple = ObjectSpec("apple", "apple", (0.5, 0.1))
    bowl = ObjectSpec("bowl", "bowl", (0.5, 0.1))
    look = _agent(SimRobot(SceneSpec((apple, bowl)))).perceive("contained")
    assert "apple in the bowl" in look.description


@pytest.mark.parametrize("axis_yaw_deg", [90.0, 30.0])
def test_a_bottle_lying_on_its_side_is_placed_where_it_lies(axis_yaw_deg: float) -> None:
    """Item 6: its curved underside does not lift its center off the table."""
    bottle = ObjectSpec("bottle", "bottle", (0.5, 0.0))
    robot = SimRobot(SceneSpec((bottle,)))
    lie, turn, quat = np.zeros(4), np.zeros(4), np.zeros(4)
    mujoco.mju_axisAngle2Quat(lie, np.array([0.0, 1.0, 0.0]), np.pi / 2)
    mujoco.mju_axisAngle2Quat(turn, np.array([0.0, 0.0, 1.0]), np.radians(axis_yaw_deg))
    mujoco.mju_mulQuat(quat, turn, lie)
    _set_free_pose(robot, "bottle", (0.6, -0.2, 0.034), quat)
    found = _one(_look(_agent(robot)), "bottle")
    truth = _true_center(robot, bottle)
    assert np.linalg.norm(found.position_m - truth) < 0.015
    assert abs(float(found.position_m[2]) - truth[2]) < 0.004
    assert abs(float(found.extent_m[2]) - 0.066) < 0.006


@pytest.mark.slow
def test_a_mug_that_does_not_move_keeps_its_yaw_while_the_hand_moves_over_it() -> None:
    """Item 5: the hand half-covering the mug changes its footprint, not what dyaw means."""
    robot = SimRobot(get_scene("mug-spoon", 1))
    agent = _agent(robot)
    mug_xy = robot.ground_truth_object_poses()["mug"].position_m[:2]
    yaws = []
    for dx, dy, z in ((0.0, 0.0, 0.3), (0.03, 0.0, 0.13), (0.0, -0.03, 0.14), (0.02, 0.03, 0.15)):
        robot.move_to(np.array([mug_xy[0] + dx, mug_xy[1] + dy, z, 0.0, 0.0]), 1.0)
        yaws.append(_one(_look(agent), "mug").yaw_rad)
    assert yaws[0] is not None and len(set(yaws)) == 1, yaws
