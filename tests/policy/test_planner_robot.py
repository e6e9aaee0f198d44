"""The rule-based planner reads the robot's description, and refuses DMP fits that miss."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scenes import obj, scene

from langmp.constants import Z
from langmp.dmp import CartesianDMP, DMPParameters, cartesian_rollout
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.goal import goal_for
from langmp.policy.rule_based.fit_check import WAYPOINT_TOLERANCE_M
from langmp.policy.rule_based.fitting import fit_motion
from langmp.policy.rule_based.motions.context import arm_state, min_safe_height_m
from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
from langmp.policy.subtask import parse_and_validate
from langmp.robot import RobotDescription, ToolGeometry
from langmp.safety import SafetyEnvelope

DMP = CartesianDMP()
LOW_TABLE_M = -0.2
LOW_TABLE = RobotDescription(
    name="arm 0.2 m above its table",
    envelope=SafetyEnvelope(table_height_m=LOW_TABLE_M),
    table_height_m=LOW_TABLE_M,
)
SMALL_GRIPPER = RobotDescription(
    name="5 cm gripper", envelope=SafetyEnvelope(), tool=ToolGeometry(max_opening_m=0.05)
)


def _on_table(o: SceneObject, table_m: float) -> SceneObject:
    lifted = o.position_m + np.array([0.0, 0.0, table_m])
    return replace(o, position_m=lifted, top_height_m=o.top_height_m + table_m)


def _rolled(text: str, state: SceneState, robot: RobotDescription) -> np.ndarray:
    subtask = parse_and_validate(text, state)
    plan = fit_motion(subtask, state, arm_state(state), DMP, robot=robot).plan
    goal = goal_for(state, plan.goal_object, plan.dz_m, plan.dyaw_rad)
    parameters = DMPParameters(plan.weights, goal, plan.duration_s)
    return cartesian_rollout(parameters, state.end_effector.pose, DMP, n_samples=801).positions


def test_a_6_cm_object_is_refused_by_a_5_cm_gripper_and_taken_by_the_default() -> None:
    state = scene(obj("can", (0.5, 0.1), (0.06, 0.06, 0.08), None))
    with pytest.raises(PlanningError, match=r"can is 0.060 m across.*0.050 m opening"):
        _rolled("GRASP(can)", state, SMALL_GRIPPER)
    assert _rolled("GRASP(can)", state, TABLETOP_DESCRIPTION)[-1, Z] > 0.0


def test_heights_follow_a_table_below_the_base() -> None:
    objects = (
        obj("cup", (0.5, 0.15), (0.05, 0.05, 0.08), None),
        obj("plate", (0.5, -0.2), (0.2, 0.2, 0.015), None),
    )
    high = scene(*objects, pose=(0.4, 0.0, 0.3, 0.0, 0.0))
    low = scene(*(_on_table(o, LOW_TABLE_M) for o in objects), pose=(0.4, 0.0, 0.1, 0.0, 0.0))
    grasp_high = _rolled("GRASP(cup)", high, TABLETOP_DESCRIPTION)
    grasp_low = _rolled("GRASP(cup)", low, LOW_TABLE)
    assert grasp_low[-1, Z] == pytest.approx(grasp_high[-1, Z] + LOW_TABLE_M, abs=0.003)
    assert grasp_low[:, Z].min() >= min_safe_height_m(LOW_TABLE.envelope) - 1e-3
    # placed beside the plate: released just above the low table, not 0.2 m above it
    held = scene(*low.objects, pose=tuple(grasp_low[-1]), held="cup")
    beside = _rolled("PLACE_RIGHT_OF(cup) TO (plate)", held, LOW_TABLE)
    hang = float(grasp_low[-1, Z] - (LOW_TABLE_M))
    assert beside[:, Z].min() - hang < LOW_TABLE_M + 0.03
    # the default robot's floor is 0.2 m higher: it would stop far above the cup
    assert _rolled("GRASP(cup)", low, TABLETOP_DESCRIPTION)[-1, Z] > grasp_low[-1, Z] + 0.15


def _long_carry(y_m: float) -> SceneState:
    cup = obj("cup", (0.45, y_m), (0.06, 0.06, 0.08), None)
    bowl = obj("bowl", (0.45, -y_m), (0.15, 0.15, 0.05), None)
    bottle = obj("bottle", (0.45, 0.0), (0.065, 0.065, 0.2), None)
    return scene(cup, bowl, bottle, pose=(0.45, y_m, 0.05, 0.0, 1.0), held="cup")


@pytest.mark.parametrize("y_m", [0.3, 0.35, 0.45])
def test_a_long_carry_meets_the_tolerance(y_m: float) -> None:
    state = _long_carry(y_m)
    subtask = parse_and_validate("PLACE(cup) TO (bowl)", state)
    motion = fit_motion(subtask, state, arm_state(state), DMP)
    assert motion.check.ok
    rolled = _rolled(subtask.text, state, TABLETOP_DESCRIPTION)
    for index, _, tolerance in motion.path.marks:
        miss = np.linalg.norm(rolled[:, :3] - motion.path.poses[index, :3], axis=1).min()
        assert miss <= tolerance + 1e-3
    assert np.linalg.norm(rolled[-1, :3] - motion.path.end[:3]) <= WAYPOINT_TOLERANCE_M
    over = np.linalg.norm(rolled[:, :2] - [0.45, 0.0], axis=1) < 0.05 + 0.043
    assert rolled[over, Z].min() - (0.05 - 0.0) > 0.2  # the cup's bottom clears the bottle


def test_a_dmp_too_weak_for_its_path_is_refused_with_the_waypoint_and_the_miss() -> None:
    weak = CartesianDMP(weight_bounds=(0.02, 0.02, 0.02, 3.14, 1.0))
    state = _long_carry(0.35)
    subtask = parse_and_validate("PLACE(cup) TO (bowl)", state)
    with pytest.raises(PlanningError, match=r"misses its path: .*\d+ mm"):
        fit_motion(subtask, state, arm_state(state), weak)


def test_the_default_description_is_the_simulated_tabletop() -> None:
    """The planner's MuJoCo-free default must plan for the robot ``langmp run`` builds."""
    from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
    from langmp.sim import SceneSpec, SimRobot

    with SimRobot(SceneSpec(objects=())) as robot:
        real = robot.description
    assert TABLETOP_DESCRIPTION.name == real.name
    assert TABLETOP_DESCRIPTION.tool == real.tool
    assert TABLETOP_DESCRIPTION.table_height_m == real.table_height_m
    assert TABLETOP_DESCRIPTION.table_center_xy_m == real.table_center_xy_m
    assert TABLETOP_DESCRIPTION.table_size_xy_m == real.table_size_xy_m
    assert TABLETOP_DESCRIPTION.envelope.floor_m == real.envelope.floor_m


@pytest.mark.parametrize(
    ("text", "release_xy"),
    [("PLACE(cup) TO (table)", (0.4, 0.0)), ("PLACE_LEFT_OF(cup) TO (table)", (0.4, 0.375))],
)
def test_a_place_on_the_table_is_released_at_the_described_tables_center_or_side(
    text: str, release_xy: tuple[float, float]
) -> None:
    """The table is no object: the release point comes from the robot's description, and the
    goal is anchored to the held object (the path ends back above where it was lifted)."""
    state = scene(
        obj("cup", (0.5, 0.15), (0.06, 0.06, 0.08), None),
        pose=(0.5, 0.15, 0.05, 0.0, 1.0),
        held="cup",
    )
    motion = fit_motion(parse_and_validate(text, state), state, arm_state(state), DMP)
    assert motion.check.ok
    assert motion.plan.goal_object == "cup"
    (opened,) = motion.path.events
    assert opened.closure < 0.5
    at = motion.path.poses[np.searchsorted(motion.path.times_s, opened.time_s, "right") - 1]
    assert np.linalg.norm(at[:2] - release_xy) < 0.01
    assert at[Z] < 0.08


def test_near_a_tall_object_the_hand_is_kept_off_it() -> None:
    """Set down on the side facing the gripper, the apple would put the hand (long across the
    fingers, along y at yaw 0) against the bottle: "near" turns to a side the hand clears."""
    apple = obj("apple", (0.62, -0.22), (0.075, 0.075, 0.075), None)
    bottle = obj("bottle", (0.61, 0.18), (0.065, 0.065, 0.2), None)
    state = scene(apple, bottle, pose=(0.62, -0.22, 0.0375, 0.0, 1.0), held="apple")
    motion = fit_motion(
        parse_and_validate("PLACE_NEAR(apple) TO (bottle)", state), state, arm_state(state), DMP
    )
    (opened,) = motion.path.events
    at = motion.path.poses[np.searchsorted(motion.path.times_s, opened.time_s, "right") - 1]
    assert abs(at[0] - 0.61) > 0.065 / 2 + 0.03
    assert np.linalg.norm(at[:2] - [0.61, 0.18]) < 0.12
