"""What the scene text says about a held object is what the simulator holds (issue 22): the
task's scene and seed, grasped and lifted by the experts' motions in real MuJoCo, looked at
through the agent (one frame's perception merged into the last look), compared with the truth
that only the test reads."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import re

import numpy as np
import pytest

from langmp.agent import LMPAgent
from langmp.agent.perceived import Perceived
from langmp.angles import half_turn_near
from langmp.policy import RuleBasedDecomposer, RuleBasedGenerator
from langmp.sim import ObjectSpec, SceneSpec, SimRobot
from langmp.tasks.suite import get_task

OPEN, CLOSED = 0.0, 1.0
pytestmark = pytest.mark.slow

_HELD = re.compile(
    r"Held (?P<name>[\w ]+): its bottom is (?P<most>at most )?(?P<bottom>[\d.]+) m "
    r"(?P<bw>above|below) the end effector point.*? and its top (?P<top>[\d.]+) m "
    r"(?P<tw>above|below) it; its center is offset by \(dx (?P<dx>-?[\d.]+), "
    r"dy (?P<dy>-?[\d.]+)\) m"
)


class Held:
    """The Held line of a description: offsets from the end effector point, in meters."""

    def __init__(self, text: str) -> None:
        found = list(_HELD.finditer(text))
        assert len(found) == 1, text  # one line, for the one held object
        line = found[0]
        self.name = line["name"]
        self.at_most = line["most"] is not None
        self.bottom_m = float(line["bottom"]) * (1 if line["bw"] == "above" else -1)
        self.top_m = float(line["top"]) * (1 if line["tw"] == "above" else -1)
        self.dxy_m = np.array([float(line["dx"]), float(line["dy"])])


def _agent(robot: SimRobot) -> LMPAgent:
    return LMPAgent(robot, RuleBasedDecomposer(), RuleBasedGenerator(), None)


def xy(robot: SimRobot, name: str) -> np.ndarray:
    return np.asarray(robot.ground_truth_object_poses()[name].position_m[:2], dtype=np.float64)


def across_yaw(robot: SimRobot, name: str) -> float:
    """The yaw closing the fingers across the object's width, the wrist's way round (as the
    experts of ``tests/suite`` turn it)."""
    x, y = xy(robot, name)
    return half_turn_near(robot.ground_truth_object_poses()[name].yaw_rad, float(np.arctan2(y, x)))


def go(
    robot: SimRobot, x: float, y: float, z: float, yaw_rad: float, grip: float, s: float
) -> None:
    robot.move_to(np.array([x, y, z, yaw_rad, grip]), s)


def _bottom_z(robot: SimRobot, name: str) -> float:
    """The true bottom of an upright object: its root body stands at its bottom."""
    return float(robot.ground_truth_object_poses()[name].position_m[2])


def _tcp(look: Perceived) -> np.ndarray:
    return look.observation.end_effector.position_m


def _grasp(
    robot: SimRobot, name: str, z_m: float, along_m: float = 0.0
) -> tuple[float, float, float]:
    """Open above ``name`` (``along_m`` off its center along the hand's x), descend, close."""
    yaw = across_yaw(robot, name)
    x, y = xy(robot, name) + along_m * np.array([np.cos(yaw), np.sin(yaw)])
    go(robot, x, y, 0.25, yaw, OPEN, 1.5)
    go(robot, x, y, z_m, yaw, OPEN, 1.0)
    go(robot, x, y, z_m, yaw, CLOSED, 0.5)
    robot.hold(0.3)
    return float(x), float(y), yaw


def test_a_chip_bag_pinched_by_its_fin_is_held() -> None:
    """ "holding nothing" while the bag hung from its 2 mm fin: the fingers stopped 1.9 mm apart,
    under the 3 mm least opening; now they count as stopped short of the command."""
    robot = SimRobot(get_task("pick-left-chip-bag").scene(0))
    agent = _agent(robot)
    agent.perceive("start")
    x, y, yaw = _grasp(robot, "chip bag 1", 0.043)
    go(robot, x, y, 0.2, yaw, CLOSED, 1.2)
    look = agent.perceive("lifted")
    assert _bottom_z(robot, "chip bag 1") > 0.1  # lifted between the fingers
    assert look.scene.held_object == "chip bag 1", look.description
    assert "holding the chip bag 1" in look.description
    held = Held(look.description)
    truth = _bottom_z(robot, "chip bag 1") - float(_tcp(look)[2])
    assert held.bottom_m == pytest.approx(truth, abs=0.005), look.description


def test_an_apple_grasped_in_the_bowl_gets_its_bottom_from_its_own_extent() -> None:
    """Its box in the bowl reaches the table (the walls hide its bottom): until seen clear the
    text bounds the bottom, then it is measured once and stays."""
    robot = SimRobot(get_task("apple-from-bowl-to-table").scene(0))
    agent = _agent(robot)
    agent.perceive("start")
    x, y, yaw = _grasp(robot, "apple", 0.045)
    look = agent.perceive("closed in the bowl")
    held = Held(look.description)
    truth = _bottom_z(robot, "apple") - float(_tcp(look)[2])
    assert held.at_most and held.bottom_m <= truth + 0.002, look.description
    heights = []
    for z in (0.2, 0.25):
        go(robot, x, y, z, yaw, CLOSED, 1.0)
        look = agent.perceive("lifted")
        held = Held(look.description)
        truth = _bottom_z(robot, "apple") - float(_tcp(look)[2])
        assert not held.at_most
        assert held.bottom_m == pytest.approx(truth, abs=0.004), look.description
        heights.append(held.top_m - held.bottom_m)
    assert heights[0] == pytest.approx(heights[1], abs=1e-9)


@pytest.mark.parametrize(
    ("task", "name", "grasp_z_m", "true_height_m"),
    [("unplug-charger", "charger", 0.05, None), ("take-out-tissue", "tissue", 0.11, 0.14)],
)
def test_a_held_objects_size_does_not_change_while_it_is_held(
    task: str, name: str, grasp_z_m: float, true_height_m: float | None
) -> None:
    """The charger grew from 0.080 to 0.220 m as its plug came out (the view of plug and socket
    replaced the grasp's); the tissue from 0.057 (what stuck out of its slot) to 0.133 m."""
    robot = SimRobot(get_task(task).scene(0))
    agent = _agent(robot)
    agent.perceive("start")
    x, y, yaw = _grasp(robot, name, grasp_z_m)
    sizes = []
    for z in (grasp_z_m, grasp_z_m + 0.06, grasp_z_m + 0.13):
        go(robot, x, y, z, yaw, CLOSED, 1.0)
        look = agent.perceive("pulling")
        assert look.scene.held_object == name, look.description
        sizes.append(next(o for o in look.scene.objects if o.name == name).extent_m[2])
    assert max(sizes) - min(sizes) < 0.012, sizes
    if true_height_m is not None:
        assert sizes[-1] == pytest.approx(true_height_m, abs=0.012)


def test_a_can_grasped_under_its_top_and_set_down_never_reaches_below_the_table() -> None:
    """The hand hides a can's top at the grasp: its center was put half its height under the
    top seen then, and its bottom under the table; set down and pressed, the text followed
    the hand further down."""
    can = ObjectSpec("can", "can", (0.5, 0.1))
    robot = SimRobot(SceneSpec((can, ObjectSpec("plate", "plate", (0.55, -0.15)))))
    agent = _agent(robot)
    agent.perceive("start")
    x, y, yaw = _grasp(robot, "can", 0.09)
    looks = [(agent.perceive("closed"), _bottom_z(robot, "can"))]
    go(robot, x, y, 0.2, yaw, CLOSED, 1.0)
    looks.append((agent.perceive("lifted"), _bottom_z(robot, "can")))
    go(robot, x, y, 0.085, yaw, CLOSED, 1.0)
    go(robot, x, y, 0.075, yaw, CLOSED, 0.5)
    looks.append((agent.perceive("pressed on the table"), _bottom_z(robot, "can")))
    for look, truth in looks:
        held = Held(look.description)
        bottom_z = float(_tcp(look)[2]) + held.bottom_m
        assert bottom_z >= -0.001, look.description
        assert bottom_z == pytest.approx(truth, abs=0.006), look.description


def test_an_object_grasped_off_its_center_is_placed_at_its_center() -> None:
    """A banana grasped 5 cm from its middle: its pose is its center, the grasp offset kept."""
    banana = ObjectSpec("banana", "banana", (0.5, 0.15), 0.0)
    robot = SimRobot(SceneSpec((banana, ObjectSpec("orange", "orange", (0.5, -0.15)))))
    agent = _agent(robot)
    agent.perceive("start")
    x, y, yaw = _grasp(robot, "banana", 0.015, along_m=0.05)
    for target in ((x, y, 0.15), (x + 0.05, y - 0.1, 0.2)):
        go(robot, *target, yaw, CLOSED, 1.0)
        look = agent.perceive("carrying")
        obj = next(o for o in look.scene.objects if o.name == "banana")
        pose = robot.ground_truth_object_poses()["banana"]
        assert np.linalg.norm(obj.position_m[:2] - pose.position_m[:2]) < 0.015, look.description
        held = Held(look.description)
        assert np.linalg.norm(held.dxy_m - (pose.position_m[:2] - _tcp(look)[:2])) < 0.015


@pytest.mark.parametrize(
    ("kind", "grasp_z_m"), [("orange", 0.035), ("banana", 0.015), ("chip bag", 0.043)]
)
def test_the_held_line_is_given_once_for_every_held_kind(kind: str, grasp_z_m: float) -> None:
    """Shown for a can, never for a held orange, banana or bag; once, never twice. The first
    look in the hand comes after the lift, as after a grasp-and-lift motion."""
    spec = ObjectSpec(kind, kind, (0.5, 0.1), 0.0)
    robot = SimRobot(SceneSpec((spec, ObjectSpec("can", "can", (0.5, -0.15)))))
    agent = _agent(robot)
    agent.perceive("start")
    x, y, yaw = _grasp(robot, kind, grasp_z_m)
    for z in (0.2, 0.12):
        go(robot, x, y, z, yaw, CLOSED, 1.0)
        look = agent.perceive("held")
        assert f"holding the {kind}." in look.description, look.description
        assert look.description.count("Held ") == 1, look.description
        held = Held(look.description)
        assert held.name == kind
        truth = _bottom_z(robot, kind) - float(_tcp(look)[2])
        assert held.bottom_m == pytest.approx(truth, abs=0.006), look.description
