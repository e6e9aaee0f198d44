"""Algorithm 1's bookkeeping: the safety pre-check sees where the robot really is and uses the
robot's own envelope, and a subtask the decomposer replaces on a retry gets its own record."""

from __future__ import annotations

import io
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
from rich.console import Console
from vlm_servers import Step, VLMServer, texts_sent

from langmp.agent import AgentConfig, LMPAgent, RunFolder, RunSummary
from langmp.errors import PlanningError
from langmp.models import load_model
from langmp.policy import HumanJudge, RuleBasedDecomposer, RuleBasedGenerator
from langmp.policy.decomposer import VLMDecomposer
from langmp.policy.generator import GenerationRequest, MotionPlan, SequenceRequest
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene


def _summary(task: str) -> RunSummary:
    return RunSummary(task, "pick-and-place", 0, "d", "rule-based planner", "human", "full")


class DriftingGenerator:
    """Fault injection around the real rule-based generator: while it "thinks" about the first
    subtask the arm is moved 3 cm (as a slow model call on a real arm might see it drift)."""

    def __init__(self, robot: SimRobot) -> None:
        self.inner = RuleBasedGenerator()
        self.robot = robot
        self.calls = 0

    @property
    def name(self) -> str:
        return self.inner.name

    def generate(self, request: GenerationRequest) -> MotionPlan:
        self.calls += 1
        plan = self.inner.generate(request)
        if self.calls == 1:
            self.robot.move_to(self.robot.commanded_pose() + np.array([0.03, 0.0, 0.0, 0.0, 0.0]))
        return plan

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]:
        return self.inner.generate_sequence(request)


def test_the_safety_precheck_starts_from_where_the_robot_is(tmp_path: Path) -> None:
    robot = SimRobot(get_scene("pick-and-place", 0))
    folder = RunFolder(tmp_path, _summary("pick up the cube"))
    agent = LMPAgent(
        robot,  # type: ignore[arg-type]
        RuleBasedDecomposer(),
        DriftingGenerator(robot),
        None,
        folder=folder,
        plots=False,
    )
    with folder:
        result = agent.run("pick up the cube")
    assert result.finished, result.error
    grasp = json.loads(folder.summary_path.read_text())["subtasks"][0]
    first, second = grasp["attempts"]
    assert "start offset from robot" in first["safety"] and not first["executed"]
    assert second["executed"] and second["safety"] is None
    assert grasp["status"] == "unjudged" and grasp["accepted"]


def test_a_subtask_replaced_on_a_retry_gets_its_own_record(tmp_path: Path) -> None:
    robot = SimRobot(get_scene("pick-and-place", 0))
    answers = io.StringIO("you missed it\n\n")
    folder = RunFolder(tmp_path, _summary("pick up the cube"))
    with VLMServer() as server:
        server.script(
            Step(json.dumps({"reasoning": "grasp it", "subtask": "GRASP(box)"})),
            Step(json.dumps({"reasoning": "missed: pick instead", "subtask": "PICK(box)"})),
            Step(json.dumps({"reasoning": "it is held", "subtask": "done"})),
        )
        model = load_model(f"openai-compatible:{server.url}/v1#test-vlm", api_key="k-test")
        agent = LMPAgent(
            robot,  # type: ignore[arg-type]
            VLMDecomposer(model),
            RuleBasedGenerator(),
            HumanJudge(answers, Console(file=io.StringIO())),
            config=AgentConfig(),
            folder=folder,
            plots=False,
        )
        with folder:
            result = agent.run("pick up the cube")
        received = list(server.received)
        model.close()
    assert result.finished, result.error
    assert [s.text for s in result.completed] == ["PICK(box)"] and result.feedback_rounds == 1
    assert "you missed it" in "\n".join(texts_sent(received[1]))  # the retry saw the feedback
    summary = json.loads(folder.summary_path.read_text())
    records = [
        (s["subtask"], s["status"], s["accepted"], [a["attempt"] for a in s["attempts"]])
        for s in summary["subtasks"]
    ]
    assert records == [
        ("GRASP(box)", "replaced", False, [0]),
        ("PICK(box)", "accepted", True, [1]),
    ]
    assert summary["subtasks"][0]["attempts"][0]["feedback"] == "you missed it"
    assert all(a["subtask"] == s["subtask"] for s in summary["subtasks"] for a in s["attempts"])


class FailingSecondGenerator(DriftingGenerator):
    """The real rule-based generator that gives up on the second subtask."""

    def generate(self, request: GenerationRequest) -> MotionPlan:
        self.calls += 1
        if self.calls == 2:
            raise PlanningError("no idea how to place it")
        return self.inner.generate(request)


def test_an_error_keeps_the_subtasks_finished_before_it(tmp_path: Path) -> None:
    robot = SimRobot(get_scene("pick-and-place", 0))
    folder = RunFolder(tmp_path, _summary("put the cube on the plate"))
    agent = LMPAgent(
        robot,  # type: ignore[arg-type]
        RuleBasedDecomposer(),
        FailingSecondGenerator(robot),
        None,
        folder=folder,
        plots=False,
    )
    with folder:
        result = agent.run("put the cube on the plate")
    assert not result.finished and result.error == "no idea how to place it"
    assert [s.text for s in result.completed] == ["GRASP(box)"]
    summary = json.loads(folder.summary_path.read_text())
    assert summary["error"] == "no idea how to place it"
    assert [s["status"] for s in summary["subtasks"]] == ["unjudged", "pending"]


class ThroughTheTableGenerator(DriftingGenerator):
    """The real rule-based generator, whose first plan ends 30 cm lower: under the table."""

    def __init__(self, robot: SimRobot) -> None:
        super().__init__(robot)
        self.feedback: list[tuple[str, ...]] = []

    def generate(self, request: GenerationRequest) -> MotionPlan:
        self.calls += 1
        self.feedback.append(request.feedback)
        plan = self.inner.generate(request)
        return replace(plan, dz_m=plan.dz_m - 0.3) if self.calls == 1 else plan


def test_a_refusal_tells_the_generator_what_it_can_change(tmp_path: Path) -> None:
    robot = SimRobot(get_scene("pick-and-place", 0))
    generator = ThroughTheTableGenerator(robot)
    folder = RunFolder(tmp_path, _summary("pick up the cube"))
    agent = LMPAgent(
        robot,  # type: ignore[arg-type]
        RuleBasedDecomposer(),
        generator,
        None,
        folder=folder,
        plots=False,
    )
    with folder:
        result = agent.run("pick up the cube")
    assert result.finished, result.error
    assert generator.feedback[0] == ()
    (sent,) = generator.feedback[1]
    assert "too low" in sent and "dz" in sent and "z weights" in sent, sent
    assert "sample" not in sent and "start offset" not in sent, sent
    first = json.loads(folder.summary_path.read_text())["subtasks"][0]["attempts"][0]
    assert "height above table" in first["safety"] and not first["executed"]
