"""The VLM decomposer and generator against a scripted wire-protocol server: scene-name checks
go back to the model through the model layer's correction rounds, all recorded."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from scenes import banana_scene
from vlm_servers import Step, VLMServer, texts_sent

from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP
from langmp.errors import ReplyValidationError
from langmp.models import RetryPolicy, load_model
from langmp.models.transcript import read_events
from langmp.policy.calls import PolicyCall
from langmp.policy.decomposer import DecompositionRequest, VLMDecomposer
from langmp.policy.generator import SequenceRequest
from langmp.policy.vlm_generator import VLMGenerator

FAST = RetryPolicy(max_attempts=2, request_timeout_s=3.0, total_timeout_s=8.0)


@pytest.fixture
def server() -> Iterator[VLMServer]:
    with VLMServer() as running:
        yield running


def _subtask(text: str) -> Step:
    return Step(json.dumps({"reasoning": "because", "subtask": text}))


def _sequence(goal_object: str) -> Step:
    step: dict[str, object] = {"label": f"GRASP({goal_object})", "goal_object": goal_object}
    for dof in CARTESIAN_DOFS:
        step[f"{dof}_weights"] = [0.0] * CartesianDMP().n_basis
    step.update(dz_m=0.05, dyaw_rad=0.0, duration_s=3.0)
    return Step(json.dumps({"reasoning": "one grasp", "steps": [step]}))


def test_decomposer_corrects_an_unknown_name_in_one_call(server: VLMServer, tmp_path: Path) -> None:
    server.script(_subtask("GRASP(mug)"), _subtask("grasp(the Banana)"))
    calls: list[PolicyCall] = []
    transcript = tmp_path / "transcript.jsonl"
    model = load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST, transcript=transcript)
    with model:
        subtask = VLMDecomposer(model, on_call=calls.append).next_subtask(
            DecompositionRequest("pick up the banana", banana_scene(), "")
        )
    assert subtask.text == "GRASP(banana)"
    _first, second = server.received
    correction = "\n".join(texts_sent(second))
    assert "invalid subtask 'GRASP(mug)'" in correction
    assert "banana" in correction.split("invalid subtask", 1)[1], "the valid names go back"
    assert '"GRASP(mug)"' in correction, "the bad answer is in the same conversation"
    (call,) = calls
    assert call.corrections == 1 and "corrected: invalid subtask 'GRASP(mug)'" in call.summary
    events = [e["event"] for e in read_events(transcript)]
    assert events == ["request", "response", "invalid", "request", "response", "reply"]
    (invalid,) = [e for e in read_events(transcript) if e["event"] == "invalid"]
    assert invalid["check"] == "validate"


def test_decomposer_names_the_template_when_the_form_is_wrong(server: VLMServer) -> None:
    server.script(_subtask("pick up the banana please"), _subtask("GRASP(banana)"))
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        subtask = VLMDecomposer(model).next_subtask(
            DecompositionRequest("pick up the banana", banana_scene(), "")
        )
    assert subtask.text == "GRASP(banana)"
    correction = "\n".join(texts_sent(server.received[1]))
    assert "ACTION(object) TO (object)" in correction and "objects are: " in correction


def test_decomposer_stops_when_corrections_run_out(server: VLMServer) -> None:
    server.script(_subtask("GRASP(mug)"), _subtask("GRASP(cup)"), _subtask("GRASP(pan)"))
    model = load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST, max_corrections=2)
    with model, pytest.raises(ReplyValidationError, match=r"(?s)max_corrections.*GRASP\(pan\)"):
        VLMDecomposer(model).next_subtask(DecompositionRequest("task", banana_scene(), ""))
    assert len(server.received) == 3


def test_generator_sequence_corrects_an_unknown_goal_object(server: VLMServer) -> None:
    server.script(_sequence("mug"), _sequence("banana"))
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        plans = VLMGenerator(model).generate_sequence(
            SequenceRequest("pick up the banana", banana_scene(), "", "")
        )
    assert [p.goal_object for p in plans] == ["banana"]
    correction = "\n".join(texts_sent(server.received[1]))
    assert "steps.0.goal_object" in correction and "must be one of: banana" in correction
