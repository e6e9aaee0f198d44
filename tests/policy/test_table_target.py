"""The table as a first-class target (issue 22): ``PLACE(can) TO (table)``, ``DRAW(table)`` and
the table's named places are subtasks, and their goal is that point of the table, not the held
object's own pose."""

from __future__ import annotations

import json
from collections.abc import Iterator

import numpy as np
import pytest
from scenes import obj, scene
from vlm_servers import Step, VLMServer, texts_sent

from langmp.arrays import FloatArray
from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP
from langmp.errors import UnknownObjectError
from langmp.models import RetryPolicy, load_model
from langmp.perception import perceive
from langmp.perception.scene import SceneState
from langmp.policy.anchored import rollout_plan
from langmp.policy.decomposer import DecompositionRequest, VLMDecomposer
from langmp.policy.generator import GenerationRequest, SequenceRequest
from langmp.policy.goal import GoalForm, TablePoint, table_anchor, table_place_names
from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
from langmp.policy.subtask import Action, Shape, SubtaskFormatError, parse_and_validate
from langmp.policy.templates import load_prompt
from langmp.policy.vlm_generator import VLMGenerator
from langmp.robot import RobotDescription
from langmp.sim.robot import SimRobot
from langmp.tasks import get_task

FAST = RetryPolicy(max_attempts=2, request_timeout_s=3.0, total_timeout_s=8.0)
DMP = CartesianDMP()


@pytest.fixture
def server() -> Iterator[VLMServer]:
    with VLMServer() as running:
        yield running


def _point(point: TablePoint, robot: RobotDescription = TABLETOP_DESCRIPTION) -> FloatArray:
    xyz = table_anchor(point, robot).point_m
    assert xyz is not None
    return np.asarray(xyz, dtype=np.float64)


def _can_scene() -> SceneState:
    return scene(
        obj("can", (0.45, 0.2), (0.066, 0.066, 0.12), None),
        obj("plate", (0.6, -0.2), (0.22, 0.22, 0.015), None),
        pose=(0.45, 0.2, 0.2, 0.0, 1.0),
        held="can",
    )


def _action(dz_m: float, **extra: object) -> Step:
    data: dict[str, object] = {"reasoning": "r"}
    for dof in CARTESIAN_DOFS:
        data[f"{dof}_weights"] = [0.0] * DMP.n_basis
    data.update(dz_m=dz_m, dyaw_rad=0.0, duration_s=3.0, **extra)
    return Step(json.dumps(data))


def test_the_table_and_its_places_are_targets_and_the_object_of_draw_and_wipe() -> None:
    state = _can_scene()
    place = parse_and_validate("PLACE(can) TO (table)", state)
    assert (place.target, place.goal_object) == ("table", "table")
    corner = parse_and_validate("PUT(the can) TO (The Table far-left corner)", state)
    assert corner.target == "table far-left corner" == corner.goal_object
    draw = parse_and_validate("DRAW_CIRCLE(table)", state)
    assert (draw.action, draw.shape, draw.object) == (Action.DRAW, Shape.CIRCLE, "table")
    assert parse_and_validate("WIPE(table center)", state).object == "table center"
    with pytest.raises(SubtaskFormatError, match=r"the table is the object only of DRAW\(table\)"):
        parse_and_validate("GRASP(table)", state)
    with pytest.raises(UnknownObjectError, match="table near-left corner"):
        parse_and_validate("PLACE(can) TO (table middle)", state)


def test_the_decomposer_prompt_names_every_table_place() -> None:
    prompt = " ".join(load_prompt("decomposer", "v3").render().split())
    for name in table_place_names():
        assert f'"{name}"' in prompt, name


def test_place_to_the_table_anchors_at_the_tables_center_not_the_held_can(
    server: VLMServer,
) -> None:
    """The defect: the user prompt said "anchored at the second object, table" and the goal was
    the held can's own pose. Now the prompt gives the table's point, and the goal is there."""
    server.script(_action(0.05))
    state = _can_scene()
    request = GenerationRequest(
        parse_and_validate("PLACE(can) TO (table)", state), "put the can down", state, "s", "g"
    )
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        plan = VLMGenerator(model, DMP).generate(request)
    user = "\n".join(texts_sent(server.received[0]))
    assert "anchored at table, the point of the table top at (x 0.400, y 0.000, z 0) m" in user
    center = _point(TablePoint.CENTER)
    anchored = rollout_plan(plan, state, state.end_effector.pose, DMP, 100.0)
    np.testing.assert_allclose(anchored.parameters.goal[:3], [center[0], center[1], 0.05])


def test_extended_target_and_the_sequence_goal_object_may_be_a_table_place(
    server: VLMServer,
) -> None:
    state = _can_scene()
    server.script(
        _action(0.05, anchor="target", offset_frame="base", dx_m=0.1, dy_m=0.0),
    )
    request = GenerationRequest(
        parse_and_validate("PLACE(can) TO (table right edge)", state), "t", state, "s", "g"
    )
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        plan = VLMGenerator(model, DMP, goal_form=GoalForm.EXTENDED).generate(request)
    edge = _point(TablePoint.RIGHT_EDGE) + np.array([0.1, 0.0, 0.05])
    goal = rollout_plan(plan, state, state.end_effector.pose, DMP, 100.0).parameters.goal
    np.testing.assert_allclose(goal[:3], edge)

    step: dict[str, object] = {"label": "PLACE(can) TO (table)", "goal_object": "the table"}
    for dof in CARTESIAN_DOFS:
        step[f"{dof}_weights"] = [0.0] * DMP.n_basis
    step.update(dz_m=0.05, dyaw_rad=0.0, duration_s=3.0)
    server.script(Step(json.dumps({"reasoning": "r", "steps": [step]})))
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        (placed,) = VLMGenerator(model, DMP).generate_sequence(
            SequenceRequest("put the can down", state, "s", "g")
        )
    sent = " ".join("\n".join(texts_sent(server.received[-1])).split())
    assert "A goal_object may also be the table, anchored at its center" in sent
    assert '"table near-left corner"' in sent
    goal = rollout_plan(placed, state, state.end_effector.pose, DMP, 100.0).parameters.goal
    np.testing.assert_allclose(goal[:2], _point(TablePoint.CENTER)[:2])


def test_draw_circle_gripper_decomposes_to_draw_table_and_reaches_the_tables_center(
    server: VLMServer,
) -> None:
    """draw-circle-gripper (seed 0) in MuJoCo: its scene has no object to draw on, so the only
    subtask is DRAW(table); it was refused as an unknown object. Its goal is the table's center,
    and the arm gets there."""
    task = get_task("draw-circle-gripper")
    with SimRobot(task.scene(0)) as robot:
        observation = robot.observe()
        state = perceive(observation.frames["front"], observation.end_effector)
        server.script(Step(json.dumps({"reasoning": "r", "subtask": "DRAW_CIRCLE(table)"})))
        with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
            subtask = VLMDecomposer(model).next_subtask(
                DecompositionRequest(task.instruction, state, "")
            )
        assert subtask.text == "DRAW_CIRCLE(table)" and len(server.received) == 1
        server.script(_action(0.25, yaw_branch="nearest"))
        request = GenerationRequest(subtask, task.instruction, state, "s", "g")
        with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
            plan = VLMGenerator(model, DMP, robot=robot.description).generate(request)
        start = robot.end_effector_state().planning_pose
        anchored = rollout_plan(plan, state, start, DMP, robot.control_rate_hz)
        result = robot.execute(anchored.trajectory)
        assert result.completed, result.aborted_reason
        center = _point(TablePoint.CENTER, robot.description) + np.array([0.0, 0.0, 0.25])
        np.testing.assert_allclose(robot.end_effector_state().position_m, center, atol=0.01)
