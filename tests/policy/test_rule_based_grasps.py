"""The rule-based planner's grasp choices from what perception reports: a container too wide to
close across is pinched by its rim, a held slice is turned along the slot it goes into, and a
hanging task is refused before anything moves."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scenes import obj, scene

from langmp.constants import GRIPPER, YAW, Z
from langmp.dmp import CartesianDMP
from langmp.errors import PlanningError
from langmp.perception.scene import SceneState
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator import GenerationRequest
from langmp.policy.rule_based.decomposer import compile_task
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.policy.rule_based.grasp import HANG_REFUSAL
from langmp.policy.subtask import parse_and_validate
from langmp.trajectory import CartesianTrajectory

DMP = CartesianDMP()


def _roll(text: str, state: SceneState) -> CartesianTrajectory:
    subtask = parse_and_validate(text, state)
    plan = RuleBasedGenerator(DMP).generate(GenerationRequest(subtask, "task", state, "", ""))
    return rollout_plan(plan, state, state.end_effector.pose, DMP, 100.0).trajectory


def test_a_bowl_wider_than_the_opening_is_pinched_by_its_near_rim_across_the_wall() -> None:
    state = scene(obj("bowl", (0.5, 0.1), (0.16, 0.16, 0.06), None))
    p = _roll("GRASP(bowl)", state).positions
    closing = int(np.argmax(p[:, GRIPPER] > 0.05))
    at = p[closing]
    center = np.array([0.5, 0.1])
    radial = at[:2] - center
    assert 0.07 < np.linalg.norm(radial) < 0.08  # on the rim band, not the middle
    assert np.linalg.norm(at[:2]) < np.linalg.norm(center)  # the side nearer the robot
    assert abs(at[Z] - 0.05) < 0.005
    fingers = np.array([-np.sin(at[YAW]), np.cos(at[YAW])])  # they open along the gripper's y
    assert abs(float(fingers @ radial) / np.linalg.norm(radial)) > 0.99
    assert p[-1, GRIPPER] > 0.99 and p[-1, Z] > at[Z] + 0.04


@pytest.mark.parametrize("bag_yaw", [0.3, 1.4])
def test_a_bag_too_wide_to_close_across_is_pinched_by_the_seam_along_its_top(
    bag_yaw: float,
) -> None:
    state = scene(obj("chip bag", (0.5, -0.1), (0.15, 0.10, 0.045), bag_yaw))
    p = _roll("GRASP(chip bag)", state).positions
    at = p[int(np.argmax(p[:, GRIPPER] > 0.05))]
    assert np.linalg.norm(at[:2] - [0.5, -0.1]) < 0.005  # over the seam, in the middle
    assert abs(at[Z] - (0.045 - 0.002)) < 0.003  # at its top, above the body
    fingers = np.array([-np.sin(at[YAW]), np.cos(at[YAW])])
    across = np.array([-np.sin(bag_yaw), np.cos(bag_yaw)])  # the bag's width
    assert abs(float(fingers @ across)) > 0.99  # closing across the seam, not along it


def test_a_plate_too_wide_to_grasp_is_still_refused() -> None:
    state = scene(obj("plate", (0.5, 0.1), (0.22, 0.22, 0.015), None))
    with pytest.raises(PlanningError, match="wider than the gripper"):
        _roll("GRASP(plate)", state)


@pytest.mark.parametrize("toaster_yaw", [0.0, 1.0, -1.3])
def test_the_held_slice_is_turned_along_the_toaster_slot_and_let_go_above_it(
    toaster_yaw: float,
) -> None:
    bread_yaw = 0.4  # the fingers hold it across its width: its length along the gripper's x
    on_table = obj("bread", (0.4, -0.2), (0.09, 0.025, 0.08), bread_yaw)
    lifted = replace(on_table, position_m=on_table.position_m + np.array([0, 0, 0.16]))
    state = scene(
        obj("toaster", (0.55, 0.1), (0.22, 0.14, 0.16), toaster_yaw),
        lifted,
        pose=(0.4, -0.2, 0.21, bread_yaw, 1.0),  # grasped 3 cm below its top
        held="bread",
    )
    p = _roll("INSERT(bread) TO (toaster)", state).positions
    release = p[int(np.argmax(p[:, GRIPPER] < 0.5))]
    turn = (release[YAW] - toaster_yaw + np.pi / 2) % np.pi - np.pi / 2
    assert abs(turn) < 0.03
    assert np.linalg.norm(release[:2] - [0.55, 0.1]) < 0.005
    over = np.linalg.norm(p[:, :2] - [0.55, 0.1], axis=1) < 0.01
    assert 0.16 + 0.009 < p[over, Z].min() < 0.16 + 0.03  # the fingertips just above the top


def test_hanging_is_refused_before_anything_moves() -> None:
    state = scene(
        obj("shirt", (0.45, -0.15), (0.22, 0.24, 0.08), 0.5),
        obj("hanger", (0.55, 0.2), (0.08, 0.32, 0.35), 1.4),
    )
    with pytest.raises(PlanningError, match="cannot hang") as refused:
        compile_task("hang the shirt", state)
    assert HANG_REFUSAL in str(refused.value)
    with pytest.raises(PlanningError, match="cannot hang"):
        _roll("HANG(shirt) TO (hanger)", scene(*state.objects, held="shirt"))
