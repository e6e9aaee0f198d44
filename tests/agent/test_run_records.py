"""Runs are records: a crash mid-run leaves a valid summary and every finished subtask's files."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from langmp.agent import LMPAgent, RunFolder, RunSummary
from langmp.models.transcript import read_events
from langmp.policy import RuleBasedDecomposer, RuleBasedGenerator
from langmp.policy.generator import GenerationRequest, MotionPlan, SequenceRequest
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene
from records_check import assert_attempt_records

TASK = "put the cube on the plate"


def _summary() -> RunSummary:
    return RunSummary(
        TASK, "pick-and-place", 0, "rule-based planner", "rule-based planner", "human", "full"
    )


class CrashingGenerator:
    """Fault injection around the real rule-based generator: the second subtask raises, after
    copying what the run folder held at that moment (as if the process had been killed)."""

    def __init__(self, folder: RunFolder) -> None:
        self.inner = RuleBasedGenerator()
        self.folder = folder
        self.calls = 0
        self.at_crash: dict[str, Any] = {}

    @property
    def name(self) -> str:
        return self.inner.name

    def generate(self, request: GenerationRequest) -> MotionPlan:
        self.calls += 1
        if self.calls == 2:
            self.at_crash = {
                "summary": json.loads(self.folder.summary_path.read_text()),
                "events": list(read_events(self.folder.transcript_path)),
            }
            raise RuntimeError("generator process died")
        return self.inner.generate(request)

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]:
        return self.inner.generate_sequence(request)


def test_a_crash_on_the_second_subtask_keeps_the_first(tmp_path: Path) -> None:
    robot = SimRobot(get_scene("pick-and-place", 0))
    folder = RunFolder(tmp_path, _summary())
    generator = CrashingGenerator(folder)
    agent = LMPAgent(
        robot,  # type: ignore[arg-type]
        RuleBasedDecomposer(),
        generator,
        None,
        folder=folder,
        plots=False,
    )
    with folder, pytest.raises(RuntimeError, match="died"):
        agent.run(TASK)

    # what a killed process would have left: the first subtask complete, the second begun
    at_crash = generator.at_crash["summary"]
    first, second = at_crash["subtasks"]
    assert first["subtask"] == "GRASP(box)" and first["accepted"]
    assert second["subtask"] == "PLACE(box) TO (plate)" and second["attempts"] == []
    assert first["attempts"][0]["executed"]
    assert_attempt_records(tmp_path, first["attempts"][0], robot.control_rate_hz)
    assert [(e["event"], e.get("role")) for e in generator.at_crash["events"]] == [
        ("decision", "decomposer"),
        ("decision", "generator"),
        ("execution", None),
        ("decision", "decomposer"),
    ]
    # and after the exception: still valid, now saying what happened
    summary = json.loads(folder.summary_path.read_text())
    assert summary["error"] == "crashed: RuntimeError: generator process died"
    assert summary["subtasks"][0] == first and not summary["finished"]
    assert [e["event"] for e in read_events(folder.transcript_path)][-1] == "crash"
    assert not list(tmp_path.rglob("*.tmp"))
