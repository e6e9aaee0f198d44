"""The generator's rollout tool on a scene perceived in the simulator: an expert grasp rolls out
inside the envelope and reaches the box, a grasp aimed into the table is refused, and a model
behind the local wire-protocol server uses the tool before it answers."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from vlm_servers import Step, VLMServer

from langmp.config.options import MethodOptions
from langmp.config.spec import PolicySpec
from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP
from langmp.errors import InvalidInputError
from langmp.methods.registry import get_method
from langmp.models import RetryPolicy, load_model
from langmp.models.transcript import read_events
from langmp.perception import perceive
from langmp.policy.anchored import rollout_plan
from langmp.policy.calls import PolicyCall
from langmp.policy.generator import GenerationRequest, MotionPlan
from langmp.policy.rollout_tool import (
    GeneratorTool,
    generator_tools,
    parse_generator_tools,
    rollout_tool,
)
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.policy.subtask import parse_subtask
from langmp.policy.vlm_generator import VLMGenerator
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene

FAST = RetryPolicy(max_attempts=2, request_timeout_s=3.0, total_timeout_s=8.0)


@pytest.fixture(scope="module")
def grasp() -> Iterator[tuple[GenerationRequest, MotionPlan, SimRobot]]:
    """GRASP(box) in pick-and-place (seed 0) as perceived, and the rule-based planner's plan."""
    with SimRobot(get_scene("pick-and-place", 0)) as robot:
        observation = robot.observe()
        scene = perceive(observation.frames["front"], observation.end_effector)
        request = GenerationRequest(
            parse_subtask("GRASP(box)"), "put the cube on the plate", scene, "", ""
        )
        yield request, RuleBasedGenerator().generate(request), robot


def arguments(plan: MotionPlan, **changes: float) -> dict[str, object]:
    """The DMPAction object a model would send for ``plan``."""
    data: dict[str, object] = {"reasoning": "try it"}
    for dof, weights in zip(CARTESIAN_DOFS, plan.weights, strict=True):
        data[f"{dof}_weights"] = [float(w) for w in weights]
    data.update(dz_m=plan.dz_m, dyaw_rad=plan.dyaw_rad, duration_s=plan.duration_s)
    data.update(changes)
    return data


def test_an_expert_grasp_rolls_out_inside_the_envelope_and_reaches_the_box(
    grasp: tuple[GenerationRequest, MotionPlan, SimRobot],
) -> None:
    request, plan, robot = grasp
    envelope = robot.description.envelope
    text = rollout_tool(request, CartesianDMP(), envelope).run(arguments(plan))
    assert "Safety envelope: trajectory inside the safety envelope" in text
    approaches = dict(
        (line.split(":")[0].strip(), float(line.split(":")[1].split()[0]))
        for line in text.split("each object's box:\n")[1].split("\nSafety")[0].splitlines()
    )
    assert approaches["box"] < 0.01, "the fingers close around the box"
    assert approaches["plate"] > 0.05, "and stay clear of the plate"
    start = request.scene.end_effector.pose
    anchored = rollout_plan(plan, request.scene, start, CartesianDMP(), 100.0)
    at_t = next(line for line in text.splitlines() if "(1.00 T)" in line)
    x, y, z = (float(v) for v in at_t.split(": ")[1].split(";")[0].split(", "))
    k = int(np.argmin(np.abs(anchored.trajectory.times_s - plan.duration_s)))
    np.testing.assert_allclose((x, y, z), anchored.trajectory.positions[k, :3], atol=1e-3)


def test_a_grasp_aimed_into_the_table_is_refused_with_advice(
    grasp: tuple[GenerationRequest, MotionPlan, SimRobot],
) -> None:
    request, plan, robot = grasp
    tool = rollout_tool(request, CartesianDMP(), robot.description.envelope)
    text = tool.run(arguments(plan, dz_m=-0.25))
    assert "violate the safety envelope" in text
    assert "refused by the safety envelope" in text, "the feedback says what to change"


def test_parameters_that_do_not_fit_name_the_field(
    grasp: tuple[GenerationRequest, MotionPlan, SimRobot],
) -> None:
    request, plan, robot = grasp
    tool = rollout_tool(request, CartesianDMP(), robot.description.envelope)
    wrong = arguments(plan)
    wrong["x_weights"] = [0.0]
    with pytest.raises(InvalidInputError, match="x_weights"):
        tool.run(wrong)


def test_the_generator_rolls_out_before_it_answers(
    grasp: tuple[GenerationRequest, MotionPlan, SimRobot], tmp_path: Path
) -> None:
    request, plan, robot = grasp
    dmp = CartesianDMP()
    calls: list[PolicyCall] = []
    transcript = tmp_path / "transcript.jsonl"
    with VLMServer() as server:
        server.script(
            Step(tool_calls=(("rollout", arguments(plan, dz_m=-0.25)),)),
            Step(tool_calls=(("rollout", arguments(plan)),)),
            Step(text=json.dumps(arguments(plan))),
        )
        model = load_model(
            f"openai-compatible:{server.url}/v1#vlm", retry=FAST, transcript=transcript
        )
        tools = generator_tools((GeneratorTool.ROLLOUT,), dmp, robot.description.envelope)
        with model:
            answer = VLMGenerator(model, dmp, on_call=calls.append, tools=tools).generate(request)
        received = list(server.received)
    np.testing.assert_allclose(answer.weights, plan.weights)
    assert received[0].body["tools"][0]["function"]["name"] == "rollout"
    refused = [m for m in received[1].body["messages"] if m["role"] == "tool"]
    assert "violate the safety envelope" in refused[0]["content"]
    accepted = [m for m in received[2].body["messages"] if m["role"] == "tool"]
    assert "inside the safety envelope" in accepted[1]["content"]
    assert "after 2 tool calls" in calls[0].summary
    results = [e["result"] for e in read_events(transcript) if e["event"] == "tool_call"]
    assert len(results) == 2 and "inside the safety envelope" in results[1]


def test_tools_are_a_switch_of_model_generators() -> None:
    model = "openai:gpt-test"
    spec = PolicySpec.parse(model, model, generator_tools="rollout", max_tool_calls=2)
    assert spec.generator.tools == (GeneratorTool.ROLLOUT,)
    assert spec.generator.describe() == f"{model} with tools rollout (at most 2 calls per subtask)"
    assert PolicySpec.parse(model, model).generator.describe() == model
    with pytest.raises(InvalidInputError, match="needs a model generator"):
        PolicySpec.parse(generator_tools="rollout")
    with pytest.raises(InvalidInputError, match="decomposer-free"):
        PolicySpec.parse(model, model, generator_tools="rollout", decomposer_free=True)
    with pytest.raises(InvalidInputError, match="unknown tool 'simulate'; tools: rollout"):
        parse_generator_tools("simulate")
    with pytest.raises(InvalidInputError, match="--max-tool-calls"):
        PolicySpec.parse(model, model, generator_tools="rollout", max_tool_calls=0)
    options = MethodOptions.parse(model=model, judge="sim")
    assert get_method("lmp-rollout").spec(options).generator.tools == (GeneratorTool.ROLLOUT,)
    assert get_method("lmp").spec(options).generator.tools == ()


def test_langmp_run_takes_the_switch() -> None:
    from langmp.cli.main import build_parser
    from langmp.cli.run import parse_run_spec

    argv = ["run", "put the cube on the plate", "--generator", "openai:gpt-test"]
    switches = ["--generator-tools", "rollout", "--max-tool-calls", "3"]
    args = build_parser().parse_args([*argv, *switches])
    spec = parse_run_spec(args)
    assert (spec.policies.generator.tools, spec.policies.generator.max_tool_calls) == (
        (GeneratorTool.ROLLOUT,),
        3,
    )
    assert parse_run_spec(build_parser().parse_args(argv)).policies.generator.tools == ()


def test_the_spec_of_an_episode_keeps_the_tools(tmp_path: Path) -> None:
    """``langmp eval``'s run folders hold the ``spec.json`` that ``--resume`` reruns; a method
    with the rollout tool must rerun with it."""
    from langmp.config.options import MethodOptions
    from langmp.config.run import RunSpec
    from langmp.eval.episode import EpisodeJob, episode_spec
    from langmp.methods.registry import get_method

    method = get_method("lmp-jf-rollout")
    options = MethodOptions.parse(model="openai:gpt-test")
    spec = episode_spec(EpisodeJob("banana-on-plate", method, 0, options, tmp_path))
    rerun = RunSpec.from_json(spec.to_json())
    assert rerun.policies.generator == method.spec(options).generator
    assert rerun.policies.generator.tools == (GeneratorTool.ROLLOUT,)
    assert not rerun.plots
