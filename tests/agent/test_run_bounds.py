"""Algorithm 1 ends on its own: a model that repeats the same failing subtask forever is stopped
by a bound, the run fails (exit 1) and says which bound; an exhausted subtask is never counted
as completed; feedback never follows the decomposer to a different subtask.

The model is a real local HTTP server speaking the OpenAI wire protocol; the judge is the
simulator judge, which rejects a grasp that closes in the air."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
from vlm_servers import Received, Step, VLMServer, plan_reply, texts_sent

from langmp.agent import AgentConfig
from langmp.cli.main import main
from langmp.config import PolicySpec
from langmp.perception import perceive
from langmp.policy.generator import SequenceRequest
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.run import run_scene
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene
from records_check import decisions

TASK = "put the cube on the plate"
GRASP = json.dumps({"reasoning": "grasp it", "subtask": "GRASP(box)"})
DONE = json.dumps({"reasoning": "nothing more to do", "subtask": "done"})


def _grasp_in_the_air() -> str:
    """The rule-based planner's grasp of the box, closing 8 cm too high: the judge rejects it."""
    robot = SimRobot(get_scene("pick-and-place", 0))
    observation = robot.observe()
    scene = perceive(observation.frames["front"], observation.end_effector)
    grasp = RuleBasedGenerator().generate_sequence(SequenceRequest(TASK, scene, "", ""))[0]
    return plan_reply(dataclasses.replace(grasp, dz_m=grasp.dz_m + 0.08))


def _forever(server: VLMServer, generator_reply: str, pairs: int = 60) -> None:
    """Decomposer and generator requests alternate (the simulator judge asks no model): the
    decomposer always answers GRASP(box), the generator always the same failing grasp."""
    server.script(*(Step(text) for _ in range(pairs) for text in (GRASP, generator_reply)))


def _spec(server: VLMServer) -> PolicySpec:
    model = f"openai-compatible:{server.url}/v1#test-vlm"
    return PolicySpec.parse(model, model, "sim")


def _text(received: Received) -> str:
    return "\n".join(texts_sent(received))


def test_a_model_that_repeats_a_failing_subtask_forever_is_stopped_and_exits_1(
    tmp_path: Path,
) -> None:
    """The default rule: the run goes on after GRASP(box) is exhausted, and stops when it is
    exhausted again, well within every bound."""
    out = tmp_path / "run"
    with VLMServer() as server:
        _forever(server, _grasp_in_the_air())
        model = f"openai-compatible:{server.url}/v1#test-vlm"
        code = main(
            [
                "run",
                TASK,
                "--scene",
                "pick-and-place",
                "--decomposer",
                model,
                "--generator",
                model,
                "--judge",
                "sim",
                "--no-video",
                "--no-plots",
                "--out",
                str(out),
            ]
        )
        received = list(server.received)
    assert code == 1
    summary = json.loads((out / "summary.json").read_text())
    config = AgentConfig()
    assert summary["stopped_by"] == "max_exhaustions_per_subtask"
    assert "max_exhaustions_per_subtask" in summary["error"] and not summary["finished"]
    assert [s["status"] for s in summary["subtasks"]] == ["exhausted", "exhausted"]
    assert not any(s["accepted"] for s in summary["subtasks"])
    assert summary["exhausted"] == ["GRASP(box)", "GRASP(box)"]
    attempts = 2 * (config.max_refinements + 1)
    assert len(received) == 2 * attempts <= config.max_model_requests
    assert summary["model_usage"]["calls"] == len(received)
    # the repeat was asked for with GRASP(box) shown as exhausted, not completed, with the
    # feedback on its last attempt; the earlier slot's feedback is not shown as a retry's
    repeat = _text(received[attempts])
    assert "Subtasks already completed (the judge accepted them), in order: none" in repeat
    last_feedback = summary["subtasks"][0]["attempts"][-1]["feedback"]
    exhausted = (
        f"- GRASP(box): not done; the judge rejected all {attempts // 2} attempts; its feedback "
        f"on attempt {attempts // 2}: {last_feedback}"
    )
    assert exhausted in repeat
    assert "Subtask being retried: none\nFeedback on its earlier attempts" in repeat
    assert "GRASP(box), attempt" not in repeat
    # and so was the generator: exhausted, not completed, and no feedback of the first slot
    generator = _text(received[attempts + 1])
    assert "Subtasks already completed: none\n" in generator
    assert exhausted in generator
    assert "restored):\nNo feedback yet." in generator
    repeated = [d for d in decisions(out) if d["role"] == "decomposer"][attempts // 2]
    assert repeated["completed"] == [] and repeated["exhausted"] == ["GRASP(box)"]


@pytest.mark.parametrize(
    ("bound", "config", "requests"),
    [
        # D G | D G | D, then the next generator request would be the 6th
        ("max_model_requests", AgentConfig(max_model_requests=5), 5),
        # three plans; the fourth is refused before the generator is asked
        ("max_attempts_total", AgentConfig(max_attempts_total=3), 7),
        # one slot exhausted, the rule allows more, but the second slot is one too many
        (
            "max_subtasks",
            AgentConfig(max_subtasks=1, max_exhaustions_per_subtask=9),
            2 * 4 + 1,
        ),
    ],
)
def test_each_bound_stops_the_run_and_is_named(
    tmp_path: Path, bound: str, config: AgentConfig, requests: int
) -> None:
    with VLMServer() as server:
        _forever(server, _grasp_in_the_air())
        outcome = run_scene(
            TASK,
            "pick-and-place",
            spec=_spec(server),
            out=tmp_path / "run",
            config=config,
            video_fps=None,
            plots=False,
        )
        received = len(server.received)
    summary = json.loads(outcome.folder.summary_path.read_text())
    assert outcome.result.stopped_by == bound == summary["stopped_by"]
    assert bound in (outcome.result.error or "") and outcome.summary.success is False
    assert received == requests <= config.max_model_requests
    assert not outcome.result.completed
    attempts = [a for s in summary["subtasks"] for a in s["attempts"]]
    assert len(attempts) <= config.max_attempts_total


def test_feedback_stays_with_its_subtask(tmp_path: Path) -> None:
    """The grasp is rejected; on the retry the decomposer proposes PUSH(box) instead: the
    generator is not told the grasp's feedback, and the next decomposer request shows none of
    it either."""
    with VLMServer() as server:
        server.script(
            Step(GRASP),
            Step(_grasp_in_the_air()),
            Step(json.dumps({"reasoning": "push it instead", "subtask": "PUSH(box)"})),
            Step(_grasp_in_the_air()),  # a motion for PUSH(box): whatever it does
            Step(DONE),
        )
        outcome = run_scene(
            TASK,
            "pick-and-place",
            spec=_spec(server),
            out=tmp_path / "run",
            video_fps=None,
            plots=False,
        )
        received = list(server.received)
    records = outcome.summary.subtasks
    assert (records[0].subtask, records[0].status.value) == ("GRASP(box)", "replaced")
    grasp_feedback = records[0].attempts[0].feedback
    assert grasp_feedback
    retried = "Subtask being retried: GRASP(box)\nFeedback on its earlier attempts"
    assert retried in _text(received[2])  # why it was replaced
    assert f"- GRASP(box), attempt 1: {grasp_feedback}" in _text(received[2])
    assert grasp_feedback not in _text(received[3])  # the generator, for PUSH(box)
    assert "No feedback yet." in _text(received[3])
    assert len(received) == 5
    assert grasp_feedback not in _text(received[4])
    assert "GRASP(box), attempt" not in _text(received[4])
