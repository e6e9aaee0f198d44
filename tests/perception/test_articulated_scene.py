"""The scene text states what the camera sees of articulated objects' moving parts, and the
held object's statements, checked against the simulator's joints and poses (issue 22).

The mechanisms' joints are moved by the arm (the plug) or, as a test's setup only, set where a
task's start state would put them (``World.set_parts``, as the chains' start states do)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import re

import numpy as np
import pytest

from langmp.agent import LMPAgent
from langmp.angles import half_turn_near
from langmp.perception.articulated import MOVING_PARTS
from langmp.policy import RuleBasedDecomposer, RuleBasedGenerator
from langmp.sim import SimRobot
from langmp.sim.assets.panda import MAX_GRIPPER_WIDTH_M
from langmp.tasks.desk_scene import desk_scene
from langmp.tasks.suite import get_task

_MOVING = re.compile(r"^Moving parts, as the camera sees them since the first look: (.*)\.$", re.M)


def _agent(robot: SimRobot) -> LMPAgent:
    return LMPAgent(robot, RuleBasedDecomposer(), RuleBasedGenerator(), None)


def _parts(text: str) -> dict[str, str]:
    """The Moving parts line's statements by object name."""
    found = _MOVING.findall(text)
    assert len(found) == 1, text
    return {part.split(" (")[0]: part for part in found[0].split("; ")}


def _travel_m(statement: str) -> float:
    found = re.search(r"(?:risen|sunk|moved) ([\d.]+) m", statement)
    assert found is not None, statement
    return float(found.group(1))


def _go(robot: SimRobot, x: float, y: float, z: float, grip: float, s: float) -> None:
    robot.move_to(np.array([x, y, z, 0.0, grip]), s)


@pytest.mark.slow
def test_a_plug_pulled_out_of_its_socket_is_said_to_have_risen_by_its_travel() -> None:
    robot = SimRobot(get_task("unplug-charger").scene(0))
    agent = _agent(robot)
    assert _travel_m(_parts(agent.perceive("start").description)["charger"]) == 0.0
    x, y = robot.ground_truth_object_poses()["charger"].position_m[:2]
    _go(robot, x, y, 0.25, 0.0, 1.5)
    _go(robot, x, y, 0.05, 0.0, 1.0)
    _go(robot, x, y, 0.05, 1.0, 0.5)
    agent.perceive("grasped")  # the plug is then carried by the hand: the hand hides its top
    for z in (0.065, 0.08):
        _go(robot, x, y, z, 1.0, 1.0)
        look = agent.perceive("pulling")
        statement = _parts(look.description)["charger"]
        assert statement.startswith("charger (plug): its top has risen"), statement
        truth_m = robot.ground_truth_joint_value("charger/plug_slide")
        assert _travel_m(statement) == pytest.approx(truth_m, abs=0.005), look.description


def test_a_half_turned_cap_is_said_to_be_unseen_not_unturned() -> None:
    """A camera cannot see a cap's turn: the text says so instead of "0"."""
    robot = SimRobot(get_task("open-bottle-cap").scene(0))
    agent = _agent(robot)
    agent.perceive("start")
    robot.world.set_parts({"bottle/cap_hinge": np.pi})
    statement = _parts(agent.perceive("half turned").description)["capped bottle"]
    assert statement == (
        "capped bottle (cap): its top has risen 0.000 m "
        "(how far the cap has turned is not visible to the camera)"
    )


def test_the_desk_drawer_and_door_are_said_to_have_moved_by_their_slides() -> None:
    robot = SimRobot(desk_scene(0))
    agent = _agent(robot)
    start = _parts(agent.perceive("start").description)
    assert set(start) == {"button", "drawer", "sliding door", "switch"}
    assert all(_travel_m(s) == 0.0 for s in start.values()), start
    robot.world.set_parts({"drawer/drawer_slide": 0.1, "sliding door/door_slide": 0.05})
    robot.hold(0.3)
    moved = _parts(agent.perceive("opened").description)
    assert _travel_m(moved["drawer"]) == pytest.approx(0.1, abs=0.006), moved
    assert _travel_m(moved["sliding door"]) == pytest.approx(0.05, abs=0.006), moved
    assert _travel_m(moved["switch"]) < 0.003 and _travel_m(moved["button"]) < 0.003, moved
    assert set(MOVING_PARTS) >= {"charger", "capped bottle", "drawer", "sliding door"}


@pytest.mark.slow
def test_the_description_of_a_held_bag_states_what_the_simulator_holds() -> None:
    """Golden-style: the lines a model reads about a lifted chip bag, each against the truth."""
    robot = SimRobot(get_task("pick-left-chip-bag").scene(0))
    agent = _agent(robot)
    agent.perceive("start")
    x, y = robot.ground_truth_object_poses()["chip bag 1"].position_m[:2]
    pose = robot.ground_truth_object_poses()["chip bag 1"]
    yaw = half_turn_near(pose.yaw_rad, float(np.arctan2(y, x)))  # the wrist's way round
    for z, grip, s in ((0.25, 0.0, 1.5), (0.043, 0.0, 1.0), (0.043, 1.0, 0.5), (0.2, 1.0, 1.2)):
        robot.move_to(np.array([x, y, z, yaw, grip]), s)
    text = agent.perceive("lifted").description
    lines = text.splitlines()
    width_m = robot.end_effector_state().gripper_width_m
    measured = 1.0 - width_m / MAX_GRIPPER_WIDTH_M
    gripper = next(line for line in lines if line.startswith("Gripper:"))
    assert (
        f"closed (commanded closure 1.00, measured closure {measured:.2f}, finger opening "
        f"{width_m:.3f} m); holding the chip bag 1." in gripper
    ), gripper
    bag = next(line for line in lines if line.startswith("- chip bag 1:"))
    assert bag.endswith(
        "; held in the gripper: size from before the grasp, pose following the hand."
    )
    held = [line for line in lines if line.startswith("Held ")]
    assert len(held) == 1, text
    bottom_m = float(robot.ground_truth_object_poses()["chip bag 1"].position_m[2])
    below_m = float(robot.end_effector_state().position_m[2]) - bottom_m
    stated = re.match(
        r"Held chip bag 1: its bottom is ([\d.]+) m below the end effector point", held[0]
    )
    assert stated is not None, held
    assert float(stated.group(1)) == pytest.approx(below_m, abs=0.005), held
    assert "Moving parts" not in text
