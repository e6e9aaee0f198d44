"""The mechanism rows' checkers pass the expert's way of working each mechanism and fail the
plausible wrong ones: a plug pulled too little or sideways, a tissue barely lifted or dragged
across its slot, a cap lifted unturned or turned the tightening way."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest
from experts import CLOSED, OPEN, across_yaw, episode, go, pick, subtask, xy

from langmp.checkers.base import CheckResult, ProblemKind
from langmp.dmp import CartesianDMP
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.rule_based.fitting import fit_motion
from langmp.policy.rule_based.grammar.lexicon import Verb
from langmp.policy.rule_based.grammar.parser import parse_instruction
from langmp.policy.rule_based.motions.context import ArmState
from langmp.policy.subtask import Action, Subtask
from langmp.robot import EndEffectorState
from langmp.sim import SimRobot
from langmp.sim.objects import CAP_UNSCREW_RAD, get_kind
from langmp.sim.scene_spec import SceneSpec
from langmp.tasks.suite import get_task
from langmp.tasks.table_one.mechanisms import BOTTLE, CHARGER, TISSUE

pytestmark = pytest.mark.slow  # minutes of simulation each: `make test-slow`

SEED = 1
PLUG_GRASP_Z_M = 0.05
"""Across the plug, 2 cm above the socket's rim (the fingertips reach 9 mm lower)."""
TISSUE_GRASP_Z_M = 0.11
"""Across the sheet, 5 cm above the dispenser's top where it sticks out of the slot."""
CAP_GRASP_Z_M = get_kind("capped bottle").size_m[2] - 0.006
TURN_FROM_AZIMUTH_RAD = (-1.8, 1.8)
"""The wrist's yaw range about the arm's azimuth, inside the Panda's (-1.96, 3.53)."""


def _kinds(result: CheckResult) -> set[ProblemKind]:
    return {p.kind for p in result.problems}


def _fails_with(result: CheckResult, kind: ProblemKind) -> None:
    assert not result.success, result.details
    assert kind in _kinds(result), result.details


# -- unplug the charger --------------------------------------------------------------------------


def _plug(lift_m: float, sideways_m: float = 0.0):
    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        at = xy(robot, CHARGER)
        yaw = across_yaw(robot, CHARGER)
        pick(robot, at, PLUG_GRASP_Z_M, yaw, lift_to_m=PLUG_GRASP_Z_M + lift_m)
        x, y = at + np.array([sideways_m, 0.0])
        z = PLUG_GRASP_Z_M + lift_m
        go(robot, x, y, z, yaw, CLOSED, 1.0)
        go(robot, x, y, z, yaw, OPEN, 0.4)
        go(robot, x, y, 0.2, yaw, OPEN, 0.8)

    return motion


def test_unplugging_passes_and_a_short_or_sideways_pull_does_not() -> None:
    result = episode("unplug-charger", SEED, _plug(0.06))
    assert result.success, result.details
    _fails_with(episode("unplug-charger", SEED, _plug(0.012)), ProblemKind.NOT_DONE)
    _fails_with(episode("unplug-charger", SEED, _plug(0.0, sideways_m=-0.06)), ProblemKind.NOT_DONE)


# -- take out the tissue from the dispenser ------------------------------------------------------


def _tissue(lift_to_m: float, across_m: float = 0.0):
    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        at = xy(robot, TISSUE)
        yaw = across_yaw(robot, TISSUE)
        if not across_m:
            pick(robot, at, TISSUE_GRASP_Z_M, yaw, lift_to_m=lift_to_m)
            return
        pick(robot, at, TISSUE_GRASP_Z_M, yaw, lift_to_m=TISSUE_GRASP_Z_M + 0.01)
        heading = robot.ground_truth_object_poses()[TISSUE].yaw_rad + np.pi / 2
        x, y = at + across_m * np.array([np.cos(heading), np.sin(heading)])
        go(robot, x, y, TISSUE_GRASP_Z_M + 0.01, yaw, CLOSED, 1.2)

    return motion


def test_taking_the_tissue_out_passes_and_a_short_pull_or_a_drag_across_the_slot_fails() -> None:
    result = episode("take-out-tissue", SEED, _tissue(0.24))
    assert result.success, result.details
    _fails_with(episode("take-out-tissue", SEED, _tissue(0.16)), ProblemKind.NOT_LIFTED)
    _fails_with(
        episode("take-out-tissue", SEED, _tissue(0.0, across_m=0.05)), ProblemKind.NOT_LIFTED
    )


# -- open the bottle cap -------------------------------------------------------------------------


def _twist(robot: SimRobot, turns: int, direction: float = 1.0, span: float = 1.0) -> None:
    """Regrasp the cap ``turns`` times, each turning it ``span`` of the way across the wrist's
    range (counter-clockwise, or clockwise for ``direction`` -1), then lift it 4 cm."""
    subtask(robot, "OPEN")
    x, y = (float(v) for v in xy(robot, BOTTLE))
    azimuth = float(np.arctan2(y, x))
    low, high = (azimuth + a for a in TURN_FROM_AZIMUTH_RAD)
    begin, end = (low, low + span * (high - low))
    if direction < 0:
        begin, end = end, begin
    middle = (begin + end) / 2  # a move turns the short way round: half turns at most
    go(robot, x, y, CAP_GRASP_Z_M + 0.05, begin, OPEN, 1.5)
    go(robot, x, y, CAP_GRASP_Z_M, begin, OPEN, 0.6)
    for k in range(turns):
        if k:
            go(robot, x, y, CAP_GRASP_Z_M, end, OPEN, 0.4)
            go(robot, x, y, CAP_GRASP_Z_M, middle, OPEN, 1.2)
            go(robot, x, y, CAP_GRASP_Z_M, begin, OPEN, 1.2)
        go(robot, x, y, CAP_GRASP_Z_M, begin, CLOSED, 0.4)
        go(robot, x, y, CAP_GRASP_Z_M, middle, CLOSED, 1.2)
        go(robot, x, y, CAP_GRASP_Z_M, end, CLOSED, 1.2)
    here = end if turns else begin
    go(robot, x, y, CAP_GRASP_Z_M, here, CLOSED, 0.4)
    robot.hold(0.2)
    go(robot, x, y, CAP_GRASP_Z_M + 0.04, here, CLOSED, 0.8)


def test_unscrewing_the_cap_passes_and_lifting_it_unturned_or_tightening_it_fails() -> None:
    def expert(robot: SimRobot, scene: SceneSpec) -> None:
        _twist(robot, 2)
        assert robot.ground_truth_joint_value(f"{BOTTLE}/cap_hinge") >= CAP_UNSCREW_RAD

    result = episode("open-bottle-cap", SEED, expert)
    assert result.success, result.details
    unturned = episode("open-bottle-cap", SEED, lambda r, s: _twist(r, 0))
    _fails_with(unturned, ProblemKind.NOT_DONE)
    assert unturned.metrics[f"{BOTTLE}/cap_slide"] < 0.005
    tightened = episode(
        "open-bottle-cap", SEED, lambda r, s: _twist(r, 1, direction=-1.0, span=0.5)
    )
    _fails_with(tightened, ProblemKind.NOT_DONE)
    assert tightened.metrics[f"{BOTTLE}/cap_hinge"] < 0.1
    assert tightened.metrics[f"{BOTTLE}/cap_slide"] < 0.005


@pytest.mark.parametrize("task", ["unplug-charger", "take-out-tissue", "open-bottle-cap"])
def test_each_seed_draws_its_own_layout(task: str) -> None:
    scenes = [get_task(task).scene(seed) for seed in (0, 1, 0)]
    assert scenes[0] == scenes[2]
    assert scenes[0] != scenes[1]


def test_the_planner_takes_the_tissue_not_its_source_and_refuses_to_unscrew_with_a_reason() -> None:
    for text in ("take out the tissue from the dispenser", "take the tissue out of the box"):
        (intent,) = parse_instruction(text)
        assert (intent.verb, intent.obj and intent.obj.words) == (Verb.PICK, ("tissue",))
    bottle = SceneObject(
        "capped bottle", "capped bottle", np.array([0.5, 0.0, 0.1]), 0.2, np.full(3, 0.065), None, 1
    )
    pose = np.array([0.5, 0.0, 0.17, 0.0, 1.0])
    scene = SceneState((bottle,), EndEffectorState(pose, np.zeros(5), 0.05, 1.0), bottle.name)
    with pytest.raises(PlanningError, match="cannot unscrew a cap"):
        fit_motion(
            Subtask(Action.OPEN, bottle.name),
            scene,
            ArmState(pose, bottle.name, 0.07),
            CartesianDMP(),
        )
