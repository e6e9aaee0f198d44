"""The rule-based generator's DMPs do what their geometry says once rolled out."""

from __future__ import annotations

import numpy as np
import pytest
from scenes import banana_scene, obj, scene

from langmp.constants import GRIPPER, Z
from langmp.dmp import CartesianDMP
from langmp.perception.scene import SceneState
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator import GenerationRequest, SequenceRequest
from langmp.policy.rule_based.decomposer import compile_task
from langmp.policy.rule_based.fitting import fit_motion
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.policy.rule_based.motions.context import arm_state
from langmp.policy.subtask import parse_and_validate
from langmp.safety import check_trajectory
from langmp.sim.assets.panda import PANDA_TABLETOP_ENVELOPE
from langmp.trajectory import CartesianTrajectory

DMP = CartesianDMP()


def _roll(text: str, state: SceneState, attempt: int = 0) -> CartesianTrajectory:
    subtask = parse_and_validate(text, state)
    request = GenerationRequest(subtask, "task", state, "", "", feedback=("again",) * attempt)
    plan = RuleBasedGenerator(DMP).generate(request)
    return rollout_plan(plan, state, state.end_effector.pose, DMP, 100.0).trajectory


def test_grasp_descends_from_above_and_closes_at_the_bottom() -> None:
    state = banana_scene()
    banana = state.get("banana")
    traj = _roll("GRASP(banana)", state)
    p = traj.positions
    end = p[-1]
    assert np.linalg.norm(end[:2] - banana.position_m[:2]) < 0.002
    assert abs(end[Z] - banana.position_m[2]) < 0.005
    assert end[GRIPPER] > 0.99
    near = np.linalg.norm(p[:, :2] - banana.position_m[:2], axis=1) < 0.01
    first_close = int(np.argmax(p[:, GRIPPER] > 0.05))
    assert abs(p[first_close, Z] - end[Z]) < 0.01, "gripper started closing above the object"
    # approach from above: within 3 cm of the banana horizontally only when at or above 6 cm,
    # or in the final descent
    approach = (np.linalg.norm(p[:, :2] - banana.position_m[:2], axis=1) > 0.03) & (p[:, Z] < 0.06)
    assert not np.any(approach[: int(np.argmax(near))])


def test_place_lifts_over_the_obstacle_on_the_way() -> None:
    base = banana_scene()
    banana = base.get("banana")
    grasp = fit_motion(parse_and_validate("GRASP(banana)", base), base, arm_state(base), DMP)
    held = scene(*base.objects, pose=tuple(grasp.end_state.pose), held="banana")
    traj = _roll("PLACE(banana) TO (plate)", held)
    p = traj.positions
    bottle = held.get("bottle")
    hang = float(held.end_effector.pose[Z] - (banana.position_m[2] - banana.extent_m[2] / 2))
    over = np.linalg.norm(p[:, :2] - bottle.position_m[:2], axis=1) < 0.033 + 0.09 + 0.02
    assert np.any(over)
    assert np.min(p[over, Z] - hang) > bottle.top_height_m + 0.03
    plate = held.get("plate")
    opened = int(np.argmax(p[:, GRIPPER] < 0.95))
    assert np.linalg.norm(p[opened, :2] - plate.position_m[:2]) < 0.01
    assert p[opened, Z] - hang < plate.top_height_m + 0.02, "released too high above the plate"
    assert p[-1, GRIPPER] < 0.01


def test_wipe_circles_on_the_plate_in_contact() -> None:
    base = scene(
        obj("sponge", (0.45, 0.2), (0.09, 0.06, 0.03), 0.0),
        obj("plate", (0.6, -0.1), (0.22, 0.22, 0.015), None),
        pose=(0.6, -0.1, 0.07, 0.0, 1.0),
        held="sponge",
    )
    sponge = base.objects[0]
    # put the held sponge under the gripper, as perception reports it while carrying
    moved = obj("sponge", (0.6, -0.1), (0.09, 0.06, 0.03), 0.0)
    moved = type(moved)(
        **{**moved.__dict__, "position_m": np.array([0.6, -0.1, 0.07 - 0.015 + 0.015])}
    )
    state = scene(moved, base.objects[1], pose=(0.6, -0.1, 0.07, 0.0, 1.0), held="sponge")
    assert sponge.name == "sponge"
    traj = _roll("WIPE(plate)", state)
    p = traj.positions
    hang = 0.07 - (moved.position_m[2] - 0.015)
    low = p[:, Z] - hang < 0.015 + 0.004
    center = state.get("plate").position_m[:2]
    offsets = p[low, :2] - center
    radius = np.linalg.norm(offsets, axis=1)
    angles = np.unwrap(np.arctan2(offsets[:, 1], offsets[:, 0]))
    assert low.sum() > 100
    assert np.median(radius) > 0.025 and radius.max() < 0.11
    assert angles.max() - angles.min() > 1.5 * np.pi, "did not go around the plate"
    assert p[-1, GRIPPER] > 0.99, "the sponge was dropped"


KITCHEN = scene(
    obj("sponge", (0.45, 0.2), (0.09, 0.06, 0.03), 0.4),
    obj("plate", (0.6, -0.15), (0.22, 0.22, 0.015), None),
    obj("mug", (0.4, -0.2), (0.08, 0.08, 0.09), None),
    obj("spoon", (0.6, 0.15), (0.15, 0.035, 0.012), 0.5),
    obj("button", (0.35, 0.3), (0.04, 0.04, 0.02), None),
    obj("marker", (0.5, 0.0), (0.018, 0.018, 0.13), None),
    obj("bottle", (0.7, 0.0), (0.065, 0.065, 0.2), None),
    obj("handle", (0.7, 0.25), (0.1, 0.03, 0.03), 0.0),
)


@pytest.mark.parametrize(
    "task",
    [
        "put the sponge on the plate",
        "knock over the bottle",
        "push the mug to the left",
        "push the sponge towards the plate",
        "slide the sponge forward",
        "press the button",
        "stir the mug with the spoon",
        "draw a triangle on the plate",
        "put the spoon to the right of the plate",
        "open the handle",
        "close the mug",
    ],
)
def test_every_verb_gives_safe_dmps_ending_at_their_goals(task: str) -> None:
    generator = RuleBasedGenerator(DMP)
    plans = generator.generate_sequence(SequenceRequest(task, KITCHEN, "", ""))
    assert len(plans) == len(compile_task(task, KITCHEN))
    start = KITCHEN.end_effector.pose
    for plan in plans:
        rolled = rollout_plan(plan, KITCHEN, start, DMP, 100.0)
        report = check_trajectory(rolled.trajectory, PANDA_TABLETOP_ENVELOPE, start)
        assert report.ok, f"{plan.label}: {report.summary()}"
        np.testing.assert_allclose(
            rolled.trajectory.positions[-1, :4], rolled.parameters.goal, atol=0.002
        )
        start = rolled.trajectory.positions[-1]


def test_feedback_makes_the_grasp_lower() -> None:
    state = banana_scene()
    first = _roll("GRASP(banana)", state).positions[-1, Z]
    again = _roll("GRASP(banana)", state, attempt=1).positions[-1, Z]
    assert again < first - 0.003
