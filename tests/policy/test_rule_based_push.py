"""The rule-based planner's pushes: a way along the table is a push, not a lift; the hand's
narrow side faces the push, its fingertips low, and it rises only to pass its wrist over a can's
top edge (which, pressed down, tips it)."""

from __future__ import annotations

import numpy as np
import pytest
from scenes import obj, scene

from langmp.constants import YAW, Z
from langmp.dmp import CartesianDMP
from langmp.errors import PlanningError
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator import GenerationRequest
from langmp.policy.rule_based.decomposer import compile_task
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.policy.subtask import parse_and_validate

DMP = CartesianDMP()
TABLE = scene(
    obj("can", (0.45, 0.1), (0.066, 0.066, 0.115), None),
    obj("cube", (0.6, -0.15), (0.05, 0.05, 0.05), 0.3),
    obj("pan", (0.5, -0.1), (0.36, 0.2, 0.045), 0.0),
)


def test_moving_an_object_a_way_pushes_it_there_and_moving_it_alone_lifts_it() -> None:
    assert [s.text for s in compile_task("move the pan to the left", TABLE)] == ["PUSH_LEFT(pan)"]
    assert [s.text for s in compile_task("move the cube", TABLE)] == ["GRASP(cube)", "LIFT(cube)"]


def _push_samples(text: str) -> np.ndarray:
    """The rolled-out samples of a push while the fingertips are within 6 cm of the table."""
    subtask = parse_and_validate(text, TABLE)
    plan = RuleBasedGenerator(DMP).generate(GenerationRequest(subtask, "task", TABLE, "", ""))
    p = rollout_plan(plan, TABLE, TABLE.end_effector.pose, DMP, 100.0).trajectory.positions
    return p[p[:, Z] < 0.06]


def test_a_push_faces_the_hands_narrow_side_forward_and_stays_low() -> None:
    low = _push_samples("PUSH_RIGHT(cube)")
    assert len(low) > 0
    # the hand's x (its narrow side) along -y: yaw +-pi/2
    np.testing.assert_allclose(np.abs(np.sin(low[:, YAW])), 1.0, atol=0.02)
    assert low[:, Z].min() < 0.03  # fingertips about 1 cm over the table, not half way up


def test_a_push_of_a_can_passes_the_wrist_over_its_top_edge() -> None:
    low = _push_samples("PUSH_RIGHT(can)")
    passing = low[np.abs(low[:, 1] - 0.1) < 0.03]  # over where the can stood
    assert len(passing) > 0
    # the wrist's round bottom, 9 cm over the TCP, clears the 11.5 cm can (by 5 mm even where
    # the DMP dips under its path); the palm, from 3.6 cm over the TCP, stays under 9.4 cm,
    # where the can would start to tip
    assert passing[:, Z].min() > 0.115 - 0.09 + 0.005
    assert passing[:, Z].max() < 0.058


def test_a_tall_bottle_is_not_pushed_toward_the_robot() -> None:
    bottle = scene(
        obj("bottle", (0.65, 0.0), (0.065, 0.065, 0.2), None),
        obj("orange", (0.4, 0.0), (0.075, 0.075, 0.07), None),
    )
    subtask = parse_and_validate("PUSH(bottle) TO (orange)", bottle)
    with pytest.raises(PlanningError, match="toward the robot"):
        RuleBasedGenerator(DMP).generate(GenerationRequest(subtask, "task", bottle, "", ""))
