"""Long-horizon chains on the CALVIN-style desk: the desk's wiring and oracles in real MuJoCo,
chains drawn as CALVIN draws them, S1..S5, the rule-based planner's desk subtasks, and one
chain through the harness (slow)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from langmp.agent.config import AgentConfig
from langmp.agent.loop import observe_scene
from langmp.checkers.desk import JointMoved, LightSwitched
from langmp.cli.main import main
from langmp.eval.chains.sequences import CHAIN_LENGTH, draw_chain, success_rates
from langmp.eval.chains.start import put_in_state
from langmp.perception.pipeline import PerceptionConfig
from langmp.policy.decomposer import DecompositionRequest, _completed_text
from langmp.policy.rule_based.decomposer import compile_task
from langmp.policy.subtask import Action, Subtask
from langmp.sim import SimRobot
from langmp.tasks.desk import DESK_TASKS, DeskState
from langmp.tasks.desk_scene import BULB, BUTTON, DRAWER, JOINTS, LED, desk_scene


def _push_body(robot: SimRobot, body: str, force_n: tuple[float, float, float], s: float) -> None:
    """Push ``body`` with a force for ``s`` seconds, then let it go for as long."""
    world = robot.world
    index = world.model.body(body).id
    world.data.xfrc_applied[index, :3] = force_n
    for _ in range(round(s / world.model.opt.timestep)):
        world.step()
    world.data.xfrc_applied[index, :3] = 0.0
    for _ in range(round(s / world.model.opt.timestep)):
        world.step()


def _green_pixels(robot: SimRobot) -> int:
    rgb = robot.render_rgb("front").astype(int)
    return int(np.sum((rgb[..., 1] > 180) & (rgb[..., 0] < 80) & (rgb[..., 2] < 80)))


def _perceived_line(robot: SimRobot, name: str) -> str:
    described = observe_scene(robot, AgentConfig(), PerceptionConfig()).description
    return next(line for line in described.splitlines() if line.startswith(f"- {name}:"))


def test_the_button_toggles_the_led_perception_sees_it_and_snapshots_keep_it() -> None:
    with SimRobot(desk_scene(0)) as robot:
        oracle = LightSwitched(LED, on=True)
        oracle.attach(robot)
        dark = _green_pixels(robot)
        assert "; not lit" in _perceived_line(robot, LED)
        _push_body(robot, f"{BUTTON}/plunger", (0.0, 0.0, -8.0), 0.3)  # one press
        assert robot.ground_truth_joint_value(JOINTS[BUTTON]) < 0.002  # sprung back up
        assert oracle.check(robot).success and robot.ground_truth_light_on(LED)
        assert _green_pixels(robot) > dark + 10
        assert "; lit" in _perceived_line(robot, LED)  # perception sees it too
        assert "; not lit" in _perceived_line(robot, BULB)
        snapshot = robot.snapshot()
        _push_body(robot, f"{BUTTON}/plunger", (0.0, 0.0, -8.0), 0.3)  # a second press
        assert not robot.ground_truth_light_on(LED)
        assert not oracle.check(robot).success
        robot.restore(snapshot)
        assert robot.ground_truth_light_on(LED) and _green_pixels(robot) > dark + 10
        assert not robot.ground_truth_light_on(BULB)


def test_a_start_state_sets_the_desk_and_the_drawer_oracle_reads_its_slide() -> None:
    with SimRobot(desk_scene(1)) as robot:
        put_in_state(robot, DeskState(drawer_open=True, bulb_on=True, led_on=True))
        assert robot.ground_truth_light_on(BULB) and robot.ground_truth_light_on(LED)
        closing = JointMoved(DRAWER, JOINTS[DRAWER], -0.12, "closed")
        closing.attach(robot)
        assert not closing.check(robot).success  # nothing moved yet
        _push_body(robot, DRAWER, (30.0, 0.0, 0.0), 0.5)  # shoved in, away from the robot
        result = closing.check(robot)
        assert result.success, result.details
        assert robot.ground_truth_joint_value(JOINTS[DRAWER]) < 0.01  # at its stop, closed


def test_chains_follow_preconditions_with_one_task_per_category() -> None:
    names = set()
    for seed in range(200):
        chain = draw_chain(seed)
        assert len(chain.tasks) == CHAIN_LENGTH
        assert len({t.category for t in chain.tasks}) == CHAIN_LENGTH
        state = chain.start
        for task, after in zip(chain.tasks, chain.states, strict=True):
            assert task.next_state(state) == after, (seed, task.name, state)
            state = after
        names.update(chain.names)
    assert draw_chain(7) == draw_chain(7) and draw_chain(7) != draw_chain(8)
    assert names == {t.name for t in DESK_TASKS}  # every task turns up somewhere
    opened = next(t for t in DESK_TASKS if t.name == "open_drawer")
    assert opened.next_state(DeskState(drawer_open=True)) is None
    place = next(t for t in DESK_TASKS if t.name == "place_in_drawer")
    assert place.next_state(DeskState(drawer_open=True)) is None  # nothing held


def test_s_k_counts_chains_whose_first_k_tasks_all_succeeded() -> None:
    assert success_rates([5, 2, 0, 3]) == (0.75, 0.75, 0.5, 0.25, 0.25)
    with pytest.raises(ValueError, match="no chains"):
        success_rates([])


def test_the_rule_based_planner_maps_desk_instructions_to_the_parts_it_sees() -> None:
    with SimRobot(desk_scene(0)) as robot:
        scene = observe_scene(robot, AgentConfig(), PerceptionConfig()).scene
    assert {"drawer", "desk", "sliding door", "button", "switch", "led", "light bulb"} <= set(
        scene.names
    )
    assert {"red block", "blue block", "pink block"} <= set(scene.names)
    expected = {
        "open the drawer": ["OPEN(drawer)"],
        "turn on the LED": ["PRESS(button)"],
        "turn off the light bulb": ["PUSH_RIGHT(switch)"],
        "slide the door to the left": ["PUSH_LEFT(sliding door)"],
        "rotate the red block to the right": ["ROTATE_RIGHT(red block)"],
        "lift the pink block": ["GRASP(pink block)", "LIFT(pink block)"],
        "push the blue block to the left": ["PUSH_LEFT(blue block)"],
    }
    for instruction, subtasks in expected.items():
        assert [s.text for s in compile_task(instruction, scene)] == subtasks, instruction


def test_a_model_decomposer_is_told_the_earlier_tasks_subtasks_only_in_a_chain() -> None:
    with SimRobot(desk_scene(0)) as robot:
        scene = observe_scene(robot, AgentConfig(), PerceptionConfig()).scene
    done = (Subtask(Action.GRASP, "red block"),)
    alone = DecompositionRequest("lift the red block", scene, "", done)
    assert _completed_text(alone) == "GRASP(red block)"
    earlier = (Subtask(Action.OPEN, "drawer"),)
    chained = DecompositionRequest("lift the red block", scene, "", done, earlier=earlier)
    assert _completed_text(chained) == (
        "GRASP(red block) (before this task, for earlier tasks in this scene: OPEN(drawer))"
    )


def test_eval_chains_refuses_bad_input(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    base = ["eval", "--suite", "chains", "--out", str(tmp_path / "e")]
    for extra, message in (
        (["--chains", "0"], "--chains must be in 1..1000"),
        (["--tasks", "spatial"], "draws its own tasks"),
        (["--methods", "openpi"], "cannot run a chain"),
    ):
        assert main([*base, *extra]) == 2
        assert message in " ".join(capsys.readouterr().err.split()), extra
    assert not (tmp_path / "e").exists()


@pytest.mark.slow
def test_one_chain_runs_without_reset_records_each_task_and_resumes(tmp_path: Path) -> None:
    out = tmp_path / "chains"
    argv = ["eval", "--suite", "chains", "--chains", "1", "--no-video", "--out", str(out)]
    assert main(argv) == 0
    lines = (out / "chains.jsonl").read_text("utf-8").splitlines()
    record = json.loads(lines[0])
    chain = draw_chain(0)
    assert record["tasks"] == list(chain.names)
    ran = record["results"]
    assert record["completed"] == next((k for k, r in enumerate(ran) if not r["success"]), len(ran))
    assert len(ran) == min(record["completed"] + 1, CHAIN_LENGTH)  # stops at its first failure
    for k, result in enumerate(ran):
        summary = json.loads((out / result["run_folder"] / "summary.json").read_text("utf-8"))
        assert summary["success"] == result["success"]
        transcript = (out / result["run_folder"] / "transcript.jsonl").read_text("utf-8")
        first = next(json.loads(line) for line in transcript.splitlines() if '"decomposer"' in line)
        assert bool(first.get("earlier")) == (k > 0)  # the earlier tasks' subtasks carry over
    rates = json.loads((out / "summary.json").read_text("utf-8"))["methods"]["rule-based"]["S"]
    assert rates == list(success_rates([record["completed"]]))
    assert "GPT-5.2 LMP" in (out / "table.md").read_text("utf-8")
    assert main(argv) == 0  # resumed: nothing runs again
    assert (out / "chains.jsonl").read_text("utf-8").splitlines() == lines
