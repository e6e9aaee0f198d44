"""Algorithm 1's refinement loop: feedback restores the pre-subtask snapshot, at most 3 times."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
from rich.console import Console

from langmp.agent import AgentConfig, LMPAgent, RunFolder, RunSummary
from langmp.agent.progress import ProgressKind, ProgressLine
from langmp.policy import HumanJudge, PolicyCall, RuleBasedDecomposer, RuleBasedGenerator
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene
from records_check import assert_attempt_records, decisions


def _agent(
    robot: SimRobot,
    judge: HumanJudge | None,
    folder: RunFolder,
    config: AgentConfig,
    calls: list[PolicyCall],
    **kw: object,
) -> LMPAgent:
    return LMPAgent(
        robot,  # type: ignore[arg-type]
        RuleBasedDecomposer(on_call=calls.append),
        RuleBasedGenerator(on_call=calls.append),
        judge,
        config=config,
        folder=folder,
        plots=False,
        **kw,  # type: ignore[arg-type]
    )


def test_feedback_restores_the_snapshot_and_stops_after_three_refinements(tmp_path: Path) -> None:
    """After the third refinement Algorithm 1 moves on (Pi <- Pi u phi_i), but the record says
    the judge never accepted the subtask, and it is not counted as completed."""
    robot = SimRobot(get_scene("pick-and-place", 0))
    # GRASP accepted at once; PLACE gets feedback four times: three refinements, then Algorithm 1
    # moves on with the fourth feedback outstanding: recorded as exhausted, not accepted
    answers = io.StringIO("\n" + "the cube missed the plate\n" * 4)
    calls: list[PolicyCall] = []
    judge = HumanJudge(answers, Console(file=io.StringIO()), on_call=calls.append)
    folder = RunFolder(
        tmp_path,
        RunSummary(
            "put the cube on the plate",
            "pick-and-place",
            0,
            "rule-based planner",
            "rule-based planner",
            "human",
            "full",
        ),
    )
    at_subtask_start: dict[str, np.ndarray] = {}
    restored: list[np.ndarray] = []

    def progress(line: ProgressLine) -> None:
        starts = line.kind is ProgressKind.STEP and line.text.startswith("[subtask 2]")
        if starts and "retry" not in line.text:
            at_subtask_start["cube"] = robot.ground_truth_object_poses()["cube"].position_m.copy()

    def on_restore() -> None:
        restored.append(robot.ground_truth_object_poses()["cube"].position_m.copy())

    agent = _agent(
        robot, judge, folder, AgentConfig(), calls, progress=progress, on_restore=on_restore
    )
    with folder:
        result = agent.run("put the cube on the plate")

    assert result.finished and result.feedback_rounds == 3
    assert [s.text for s in result.completed] == ["GRASP(box)"]
    assert len(restored) == 3
    for position in restored:  # back in the gripper where PLACE started, not on the plate
        np.testing.assert_allclose(position, at_subtask_start["cube"], atol=1e-9)
    summary = json.loads(folder.summary_path.read_text())
    place = summary["subtasks"][1]
    assert [a["attempt"] for a in place["attempts"]] == [0, 1, 2, 3]
    assert [a["verdict"] for a in place["attempts"]] == ["refine"] * 4
    assert summary["feedback_rounds"] == 3
    assert not place["accepted"] and place["status"] == "exhausted"
    assert summary["subtasks"][0]["accepted"] and summary["subtasks"][0]["status"] == "accepted"
    assert summary["exhausted"] == ["PLACE(box) TO (plate)"] == list(result.exhausted)
    assert place["attempts"][-1]["feedback"] == "the cube missed the plate"
    generator_calls = [c for c in calls if c.role == "generator"]
    assert len(generator_calls) == 5
    assert sum(c.role == "judge" for c in calls) == 5
    assert answers.read() == ""  # every scripted answer was used
    # the person's verdicts are decisions in the transcript, like a model's
    judged = [d for d in decisions(tmp_path) if d["role"] == "judge"]
    assert [(d["source"], d["subtask"], d["attempt"], d["success"]) for d in judged] == [
        ("human", "GRASP(box)", 0, True)
    ] + [("human", "PLACE(box) TO (plate)", k, False) for k in range(4)]
    assert {d["feedback"] for d in judged[1:]} == {"the cube missed the plate"}
    last = [d for d in decisions(tmp_path) if d["role"] == "decomposer"][-1]
    assert last["done"] and last["completed"] == ["GRASP(box)"]
    assert last["exhausted"] == ["PLACE(box) TO (plate)"]  # moved past, not completed
    generated = [d for d in decisions(tmp_path) if d["role"] == "generator"]
    assert [(d["attempt"], d["feedback_rounds"]) for d in generated] == [
        (0, 0),
        *((k, k) for k in range(4)),
    ]
    assert [a["parameters"] for a in place["attempts"]] == [
        f"attempts/02-{k}-PLACE-box-TO-plate.json" for k in range(4)
    ]
    for attempt in place["attempts"]:
        assert_attempt_records(tmp_path, attempt, robot.control_rate_hz)


def test_refinements_reach_both_prompts(tmp_path: Path) -> None:
    """The rule-based generator reacts to feedback: its retry grasps lower."""
    robot = SimRobot(get_scene("pick-and-place", 1))
    answers = io.StringIO("too high, you missed it\n\n\n")
    calls: list[PolicyCall] = []
    folder = RunFolder(
        tmp_path, RunSummary("pick up the cube", "pick-and-place", 1, "r", "r", "human", "full")
    )
    agent = _agent(
        robot, HumanJudge(answers, Console(file=io.StringIO())), folder, AgentConfig(), calls
    )
    with folder:
        result = agent.run("pick up the cube")
    assert result.finished and result.feedback_rounds == 1
    grasp = json.loads(folder.summary_path.read_text())["subtasks"][0]["attempts"]
    assert grasp[1]["goal"][2] < grasp[0]["goal"][2] - 0.003
