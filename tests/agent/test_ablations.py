"""The paper's ablation switches change what Algorithm 1 calls."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from rich.console import Console

from langmp.agent import LMPAgent, RunFolder, RunSummary, ablation_name
from langmp.checkers import checker_for_scene
from langmp.policy import HumanJudge, PolicyCall, RuleBasedDecomposer, RuleBasedGenerator
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene


@pytest.mark.parametrize(
    ("use_decomposer", "use_judge", "name"),
    [(True, True, "full"), (True, False, "J/F"), (False, True, "D/F"), (False, False, "D/F + J/F")],
)
def test_switches_change_the_calls(
    use_decomposer: bool, use_judge: bool, name: str, tmp_path: Path
) -> None:
    assert ablation_name(decomposer=use_decomposer, judge=use_judge) == name
    robot = SimRobot(get_scene("pick-and-place", 2))
    checker = checker_for_scene("pick-and-place")
    assert checker is not None
    checker.attach(robot)
    answers = io.StringIO("\n" * 5)
    calls: list[PolicyCall] = []
    folder = RunFolder(
        tmp_path, RunSummary("put the cube on the plate", "pick-and-place", 2, "r", "r", "h", name)
    )
    judge = HumanJudge(answers, Console(file=io.StringIO()), on_call=calls.append)
    agent = LMPAgent(
        robot,  # type: ignore[arg-type]
        RuleBasedDecomposer(on_call=calls.append) if use_decomposer else None,
        RuleBasedGenerator(on_call=calls.append),
        judge if use_judge else None,  # no judge: J/F
        folder=folder,
        plots=False,
    )
    with folder:
        result = agent.run("put the cube on the plate")
    assert result.finished, result.error
    assert checker.check(robot).success
    roles = [c.role for c in calls]
    if use_decomposer:
        assert roles.count("decomposer") == 3 and roles.count("generator") == 2
    else:
        assert "decomposer" not in roles and roles.count("generator") == 1
        assert "2 DMPs" in calls[0].summary
    expected_judge = (2 if use_decomposer else 1) if use_judge else 0
    assert roles.count("judge") == expected_judge
    assert answers.tell() == expected_judge
    summary = json.loads(folder.summary_path.read_text())
    assert len(summary["subtasks"]) == (2 if use_decomposer else 1)
