"""Goals that are not an object's center (the extended goal form, beyond the paper): anchors
parsed at the model boundary with clear errors, offsets in the base or the anchor's frame, the
envelope still checking every goal, and the paper's form unchanged by default."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from scenes import banana_scene, obj, scene
from vlm_servers import Step, VLMServer, texts_sent

from langmp.config.options import MethodOptions
from langmp.config.spec import PolicySpec
from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP
from langmp.errors import InvalidInputError, ReplyValidationError, UnknownObjectError
from langmp.methods.registry import get_method
from langmp.models import RetryPolicy, load_model
from langmp.perception import perceive
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator import GenerationRequest, MotionPlan, SequenceRequest
from langmp.policy.goal import (
    GoalAnchor,
    GoalForm,
    OffsetFrame,
    TablePoint,
    anchor_pose,
    offset_goal,
    parse_anchor,
    table_anchor,
)
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
from langmp.policy.subtask import parse_and_validate
from langmp.policy.vlm_generator import VLMGenerator
from langmp.run import run_scene
from langmp.safety import check_trajectory
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene

FAST = RetryPolicy(max_attempts=2, request_timeout_s=3.0, total_timeout_s=8.0)
DMP = CartesianDMP()
ROBOT = TABLETOP_DESCRIPTION


@pytest.fixture
def server() -> Iterator[VLMServer]:
    with VLMServer() as running:
        yield running


def _action(**goal: object) -> Step:
    data: dict[str, object] = {"reasoning": "a plain reach"}
    for dof in CARTESIAN_DOFS:
        data[f"{dof}_weights"] = [0.0] * DMP.n_basis
    data.update(dz_m=0.10, dyaw_rad=0.0, duration_s=3.0)
    data.update(goal)
    return Step(json.dumps(data))


def _request(text: str = "PUSH(banana)") -> GenerationRequest:
    state = banana_scene()
    return GenerationRequest(parse_and_validate(text, state), "push it", state, "scene", "ground")


def test_table_points_lie_on_the_robots_table() -> None:
    cx, cy = ROBOT.table_center_xy_m
    sx, sy = ROBOT.table_size_xy_m
    assert table_anchor(TablePoint.CENTER, ROBOT).point_m == (cx, cy, ROBOT.table_height_m)
    assert table_anchor(TablePoint.NEAR_LEFT_CORNER, ROBOT).point_m == pytest.approx(
        (cx - sx / 2, cy + sy / 2, 0.0)
    )
    assert table_anchor(TablePoint.RIGHT_EDGE, ROBOT).label == "table right edge"
    assert TablePoint.FAR_RIGHT_CORNER.text == "table far-right corner"


def test_anchor_texts_parse_to_typed_anchors() -> None:
    state = banana_scene()
    assert parse_anchor("target", "plate", state, ROBOT) == GoalAnchor(("plate",))
    assert parse_anchor("", "plate", state, ROBOT) == GoalAnchor(("plate",))
    assert parse_anchor("The Bottle", "plate", state, ROBOT) == GoalAnchor(("bottle",))
    assert parse_anchor("between banana and the plate", "plate", state, ROBOT) == GoalAnchor(
        ("banana", "plate")
    )
    center = parse_anchor("Table  Center", "plate", state, ROBOT)
    assert center.point_m == (0.4, 0.0, 0.0) and center.text == "table center"


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("the sink", "no object named 'sink'"),
        ("between banana and sink", "no object named 'sink'"),
        ("between banana and banana", "two different objects"),
        ("table middle", "no object named 'table middle'"),
    ],
)
def test_bad_anchors_say_what_is_valid(text: str, problem: str) -> None:
    with pytest.raises(UnknownObjectError) as caught:
        parse_anchor(text, "plate", banana_scene(), ROBOT)
    message = str(caught.value)
    assert problem in message and f"anchor {text!r}" in message
    for valid in ("target", "banana", "table center", "table far-left corner", "between OBJECT"):
        assert valid in message


def test_offsets_turn_with_the_anchors_frame() -> None:
    state = scene(
        obj("box", (0.5, 0.1), (0.1, 0.05, 0.04), math.pi / 2),
        obj("cup", (0.7, 0.1), (0.08, 0.08, 0.1), None),
    )
    box = anchor_pose(GoalAnchor(("box",)), state)
    along = offset_goal(box, 0.05, 0.0, math.pi / 2, dx_m=0.1, frame=OffsetFrame.ANCHOR)
    np.testing.assert_allclose(along[:2], [0.5, 0.2], atol=1e-12)  # along the box's long side
    base = offset_goal(box, 0.05, 0.0, math.pi / 2, dx_m=0.1)
    np.testing.assert_allclose(base[:2], [0.6, 0.1], atol=1e-12)
    between = anchor_pose(GoalAnchor(("box", "cup")), state)
    np.testing.assert_allclose(between.position_m[:2], [0.6, 0.1])
    toward = offset_goal(between, 0.0, 0.0, 0.0, dx_m=0.05, frame=OffsetFrame.ANCHOR)
    np.testing.assert_allclose(toward[:2], [0.65, 0.1], atol=1e-12)  # on toward the cup


def test_paper_form_is_the_default_and_asks_for_no_anchor(server: VLMServer) -> None:
    server.script(_action())
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        plan = VLMGenerator(model, DMP).generate(_request())
    assert plan.anchor is None and plan.goal_anchor == GoalAnchor(("banana",))
    sent = json.dumps(server.received[0].body)
    assert '"anchor"' not in sent and "extended goal form" not in sent
    assert "The goal is (p_x, p_y, p_z + dz_m, p_yaw + dyaw_rad) of the pose p of banana." in sent


def test_extended_form_corrects_a_bad_anchor_and_reaches_its_point(server: VLMServer) -> None:
    server.script(
        _action(anchor="the sink", offset_frame="base", dx_m=0.0, dy_m=0.0),
        _action(anchor="between banana and plate", offset_frame="anchor", dx_m=0.05, dy_m=0.0),
    )
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        generator = VLMGenerator(model, DMP, goal_form=GoalForm.EXTENDED)
        plan = generator.generate(_request())
    first, second = server.received
    system = "\n".join(texts_sent(first))
    assert "extended goal form" in system and '"table near-left corner" at (x -0.200' in system
    assert '"anchor"' in json.dumps(first.body)  # the schema asks for it
    correction = "\n".join(texts_sent(second))
    assert "anchor 'the sink'" in correction and "table center" in correction
    assert plan.anchor == GoalAnchor(("banana", "plate"))
    state = banana_scene()
    anchored = rollout_plan(plan, state, state.end_effector.pose, DMP, 100.0)
    # midpoint (0.55, 0.0), then 5 cm on from the banana toward the plate (-y)
    np.testing.assert_allclose(anchored.parameters.goal[:2], [0.55, -0.05], atol=1e-9)
    np.testing.assert_allclose(anchored.trajectory.positions[-1, :2], [0.55, -0.05], atol=0.002)


def test_the_envelope_checks_extended_goals_too() -> None:
    state = banana_scene()
    start = state.end_effector.pose
    far = table_anchor(TablePoint.FAR_EDGE, ROBOT)  # x 1.0 m: beyond the arm's box
    weights = np.zeros((5, DMP.n_basis))

    def report(dx_m: float) -> bool:
        plan = MotionPlan(weights, 0.1, 0.0, 3.0, "banana", anchor=far, dx_m=dx_m)
        anchored = rollout_plan(plan, state, start, DMP, 100.0)
        return check_trajectory(anchored.trajectory, ROBOT.envelope, start).ok

    assert not report(0.0)
    assert report(-0.25)


def test_sequence_steps_name_their_anchor(server: VLMServer) -> None:
    step: dict[str, object] = {"label": "PUSH(banana)", "goal_object": "banana"}
    for dof in CARTESIAN_DOFS:
        step[f"{dof}_weights"] = [0.0] * DMP.n_basis
    step.update(dz_m=0.05, dyaw_rad=0.0, duration_s=3.0, dx_m=0.0, dy_m=0.1)
    bad = dict(step, anchor="table middle", offset_frame="base")
    good = dict(step, anchor="table center", offset_frame="base")
    server.script(
        Step(json.dumps({"reasoning": "r", "steps": [bad]})),
        Step(json.dumps({"reasoning": "r", "steps": [good]})),
    )
    state = banana_scene()
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        generator = VLMGenerator(model, DMP, goal_form=GoalForm.EXTENDED)
        (plan,) = generator.generate_sequence(SequenceRequest("push", state, "scene", "ground"))
    assert "steps.0.anchor: anchor 'table middle'" in "\n".join(texts_sent(server.received[1]))
    anchored = rollout_plan(plan, state, state.end_effector.pose, DMP, 100.0)
    np.testing.assert_allclose(anchored.parameters.goal[:3], [0.4, 0.1, 0.05], atol=1e-9)


def test_bad_values_are_refused(server: VLMServer) -> None:
    with pytest.raises(InvalidInputError, match="dx_m must be finite"):
        MotionPlan(np.zeros((5, DMP.n_basis)), 0.0, 0.0, 2.0, "banana", dx_m=float("nan"))
    server.script(*[_action(anchor="target", offset_frame="north", dx_m=0.0, dy_m=0.0)] * 4)
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        generator = VLMGenerator(model, DMP, goal_form=GoalForm.EXTENDED)
        with pytest.raises(ReplyValidationError, match="offset_frame"):
            generator.generate(_request())


def test_the_goal_form_is_a_method_variant_and_a_recorded_switch() -> None:
    options = MethodOptions.parse(model="replay:/nonexistent.jsonl", judge="sim")
    assert get_method("lmp").spec(options).goal_form is GoalForm.PAPER
    assert get_method("lmp-anchors").spec(options).goal_form is GoalForm.EXTENDED
    assert get_method("lmp-anchors-jf").spec(options).judge.kind == "none"
    with pytest.raises(InvalidInputError, match="--goal-form 'sideways' is not valid"):
        PolicySpec.parse(goal_form="sideways")
    with pytest.raises(InvalidInputError, match="for a model generator"):
        PolicySpec.parse(goal_form="extended")


@pytest.mark.slow
def test_an_lmp_anchors_run_places_from_the_table_center(tmp_path: Path) -> None:
    """The ``lmp-anchors`` method end to end in the simulator: the place is anchored at the
    table's center, offset to the plate; the checker accepts it and the summary records the
    form."""
    robot = SimRobot(get_scene("pick-and-place", 0))
    observation = robot.observe()
    state = perceive(observation.frames["front"], observation.end_effector)
    grasp, place = RuleBasedGenerator().generate_sequence(
        SequenceRequest("put the cube on the plate", state, "", "")
    )
    plate = state.get("plate").position_m
    center = table_anchor(TablePoint.CENTER, ROBOT).point_m
    assert center is not None

    def reply(plan: MotionPlan, **goal: object) -> Step:
        data: dict[str, object] = {"reasoning": plan.label}
        for dof, weights in zip(CARTESIAN_DOFS, plan.weights, strict=True):
            data[f"{dof}_weights"] = [round(float(w), 6) for w in weights]
        data.update(dz_m=plan.dz_m, dyaw_rad=plan.dyaw_rad, duration_s=plan.duration_s)
        data.update(goal)
        return Step(json.dumps(data))

    with VLMServer() as server:
        server.script(
            Step(json.dumps({"reasoning": "r", "subtask": "GRASP(box)"})),
            reply(grasp, anchor="target", offset_frame="base", dx_m=0.0, dy_m=0.0),
            Step(json.dumps({"reasoning": "r", "subtask": "PLACE(box) TO (plate)"})),
            reply(
                place,
                anchor="table center",
                offset_frame="base",
                dx_m=float(plate[0] - center[0]),
                dy_m=float(plate[1] - center[1]),
                dz_m=place.dz_m + float(plate[2]),
            ),
            Step(json.dumps({"reasoning": "r", "subtask": "done"})),
        )
        spec = get_method("lmp-anchors-jf").spec(
            MethodOptions.parse(model=f"openai-compatible:{server.url}/v1#test-vlm")
        )
        outcome = run_scene(
            "put the cube on the plate",
            "pick-and-place",
            seed=0,
            spec=spec,
            out=tmp_path / "run",
            video_fps=None,
            plots=False,
        )
    assert outcome.summary.success is True, outcome.summary.check
    saved = json.loads(outcome.folder.summary_path.read_text())
    assert saved["goal_form"] == "extended"
    placed = saved["subtasks"][1]["attempts"][-1]
    np.testing.assert_allclose(placed["goal"][:2], plate[:2], atol=1e-6)


def test_the_command_line_switches_reach_the_spec_and_its_json(tmp_path: Path) -> None:
    from langmp.cli.main import build_parser
    from langmp.cli.run import parse_run_spec
    from langmp.config.run import RunSpec

    model = "openai-compatible:http://127.0.0.1:9/v1#m"
    args = build_parser().parse_args(
        ["run", "push the banana", "--decomposer", model, "--generator", model, "--goal-form",
         "extended", "--image-overlay", "--image-width", "640", "--out", str(tmp_path / "r")]
    )  # fmt: skip
    spec = parse_run_spec(args)
    policies = spec.policies
    assert policies.goal_form is GoalForm.EXTENDED
    assert policies.image_view.overlay and policies.image_view.width_px == 640
    saved = RunSpec.from_json(spec.to_json()).policies
    assert saved == policies and saved.goal_form is GoalForm.EXTENDED
    assert saved.image_view.width_px == 640
