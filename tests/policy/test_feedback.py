"""The rule-based planner reacts to the feedback phrases it understands, and only to those."""

from __future__ import annotations

import numpy as np
import pytest
from scenes import banana_scene, obj, scene

from langmp.constants import GRIPPER, Z
from langmp.dmp import CartesianDMP
from langmp.perception.scene import SceneState
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator import GenerationRequest
from langmp.policy.rule_based.feedback import (
    CLEARANCE_STEP_M,
    HEIGHT_STEP_M,
    SHIFT_STEP_M,
    interpret_feedback,
)
from langmp.policy.rule_based.fitting import fit_motion
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.policy.rule_based.motions.context import arm_state
from langmp.policy.subtask import parse_and_validate
from langmp.trajectory import CartesianTrajectory

DMP = CartesianDMP()
H, S, C = HEIGHT_STEP_M, SHIFT_STEP_M, CLEARANCE_STEP_M


@pytest.mark.parametrize(
    ("text", "dz", "shift", "clearance"),
    [
        ("Too high, you missed it.", -H, (0, 0), 0),
        ("the fingers were not low enough", -H, (0, 0), 0),
        ("grasp a bit lower", -H, (0, 0), 0),
        ("too low", H, (0, 0), 0),
        ("you hit the table", H, (0, 0), 0),
        ("You missed it to the left", 0, (0, -S), 0),
        ("the banana ended up too far to the right of the plate", 0, (0, S), 0),
        ("too far forward", 0, (-S, 0), 0),
        ("place it more to the left", 0, (0, S), 0),
        ("move it a bit closer", 0, (-S, 0), 0),
        ("shift it right by 3 cm", 0, (0, -0.03), 0),
        ("further away by 15 mm", 0, (0.015, 0), 0),
        ("the gripper collided with the bottle", 0, (0, 0), C),
        ("you knocked over the can and it fell", 0, (0, 0), C),
        ("bumped into the mug; also too high", -H, (0, 0), C),
    ],
)
def test_phrases_it_understands(
    text: str, dz: float, shift: tuple[float, float], clearance: float
) -> None:
    correction = interpret_feedback([text])
    assert correction.dz_m == pytest.approx(dz)
    np.testing.assert_allclose(correction.shift_xy_m, shift, atol=1e-12)
    assert correction.clearance_m == pytest.approx(clearance)
    assert correction.generic_rounds == 0 and correction.understood


@pytest.mark.parametrize("text", ["again", "the cube missed the plate", "no, not like that"])
def test_anything_else_is_a_generic_retry(text: str) -> None:
    correction = interpret_feedback([text])
    assert (correction.dz_m, correction.shift_xy_m, correction.clearance_m) == (0, (0, 0), 0)
    assert correction.generic_rounds == 1 and "not understood" in correction.note()


def test_rounds_add_up_and_shifts_are_capped() -> None:
    correction = interpret_feedback(["too high", "still too high", "the cube missed the plate"])
    assert correction.dz_m == pytest.approx(-2 * H) and correction.generic_rounds == 1
    assert np.linalg.norm(interpret_feedback(["move it left by 2 m"]).shift) == pytest.approx(0.1)


def _roll(text: str, state: SceneState, *feedback: str) -> CartesianTrajectory:
    subtask = parse_and_validate(text, state)
    request = GenerationRequest(subtask, "task", state, "", "", feedback=feedback)
    plan = RuleBasedGenerator(DMP).generate(request)
    return rollout_plan(plan, state, state.end_effector.pose, DMP, 100.0).trajectory


def _holding_the_banana() -> SceneState:
    base = banana_scene()
    grasp = fit_motion(parse_and_validate("GRASP(banana)", base), base, arm_state(base), DMP)
    return scene(*base.objects, pose=tuple(grasp.end_state.pose), held="banana")


def _release_point(trajectory: CartesianTrajectory) -> np.ndarray:
    p = trajectory.positions
    return p[int(np.argmax(p[:, GRIPPER] < 0.95)), :3]


def _planned_release(state: SceneState, *feedback: str) -> np.ndarray:
    """The path's waypoint where the gripper opens (before the DMP fit)."""
    motion = fit_motion(
        parse_and_validate("PLACE(banana) TO (plate)", state),
        state,
        arm_state(state),
        DMP,
        interpret_feedback(feedback),
    )
    opens = next(e.time_s for e in motion.path.events if e.closure < 0.5)
    return motion.path.poses[int(np.argmin(np.abs(motion.path.times_s - opens))), :3]


def test_the_planner_moves_the_release_the_way_the_feedback_says() -> None:
    held = _holding_the_banana()
    too_left = "it landed too far to the left"
    planned = _planned_release(held, too_left) - _planned_release(held)
    np.testing.assert_allclose(planned, (0.0, -S, 0.0), atol=1e-9)
    planned = _planned_release(held, "you released it too high") - _planned_release(held)
    np.testing.assert_allclose(planned, (0.0, 0.0, -H), atol=1e-9)
    # and the fitted DMP, rolled out, follows within its fit error
    first = _release_point(_roll("PLACE(banana) TO (plate)", held))
    moved = _release_point(_roll("PLACE(banana) TO (plate)", held, too_left)) - first
    assert abs(moved[0]) < 0.004 and -S - 0.008 < moved[1] < -S + 0.008


def test_a_collision_lifts_the_carry_higher_and_a_grasp_feedback_lowers_it() -> None:
    held = _holding_the_banana()
    first = _roll("PLACE(banana) TO (plate)", held).positions[:, Z].max()
    clear = _roll("PLACE(banana) TO (plate)", held, "the banana hit the bottle").positions
    assert clear[:, Z].max() == pytest.approx(first + C, abs=0.01)
    cube = scene(obj("cube", (0.5, 0.1), (0.05, 0.05, 0.05)))
    grasp = _roll("GRASP(cube)", cube).positions[-1, Z]
    deeper = _roll("GRASP(cube)", cube, "too high, the fingers closed above it").positions
    assert deeper[-1, Z] == pytest.approx(grasp - H, abs=0.002)
    higher = _roll("GRASP(cube)", cube, "too low, you hit the table").positions
    assert higher[-1, Z] == pytest.approx(grasp + 2 * H, abs=0.002)  # "too low" + "hit the table"
