"""The held object's place relative to the end effector point, stated in the scene text from
the perceived grasp, checked against the simulator's truth."""

from __future__ import annotations

import re

import numpy as np
import pytest

from langmp.dmp import CartesianDMP
from langmp.perception import describe_scene, perceive
from langmp.perception.describe import describe_held_geometry
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator import SequenceRequest
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.robot import EndEffectorState
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene

_HELD = re.compile(
    r"Held (?P<name>[\w ]+): its bottom is (?P<bottom>[\d.]+) m (?P<bw>above|below) the end "
    r"effector point and its top (?P<top>[\d.]+) m (?P<tw>above|below) it"
)


def _offsets(text: str) -> tuple[float, float]:
    found = _HELD.search(text)
    assert found is not None, text
    bottom = float(found["bottom"]) * (1 if found["bw"] == "above" else -1)
    top = float(found["top"]) * (1 if found["tw"] == "above" else -1)
    return bottom, top


def _state(held: str | None, tcp_z_m: float) -> SceneState:
    sponge = SceneObject(
        "sponge",
        "sponge",
        np.array([0.5, 0.0, 0.10]),
        0.115,
        np.array([0.09, 0.06, 0.03]),
        0.0,
        300,
    )
    pose = np.array([0.49, 0.0, tcp_z_m, 0.0, 1.0])
    return SceneState((sponge,), EndEffectorState(pose, np.zeros(5), 0.06, 1.0), held)


def test_the_held_objects_bottom_and_top_are_given_from_the_end_effector_point() -> None:
    text = describe_scene(_state("sponge", 0.106))
    bottom, top = _offsets(text)
    assert bottom == pytest.approx(-0.021) and top == pytest.approx(0.009)
    assert "(dx 0.010, dy 0.000) m" in text
    assert describe_held_geometry(_state(None, 0.106)) is None
    assert "Held" not in describe_scene(_state(None, 0.106))


@pytest.mark.slow
def test_after_a_real_grasp_the_stated_bottom_is_the_true_one() -> None:
    spec = get_scene("pick-and-place", 0)
    robot = SimRobot(spec)
    observation = robot.observe()
    state = perceive(observation.frames["front"], observation.end_effector)
    grasp, _place = RuleBasedGenerator().generate_sequence(
        SequenceRequest("put the cube on the plate", state, "", "")
    )
    robot.execute(
        rollout_plan(grasp, state, observation.end_effector.pose, CartesianDMP(), 100.0).trajectory
    )
    observation = robot.observe()
    state = perceive(observation.frames["front"], observation.end_effector)
    assert state.held_object == "box"
    bottom, top = _offsets(describe_scene(state))
    bottom_z = float(robot.ground_truth_object_poses()["cube"].position_m[2])  # root at bottom
    height_m = 0.05
    tcp_z = float(observation.end_effector.position_m[2])
    assert bottom == pytest.approx(bottom_z - tcp_z, abs=0.004)
    assert top == pytest.approx(bottom_z + height_m - tcp_z, abs=0.004)
