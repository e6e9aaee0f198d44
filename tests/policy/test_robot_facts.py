"""The robot facts the grounding states (issue 22): measured from the MuJoCo Panda, stated from
the robot's description, and true in the simulator (the hand that hit an apple 4 cm from the
path, the yaw tie that broke the wrist limit, the drawing contact the 15 mm clearance forbade)."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from dataclasses import replace

import mujoco
import numpy as np
import pytest
from numpy.typing import NDArray
from pydantic import ValidationError
from scenes import banana_scene
from vlm_servers import Step, VLMServer, texts_sent

from langmp.angles import half_turn_near
from langmp.constants import CARTESIAN_DOFS, YAW
from langmp.dmp import ORIENTATION_DOFS, CartesianDMP, Orientation
from langmp.models import RetryPolicy, load_model
from langmp.perception import perceive
from langmp.perception.scene import SceneState
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator import GenerationRequest, MotionPlan
from langmp.policy.generator_schema import plan_from_values, schema_for_dmp
from langmp.policy.goal import GoalForm, YawBranch, object_yaw
from langmp.policy.grounding import render_grounding
from langmp.policy.subtask import parse_and_validate
from langmp.policy.vlm_generator import VLMGenerator
from langmp.robot import RobotDescription, ToolGeometry, TrailingLink
from langmp.safety import Limit, check_trajectory
from langmp.sim.reference import circle_trajectory, min_jerk_to
from langmp.sim.robot import SimRobot
from langmp.sim.scene_spec import ObjectSpec, SceneSpec
from langmp.sim.world import GRIPPER_TRACE
from langmp.trajectory import CartesianTrajectory

DMP = CartesianDMP()
FAST = RetryPolicy(max_attempts=2, request_timeout_s=3.0, total_timeout_s=8.0)


@pytest.fixture
def server() -> Iterator[VLMServer]:
    with VLMServer() as running:
        yield running


def _tcp(robot: SimRobot) -> NDArray[np.float64]:
    model, data = robot.world.model, robot.world.data
    return np.asarray(data.site_xpos[model.site("panda_tcp").id], dtype=np.float64)


def _contact_geoms(robot: SimRobot, body: str) -> list[int]:
    model = robot.world.model
    return [
        g
        for g in range(model.ngeom)
        if model.body(model.geom_bodyid[g]).name == body and model.geom_contype[g] != 0
    ]


def _box_extent(robot: SimRobot, geom: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lowest and highest corner (base axes, relative to the TCP) of a box geom."""
    data, size = robot.world.data, robot.world.model.geom_size[geom]
    rotation = data.geom_xmat[geom].reshape(3, 3)
    corners = np.array(
        [
            data.geom_xpos[geom] + rotation @ ((2 * np.array(s) - 1) * size)
            for s in np.ndindex(2, 2, 2)
        ]
    )
    relative = corners - _tcp(robot)
    return relative.min(axis=0), relative.max(axis=0)


def _lowest_point(robot: SimRobot, body: str) -> tuple[float, float]:
    """Where a link's underside is lowest: how far behind the TCP (toward the base) and how
    high above the TCP, over its capsules' ends."""
    model, data = robot.world.model, robot.world.data
    tcp = _tcp(robot)
    toward_base = -tcp[:2] / np.linalg.norm(tcp[:2])
    points = []
    for g in _contact_geoms(robot, body):
        assert model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE
        radius, half = model.geom_size[g][:2]
        axis = data.geom_xmat[g].reshape(3, 3)[:, 2]
        for end in (data.geom_xpos[g] + half * axis, data.geom_xpos[g] - half * axis):
            points.append(
                (float(end[2] - radius - tcp[2]), float((end[:2] - tcp[:2]) @ toward_base))
            )
    underside, behind = min(points)
    return behind, underside


@pytest.fixture(scope="module")
def robot() -> SimRobot:
    return SimRobot(SceneSpec(objects=()))


def test_the_tool_geometry_is_the_mujoco_panda_hands(robot: SimRobot) -> None:
    """At home (yaw 0) the fingers close along base y, so the hand's width is its y extent."""
    tool = robot.description.tool
    low, high = _box_extent(robot, _contact_geoms(robot, "panda_hand")[0])
    assert high[1] - low[1] == pytest.approx(tool.hand_width_m, abs=1e-3)
    assert high[0] - low[0] == pytest.approx(tool.hand_depth_m, abs=1e-3)
    assert high[2] - low[2] == pytest.approx(tool.hand_height_m, abs=1e-3)
    assert low[2] == pytest.approx(tool.palm_above_tcp_m, abs=1e-3)
    pad_low, pad_high = _box_extent(robot, _contact_geoms(robot, "panda_left_finger")[0])
    assert pad_high[1] - pad_low[1] == pytest.approx(tool.finger_thickness_m, abs=1e-3)
    assert pad_high[0] - pad_low[0] == pytest.approx(tool.finger_width_m, abs=1e-3)
    assert -pad_low[2] == pytest.approx(tool.finger_below_tcp_m, abs=1e-3)
    right_low, right_high = _box_extent(robot, _contact_geoms(robot, "panda_right_finger")[0])
    robot.execute(min_jerk_to(robot.end_effector_state().planning_pose, _home_with(0.0)))
    open_span = max(pad_high[1], right_high[1]) - min(pad_low[1], right_low[1])
    assert open_span == pytest.approx(tool.outer_width_m, abs=2e-3)


def _home_with(closure: float) -> NDArray[np.float64]:
    return np.array([0.307, 0.0, 0.487, 0.0, closure])


@pytest.mark.parametrize("pose", [(0.6, 0.2, 0.05, 0.0), (0.3, -0.3, 0.05, 1.0)])
def test_the_trailing_links_ride_where_the_description_says(
    robot: SimRobot, pose: tuple[float, ...]
) -> None:
    """Links 6 and 7 keep their offsets from the hand anywhere; the forearm (link 5) is at
    least as far behind and as high as stated."""
    target = np.array([*pose, 0.0])
    result = robot.execute(min_jerk_to(robot.end_effector_state().planning_pose, target))
    assert result.completed
    links = {link.name.split(" (")[0]: link for link in robot.description.trailing_links}
    for body, link in (("panda_link7", links["link 7"]), ("panda_link6", links["link 6"])):
        behind, underside = _lowest_point(robot, body)
        assert behind == pytest.approx(link.behind_m, abs=0.005), body
        assert underside == pytest.approx(link.underside_above_tcp_m, abs=0.005), body
    behind, underside = _lowest_point(robot, "panda_link5")
    assert behind >= links["link 5"].behind_m - 0.005
    assert underside >= links["link 5"].underside_above_tcp_m - 0.005


def _panda() -> RobotDescription:
    with SimRobot(SceneSpec(objects=())) as sim:
        return sim.description


def test_the_grounding_states_the_descriptions_facts() -> None:
    """Golden: each fact is quoted from the description; another description, another text."""
    panda = _panda()
    text = render_grounding(description=panda)
    assert "box 20 cm long along the closing direction" in text
    assert "5 cm across it and 6 cm high; its underside is\n  5.4 cm above the fingertips" in text
    assert "it reaches 10 cm to\n  either side of the end effector" in text
    assert "Each finger is 1.2 cm thick" in text and "2.2 cm wide across it" in text
    assert "their outsides span 10.4 cm" in text
    assert "link 6: 10 cm thick, 8.8 cm behind the end effector, its underside 16.9 cm" in text
    assert "yaw must stay within [a + -1.96, a + 3.53] rad" in text
    assert "when both are equally near" in text and "it turns counter-clockwise" in text
    assert "Every other object and obstacle must stay untouched" in text
    assert "end effector down to z = 0.010 m" in text and "fingertips are 1 mm above" in text
    assert '"table far-left corner" (x 1.000, y 0.750)' in text
    assert "within x 0.15 to 0.85 m and y -0.55 to 0.55 m" in text
    assert "whichever is closer to its current yaw" not in text

    other = replace(
        panda,
        tool=ToolGeometry(hand_width_m=0.3, finger_thickness_m=0.02, palm_above_tcp_m=0.06),
        trailing_links=(TrailingLink("link 6", 0.12, 0.25, 0.06),),
        envelope=replace(panda.envelope, yaw_from_azimuth_range_rad=(-1.0, 2.0), min_height_m=0.02),
        table_center_xy_m=(0.5, 0.1),
    )
    changed = render_grounding(description=other)
    assert "box 30 cm long" in changed and "reaches 15 cm to" in changed
    assert "underside is\n  6.9 cm above the fingertips" in changed
    assert "Each finger is 2 cm thick" in changed and "outsides span 12 cm" in changed
    assert "link 6: 12 cm thick, 12 cm behind the end effector, its underside 25.9 cm" in changed
    assert "link 7" not in changed
    assert "[a + -1.00, a + 2.00] rad" in changed
    assert "down to z = 0.020 m" in changed and "fingertips are 11 mm above" in changed
    assert '"table center" (x 0.500, y 0.100)' in changed
    no_wrist = replace(other, envelope=replace(other.envelope, yaw_from_azimuth_range_rad=None))
    assert "description gives no range for the wrist" in render_grounding(description=no_wrist)


APPLE_RADIUS_M = 0.0375
APPLE_XY_M = (0.5, 0.08)
"""An apple (7.5 cm across and tall) whose side is 4.25 cm to the left of a path along base x
at y = 0."""


def _pass_by_apple(yaw_rad: float) -> tuple[bool, float]:
    """Whether the hand touched the apple while the fingertips passed 1 cm above the table
    along base x at ``yaw_rad``, and how far the apple moved (m)."""
    scene = SceneSpec(objects=(ObjectSpec("apple", "apple", APPLE_XY_M),))
    with SimRobot(scene) as sim:
        start = sim.ground_truth_object_poses()["apple"].position_m.copy()
        low = 0.01 + sim.description.tool.finger_below_tcp_m
        path = [(0.35, 0.0, 0.15), (0.35, 0.0, low), (0.65, 0.0, low)]
        contacts = []
        for x, y, z in path:
            pose = np.array([x, y, z, yaw_rad, 1.0])
            result = sim.execute(min_jerk_to(sim.end_effector_state().planning_pose, pose, 2.0))
            contacts += [c for c in result.contacts if "apple" in (c.body_a, c.body_b)]
        moved = sim.ground_truth_object_poses()["apple"].position_m - start
        hand = any("panda_hand" in (c.body_a, c.body_b) for c in contacts)
        return hand, float(np.linalg.norm(moved[:2]))


def test_the_hand_hits_an_apple_within_its_stated_reach_and_misses_it_turned() -> None:
    """What the grounding states, in MuJoCo: across the closing direction the hand reaches
    hand_width / 2 = 10 cm, so an apple 4 cm beside the path is hit though the fingers pass
    it; with the hand's long side along the path (yaw 90 degrees) it reaches only 2.5 cm."""
    tool = _panda().tool
    side = APPLE_XY_M[1] - APPLE_RADIUS_M
    assert tool.finger_thickness_m < side < tool.hand_width_m / 2
    hit, moved = _pass_by_apple(0.0)
    assert hit and moved > 0.01
    assert tool.hand_depth_m / 2 < side
    hit, moved = _pass_by_apple(math.pi / 2)
    assert not hit and moved < 0.002


def _perceived(sim: SimRobot) -> SceneState:
    observation = sim.observe()
    return perceive(observation.frames["front"], observation.end_effector)


def _yaw_plan(dyaw_rad: float, branch: YawBranch) -> MotionPlan:
    weights = np.zeros((5, DMP.n_basis))
    return MotionPlan(weights, 0.1, dyaw_rad, 3.0, "can", yaw_branch=branch)


def test_a_quarter_turn_tie_turns_counter_clockwise_inside_the_wrist_range() -> None:
    """The defect: the can at yaw 0 on the robot's left, the hand at yaw 0, dyaw = pi/2 (as
    a model rounds it or not). The tie went to -90 degrees, past the wrist's range there, and
    the envelope refused it; it now turns to +90 degrees, and the arm gets there."""
    scene = SceneSpec(objects=(ObjectSpec("can", "can", (0.45, 0.3)),))
    with SimRobot(scene) as sim:
        state = _perceived(sim)
        start = sim.end_effector_state().planning_pose
        for dyaw in (math.pi / 2, 1.5708, -math.pi / 2):
            plan = _yaw_plan(dyaw, YawBranch.NEAREST)
            anchored = rollout_plan(plan, state, start, DMP, sim.control_rate_hz)
            goal_yaw = float(anchored.parameters.goal[YAW])
            assert goal_yaw == pytest.approx(math.pi / 2 + object_yaw(state.get("can")), abs=0.01)
            report = check_trajectory(anchored.trajectory, sim.description.envelope, start)
            assert report.ok, report.summary()
        result = sim.execute(anchored.trajectory)
        assert result.completed
        assert sim.end_effector_state().yaw_rad == pytest.approx(goal_yaw, abs=0.05)


def test_yaw_branch_as_given_takes_the_model_s_turn() -> None:
    """With "as_given" the goal yaw is the anchor's yaw + dyaw exactly: -90 degrees there is
    outside the wrist's range, and the envelope says so by name."""
    scene = SceneSpec(objects=(ObjectSpec("can", "can", (0.45, 0.3)),))
    with SimRobot(scene) as sim:
        state = _perceived(sim)
        start = sim.end_effector_state().planning_pose
        can_yaw = object_yaw(state.get("can"))
        given = rollout_plan(
            _yaw_plan(-math.pi / 2 - can_yaw, YawBranch.AS_GIVEN), state, start, DMP, 100.0
        )
        assert float(given.parameters.goal[YAW]) == pytest.approx(-math.pi / 2)
        report = check_trajectory(given.trajectory, sim.description.envelope, start)
        assert {v.limit for v in report.violations} == {Limit.WRIST_YAW}
    assert half_turn_near(math.pi / 2, 0.0) == pytest.approx(math.pi / 2)
    assert half_turn_near(-math.pi / 2 + 0.004, 0.0) == pytest.approx(math.pi / 2 + 0.004)
    assert half_turn_near(-math.pi / 2 + 0.006, 0.0) == pytest.approx(-math.pi / 2 + 0.006)


def _circle_at(z_m: float) -> CartesianTrajectory:
    """A closed gripper's 4 cm circle at TCP height ``z_m`` (the closure column set to 1)."""
    circle, _ = circle_trajectory((0.5, 0.0, z_m), 0.04, 0.05, 1.0)
    positions = circle.positions.copy()
    positions[:, 4] = 1.0
    return replace(circle, positions=positions)


def test_a_drawing_contact_at_the_stated_height_marks_the_table_and_lower_is_refused() -> None:
    """The grounding's drawing contact: the closed gripper at the envelope's floor traces the
    table (the gripper-circle task's ink); 1 mm lower the envelope refuses the motion."""
    with SimRobot(SceneSpec(objects=())) as sim:
        description = sim.description
        floor = description.envelope.floor_m
        assert 0.0 <= description.drawing_gap_m <= 0.0015
        circle = _circle_at(floor)
        start = np.array([*circle.positions[0, :4], 1.0])
        above = start.copy()
        above[2] += 0.05
        sim.execute(min_jerk_to(sim.end_effector_state().planning_pose, above, 2.0))
        sim.execute(min_jerk_to(sim.end_effector_state().planning_pose, start, 2.0))
        result = sim.execute(circle)
        assert result.completed, result.aborted_reason
        trace = sim.ground_truth_traces().get(GRIPPER_TRACE)
        assert trace is not None and len(trace) > 50
        lower = check_trajectory(_circle_at(floor - 0.001), description.envelope)
        assert {v.limit for v in lower.violations} == {Limit.HEIGHT_ABOVE_TABLE}


def _reply(**values: object) -> dict[str, object]:
    data: dict[str, object] = {"reasoning": "r", "dz_m": 0.1, "duration_s": 3.0}
    data.update({f"{dof}_weights": [0.0] * DMP.n_basis for dof in CARTESIAN_DOFS})
    data.update(values)
    return data


def test_a_rounded_pi_is_read_as_pi_and_a_larger_angle_is_still_refused() -> None:
    """The schema refused dyaw_rad = -3.142 (pi rounded to 3 decimals); it is now -pi (not
    wrapped a full turn: with yaw_branch "as_given" that would turn the wrist the other way).
    A rotation vector of norm 3.142 is the same rotation the short way round."""
    schema = schema_for_dmp(DMP)
    assert schema.model_validate(_reply(dyaw_rad=-3.142)).model_dump()["dyaw_rad"] == -math.pi
    assert schema.model_validate(_reply(dyaw_rad=3.1416)).model_dump()["dyaw_rad"] == math.pi
    with pytest.raises(ValidationError, match="dyaw_rad"):
        schema.model_validate(_reply(dyaw_rad=-3.2))
    values = _reply(goal_rotation_rad=[-3.142, 0.0, 0.0])
    values.update({f"{name}_weights": [0.0] * DMP.n_basis for name in ORIENTATION_DOFS})
    del values["yaw_weights"]
    quaternion = schema_for_dmp(DMP, GoalForm.PAPER, Orientation.QUATERNION)
    rotation = quaternion.model_validate(values).goal_rotation_rad  # type: ignore[attr-defined]
    assert rotation == [-math.pi, 0.0, 0.0]
    values["goal_rotation_rad"] = [2.2222, 2.2222, 0.0]  # norm 3.1427
    rotation = quaternion.model_validate(values).goal_rotation_rad  # type: ignore[attr-defined]
    norm = math.hypot(2.2222, 2.2222)
    assert rotation == pytest.approx([2.2222 * (1 - 2 * math.pi / norm)] * 2 + [0.0])
    plan = plan_from_values(quaternion.model_validate(values), "can", "TURN(can)")
    assert plan.orientation is not None
    assert schema_for_dmp(DMP).model_json_schema()["properties"]["dyaw_rad"]["minimum"] == -math.pi


def test_the_v2_generator_offers_yaw_branch_and_v1_keeps_its_schema(server: VLMServer) -> None:
    """The model's way to pick the branch: the v2 schema's yaw_branch, read into the plan; the
    v1 prompts keep the schema they were recorded with."""
    server.script(Step(json.dumps(_reply(dyaw_rad=-math.pi / 2, yaw_branch="as_given"))))
    scene = banana_scene()
    request = GenerationRequest(parse_and_validate("GRASP(banana)", scene), "t", scene, "s", "g")
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        plan = VLMGenerator(model, DMP).generate(request)
    assert plan.yaw_branch is YawBranch.AS_GIVEN
    sent = server.received[0]
    assert '"yaw_branch"' in json.dumps(sent.body)
    assert '"as_given"\nturns to exactly' in "\n".join(texts_sent(sent))
    assert "yaw_branch" not in schema_for_dmp(DMP).model_fields
    assert "yaw_branch" in schema_for_dmp(DMP, yaw_choice=True).model_fields
