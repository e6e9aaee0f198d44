"""Algorithm 1 through the model layer: a real local HTTP server serves canned decomposer and
generator replies, including bad ones that must trigger corrective retries."""

from __future__ import annotations

import json
from pathlib import Path

from vlm_servers import Step, VLMServer, images_sent, plan_reply, texts_sent

from langmp.config import PolicySpec
from langmp.perception import perceive
from langmp.policy.generator import MotionPlan, SequenceRequest
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.run import run_scene
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene


def _canned_plans(seed: int) -> tuple[MotionPlan, ...]:
    """DMPs a model could have answered: the rule-based planner's, from the first look."""
    robot = SimRobot(get_scene("pick-and-place", seed))
    observation = robot.observe()
    scene = perceive(observation.frames["front"], observation.end_effector)
    return RuleBasedGenerator().generate_sequence(
        SequenceRequest("put the cube on the plate", scene, "", "")
    )


def test_model_backed_run_with_corrective_retries(tmp_path: Path) -> None:
    grasp, place = _canned_plans(0)
    bad_weights = json.loads(plan_reply(grasp))
    bad_weights["x_weights"] = bad_weights["x_weights"][:3]  # wrong length: schema violation
    with VLMServer() as server:
        server.script(
            Step(json.dumps({"reasoning": "grab the mug first", "subtask": "GRASP(mug)"})),
            Step(json.dumps({"reasoning": "the cube is labelled box", "subtask": "GRASP(box)"})),
            Step(json.dumps(bad_weights)),
            Step(plan_reply(grasp)),
            Step(json.dumps({"reasoning": "now place it", "subtask": "PLACE(box) TO (plate)"})),
            Step(plan_reply(place)),
            Step(json.dumps({"reasoning": "the box is on the plate", "subtask": "done"})),
        )
        model = f"openai-compatible:{server.url}/v1#test-vlm"
        outcome = run_scene(
            "put the cube on the plate",
            "pick-and-place",
            seed=0,
            spec=PolicySpec.parse(model, model, "none"),
            out=tmp_path / "run",
            video_fps=None,
            plots=False,
        )
        received = list(server.received)
        assert server.remaining_steps() == 0
    assert outcome.result.error is None
    assert outcome.summary.success is True, outcome.summary.check
    assert [s.subtask for s in outcome.summary.subtasks] == ["GRASP(box)", "PLACE(box) TO (plate)"]
    assert len(received) == 7
    # the decomposer's corrective retry names the bad object and the valid names
    retry_text = "\n".join(texts_sent(received[1]))
    assert "invalid subtask 'GRASP(mug)'" in retry_text and "box, plate" in retry_text
    # the model layer's correction sends the schema problem back in the same conversation
    correction = "\n".join(texts_sent(received[3]))
    assert "x_weights" in correction
    assert images_sent(received[0]) and images_sent(received[2])
    events = [
        json.loads(line)["event"]
        for line in outcome.folder.transcript_path.read_text().splitlines()
    ]
    # both corrections are rounds of one call each: the scene check and the schema check
    assert events.count("invalid") == 2 and events.count("reply") == 5
    made = [
        json.loads(line)
        for line in outcome.folder.transcript_path.read_text().splitlines()
        if json.loads(line)["event"] == "decision"
    ]
    assert [(d["role"], d["subtask"]) for d in made] == [
        ("decomposer", "GRASP(box)"),
        ("generator", "GRASP(box)"),
        ("decomposer", "PLACE(box) TO (plate)"),
        ("generator", "PLACE(box) TO (plate)"),
        ("decomposer", "done"),
    ]
    assert {d["source"] for d in made} == {"openai-compatible:test-vlm"}
    generator_request = json.dumps(received[2].body)
    assert "peak displacement per unit weight" in generator_request  # the grounding prompt
    assert "GRASP(box)" in generator_request
    assert any("decomposer" in line and "invalid subtask" in line for line in outcome.summary.calls)
    usage = json.loads(outcome.folder.summary_path.read_text())["model_usage"]
    assert usage["calls"] == 5  # a correction is an attempt of the same call
    assert usage["attempts"] == len(received)
    assert usage["input_tokens"] > 0


def test_decomposer_gives_up_when_corrections_run_out(tmp_path: Path) -> None:
    with VLMServer() as server:
        server.script(
            Step(json.dumps({"reasoning": "?", "subtask": "GRASP(mug)"})),
            Step(json.dumps({"reasoning": "?", "subtask": "GRASP(cup)"})),
            Step(json.dumps({"reasoning": "?", "subtask": "GRASP(teapot)"})),
        )
        model = f"openai-compatible:{server.url}/v1#test-vlm"
        outcome = run_scene(
            "put the cube on the plate",
            "pick-and-place",
            seed=0,
            spec=PolicySpec.parse(model, "rule-based"),
            out=tmp_path / "run",
            video_fps=None,
            plots=False,
        )
    assert outcome.result.error is not None
    assert "teapot" in outcome.result.error and "max_corrections" in outcome.result.error
    assert outcome.summary.success is False
