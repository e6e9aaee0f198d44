"""TrajGen on the real MuJoCo tabletop: escape attempts and wrong motions never move the
robot, errors go back to the model as tracebacks within a bound, and (slow) a correct canned
program served through the model layer's local test server picks and places an object, then
replays from its transcript in the harness beside the rule-based planner."""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from trajgen_programs import (
    DETECT_ONLY,
    ESCAPES,
    START,
    THROUGH_THE_TABLE,
    pick_and_place,
    program_reply,
    success_reply,
)
from vlm_servers import Step, VLMServer, texts_sent

from langmp.agent.config import AgentConfig
from langmp.agent.loop import observe_scene
from langmp.baselines.trajgen.agent import TrajGenAgent, TrajGenConfig
from langmp.baselines.trajgen.robot_api import RobotApi
from langmp.baselines.trajgen.sandbox import ProgramStatus, Sandbox, SandboxLimits
from langmp.models import load_model
from langmp.sim import SimRobot
from langmp.tasks.suite import get_task

FAST = SandboxLimits(cpu_s=1, wall_s=5.0, memory_mb=256)
TASK = get_task("banana-on-plate")


@pytest.fixture(scope="module")
def robot() -> Iterator[SimRobot]:
    with SimRobot(TASK.scene(0)) as sim:
        yield sim


@pytest.fixture(scope="module")
def sandbox() -> Iterator[Sandbox]:
    with Sandbox(FAST) as running:
        yield running


def _look(robot: SimRobot) -> RobotApi:
    config = AgentConfig()
    perception = replace(config.perception, table_height_m=0.0)
    return RobotApi(robot, lambda _: observe_scene(robot, config, perception).scene, 100.0)


WRONG_MOTIONS = [
    (THROUGH_THE_TABLE, "height above table"),
    ("execute_trajectory([[0.6, 0.2, 0.3, 0.0]] * 100)", "start offset"),  # not where it is
    (
        f"start = {START}\nexecute_trajectory([start, [0.6, 0.0, 0.2, 0.0]])",  # far in 0.04 s
        "speed",
    ),
    (
        f"import numpy as np\nstart = {START}\nexecute_trajectory([[start[0] + 0.9 * s, 0.0, "
        "0.3, 0.0] for s in np.linspace(0, 1, 100)])",  # out of reach
        "max",
    ),
]


@pytest.mark.parametrize(("code", "status", "message"), ESCAPES)
def test_escapes_never_move_the_robot(
    robot: SimRobot, sandbox: Sandbox, code: str, status: ProgramStatus, message: str
) -> None:
    before_s, pose = robot.ground_truth_time_s(), robot.end_effector_state().pose
    result = sandbox.run(code, _look(robot))
    assert result.status is status and message in (result.error or "")
    assert robot.ground_truth_time_s() == before_s
    np.testing.assert_array_equal(robot.end_effector_state().pose, pose)


@pytest.mark.parametrize(("code", "message"), WRONG_MOTIONS)
def test_the_envelope_refuses_wrong_waypoints_before_the_robot_moves(
    robot: SimRobot, sandbox: Sandbox, code: str, message: str
) -> None:
    before_s, pose = robot.ground_truth_time_s(), robot.end_effector_state().pose
    api = _look(robot)
    result = sandbox.run(code, api)
    assert result.status is ProgramStatus.ERROR
    assert "refused or stopped" in (result.error or "") and message in (result.error or "")
    assert api.executions == []
    assert robot.ground_truth_time_s() == before_s
    np.testing.assert_array_equal(robot.end_effector_state().pose, pose)


def test_errors_go_back_as_tracebacks_and_the_corrections_are_bounded(tmp_path: Path) -> None:
    with VLMServer() as server, SimRobot(TASK.scene(0)) as sim:
        server.script(
            Step(program_reply("import os\nos.system('true')")),
            Step(program_reply(DETECT_ONLY)),
            Step(program_reply(THROUGH_THE_TABLE)),
            Step(program_reply("x = 1")),
            Step(program_reply("1 / 0")),
            Step(program_reply("this is not python")),
        )
        model = load_model(f"openai-compatible:{server.url}/v1#test-vlm")
        agent = TrajGenAgent(
            sim,
            model,
            trajgen=TrajGenConfig(max_programs=8, max_errors_in_a_row=3, max_attempts=1),
        )
        before_s = sim.ground_truth_time_s()
        result = agent.run(TASK.instruction)
        model.close()
        requests = [" ".join(texts_sent(r)) for r in server.received]
        left = server.remaining_steps()
        assert sim.ground_truth_time_s() == before_s
    assert not result.finished and result.error is None
    # program 1 rejected, 2 printed (resets the count), 3, 4 and 5 fail: 3 in a row, stop
    assert len(requests) == 5 and left == 1
    assert "import os is not allowed" in requests[1]
    assert "Print statement output:" in requests[2] and "banana" in requests[2]
    assert "height above table" in requests[3]
    assert "without calling any of the functions" in requests[4]
    assert result.feedback_rounds == 4  # every failed program is a round of feedback


@pytest.mark.slow
def test_a_canned_program_picks_and_places_then_replays_in_the_harness(tmp_path: Path) -> None:
    from langmp.config.options import MethodOptions
    from langmp.eval.harness import EvalSpec, run_eval
    from langmp.methods.registry import get_method, parse_methods
    from langmp.run.task import run_task_episode

    folder = tmp_path / "served"
    with VLMServer() as server:
        server.script(
            Step(program_reply(pick_and_place("banana", "plate"))), Step(success_reply(True))
        )
        model = f"openai-compatible:{server.url}/v1#test-vlm"
        method, options = get_method("trajgen"), MethodOptions.parse(model)
        spec = method.spec(options)
        loop = method.loop(spec, options)
        outcome, _ = run_task_episode(TASK, spec, 0, folder, video_fps=None, command=[], loop=loop)
    assert outcome.check is not None and outcome.check.success, outcome.check
    assert outcome.summary.success and outcome.result.finished
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["ablation"] == "trajgen" and summary["subtasks"][0]["status"] == "unjudged"
    motions = [a["subtask"] for a in summary["subtasks"][0]["attempts"]]
    assert motions.count("close gripper") == 1 and all(
        a["executed"] and a["safety"] is None for a in summary["subtasks"][0]["attempts"]
    )

    evaluation = run_eval(
        EvalSpec(
            (TASK,),
            parse_methods("rule-based,trajgen"),
            MethodOptions.parse(f"replay:{folder / 'transcript.jsonl'}"),
            trials=1,
            out=tmp_path / "eval",
            video_fps=None,
        )
    )
    rows = [
        json.loads(line) for line in (tmp_path / "eval" / "results.jsonl").read_text().splitlines()
    ]
    assert {(r["method"], r["success"]) for r in rows} == {("rule-based", True), ("trajgen", True)}
    table = (tmp_path / "eval" / "table.md").read_text()
    assert "TrajGen" in table and "rule-based" in table
    assert evaluation.crashed == []


def test_a_rejected_success_check_restores_the_scene_and_plans_again() -> None:
    restored: list[bool] = []
    claims = program_reply("detect_object('banana')\ntask_completed()")
    with VLMServer() as server, SimRobot(TASK.scene(0)) as sim:
        server.script(
            Step(claims), Step(success_reply(False)), Step(claims), Step(success_reply(False))
        )
        model = load_model(f"openai-compatible:{server.url}/v1#test-vlm")
        agent = TrajGenAgent(
            sim,
            model,
            trajgen=TrajGenConfig(max_attempts=2),
            on_restore=lambda: restored.append(True),
        )
        result = agent.run(TASK.instruction)
        model.close()
        requests = [" ".join(texts_sent(r)) for r in server.received]
    assert not result.finished and result.feedback_rounds == 1 and restored == [True]
    assert len(requests) == 4
    assert "The scene before the robot moved" in requests[1]
    assert "Attempt 1 at this command did not complete it: the success check" in requests[2]
