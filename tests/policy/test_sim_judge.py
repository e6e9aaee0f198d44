"""The simulator judge in the real simulator: it accepts correct motions, and words what went
wrong as a person watching would (rough sizes, the scene description's names)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from langmp.agent import LMPAgent
from langmp.checkers import checker_for_scene, default_task
from langmp.checkers.base import TaskChecker
from langmp.cli.main import EXIT_BAD_INPUT, main
from langmp.config.spec import JudgeSpec, parse_judge
from langmp.policy import RuleBasedDecomposer, RuleBasedGenerator
from langmp.policy.calls import PolicyCall
from langmp.policy.judge import JudgeRequest, Verdict
from langmp.policy.sim_judge import SIM_JUDGE_NAME, SimJudge
from langmp.policy.subtask import parse_subtask
from langmp.robot import EndEffectorState, ExecutionResult, Observation, RobotDescription
from langmp.sim import ObjectSpec, SceneSpec, SimRobot
from langmp.sim.builtin_scenes import get_scene
from langmp.trajectory import CartesianTrajectory

HIDDEN = ("panda_", "cube", "world", "link")
"""Simulator names a person watching cannot know (the pick-and-place cube is a "box")."""


def assert_observer_words(text: str) -> None:
    assert not re.search(r"\d\.\d{3,}", text), text
    for name in HIDDEN:
        assert name not in text, text


def judge_subtask(judge: SimJudge, subtask: str) -> Verdict:
    request = JudgeRequest("the task", subtask, "", "", parsed_subtask=parse_subtask(subtask))
    verdict = judge.judge(request)
    assert_observer_words(verdict.feedback or "")
    return verdict


class Robot:
    """The pick-and-place scene, its robot, checker and judge."""

    def __init__(self, scene: SceneSpec, checker: TaskChecker | None = None) -> None:
        self.robot = SimRobot(scene)
        self.checker = checker
        if checker is not None:
            checker.attach(self.robot)
        self.judge = SimJudge(self.robot, scene, checker)
        self.finger_m = self.robot.description.tool.finger_below_tcp_m

    def xy(self, name: str) -> np.ndarray:
        return self.robot.ground_truth_object_poses()[name].position_m[:2].copy()

    def move(self, xy: np.ndarray, z_m: float, gripper: float, duration_s: float | None = None):
        self.robot.move_to(np.array([xy[0], xy[1], z_m, 0.0, gripper]), duration_s)

    def grasp(self, name: str, tip_above_top_m: float, top_m: float) -> None:
        """Descend over ``name`` and close with the fingertips ``tip_above_top_m`` above (minus:
        below) its top."""
        xy = self.xy(name)
        z_m = top_m + tip_above_top_m + self.finger_m
        self.move(xy, top_m + 0.10, 0.0)
        self.move(xy, z_m, 0.0)
        self.move(xy, z_m, 1.0, duration_s=1.0)


@pytest.mark.parametrize("scene_name", ["pick-and-place", "banana-plate-obstacle", "wipe-plate"])
def test_the_rule_based_planners_correct_motion_is_accepted(scene_name: str) -> None:
    scene = get_scene(scene_name, 0)
    robot = SimRobot(scene)
    checker = checker_for_scene(scene_name)
    assert checker is not None
    checker.attach(robot)
    calls: list[PolicyCall] = []
    judge = SimJudge(robot, scene, checker, on_call=calls.append)
    agent = LMPAgent(
        robot,  # type: ignore[arg-type]
        RuleBasedDecomposer(),
        RuleBasedGenerator(),
        judge,
        on_restore=getattr(checker, "restart", None),
    )
    task = default_task(scene_name)
    assert task is not None
    result = agent.run(task)
    assert result.finished and checker.check(robot).success
    assert result.feedback_rounds == 0 and not result.exhausted
    assert [c.summary for c in calls] == ["accepted"] * len(result.completed)
    assert {c.source for c in calls} == {SIM_JUDGE_NAME}


@pytest.mark.parametrize("gap_m", [0.02, 0.035, 0.05])
def test_a_grasp_that_closes_too_high_says_how_high(gap_m: float) -> None:
    setup = Robot(get_scene("pick-and-place", 0))
    setup.grasp("cube", gap_m, top_m=0.05)
    verdict = judge_subtask(setup.judge, "GRASP(box)")
    assert not verdict.success
    found = re.search(r"closed (\d+) cm above the box", verdict.feedback or "")
    assert found, verdict.feedback
    assert abs(int(found.group(1)) - gap_m * 100) <= 1
    assert "Grasp lower by" in (verdict.feedback or "")


def test_a_good_grasp_is_accepted_and_a_sideways_miss_is_named() -> None:
    setup = Robot(get_scene("pick-and-place", 0))
    setup.grasp("cube", -0.025, top_m=0.05)
    assert judge_subtask(setup.judge, "GRASP(box)").success
    missed = Robot(get_scene("pick-and-place", 0))
    xy = missed.xy("cube") + np.array([0.07, 0.0])  # the fingers close across y: clear of it
    missed.move(xy, 0.10, 0.0)
    missed.move(xy, 0.03, 0.0)
    missed.move(xy, 0.03, 1.0, duration_s=1.0)
    verdict = judge_subtask(missed.judge, "GRASP(box)")
    assert not verdict.success
    assert "closed beside the box, 7 cm farther from the robot than its center" in (
        verdict.feedback or ""
    )


@pytest.mark.parametrize(
    ("offset_xy_m", "words"),
    [((0.0, 0.12), "12 cm left of"), ((-0.10, 0.0), "10 cm nearer the robot than")],
)
def test_a_place_that_misses_gets_direction_and_distance(
    offset_xy_m: tuple[float, float], words: str
) -> None:
    checker = checker_for_scene("pick-and-place")
    setup = Robot(get_scene("pick-and-place", 0), checker)
    setup.grasp("cube", -0.025, top_m=0.05)
    assert judge_subtask(setup.judge, "GRASP(box)").success
    release = setup.xy("plate") + np.asarray(offset_xy_m)
    z_m = setup.robot.commanded_pose()[2]
    setup.move(setup.xy("cube"), z_m + 0.12, 1.0)
    setup.move(release, z_m + 0.12, 1.0)
    setup.move(release, z_m + 0.005, 1.0)
    setup.move(release, z_m + 0.005, 0.0, duration_s=1.0)
    setup.move(release, z_m + 0.12, 0.0)
    truth = setup.xy("cube") - setup.xy("plate")
    verdict = judge_subtask(setup.judge, "PLACE(box) TO (plate)")
    assert not verdict.success
    feedback = verdict.feedback or ""
    found = re.search(r"landed (\d+) cm (left of|right of|nearer the robot than)", feedback)
    assert found and found.group(2) in words, feedback
    expected_cm = abs(truth[1] if offset_xy_m[1] else truth[0]) * 100
    assert abs(int(found.group(1)) - expected_cm) <= 1, (feedback, truth)
    assert "the plate's center" in feedback and "Release it further" in feedback


def test_hitting_the_bottle_is_reported() -> None:
    """A layout where the hand, long across its fingers, grazes the bottle while grasping the
    banana (tests/checkers/test_obstacle_scene.py)."""
    scene = SceneSpec(
        (
            ObjectSpec("banana", "banana", (0.475, -0.212), 3.19),
            ObjectSpec("plate", "plate", (0.468, 0.156), 1.59),
            ObjectSpec("bottle", "bottle", (0.467, -0.077), 1.59),
        ),
        "banana-plate-obstacle",
    )
    robot = SimRobot(scene)
    checker = checker_for_scene(scene.name)
    assert checker is not None
    checker.attach(robot)
    calls: list[PolicyCall] = []
    judge = SimJudge(robot, scene, checker, on_call=calls.append)
    agent = LMPAgent(
        robot,  # type: ignore[arg-type]
        RuleBasedDecomposer(),
        RuleBasedGenerator(),
        judge,
        on_restore=getattr(checker, "restart", None),
    )
    agent.run("put the banana on the plate")
    feedback = [c.summary for c in calls if c.summary != "accepted"]
    assert any("The arm hit the bottle." in text for text in feedback), feedback
    for text in feedback:
        assert_observer_words(text)


def _toppled_can() -> Robot:
    """A push of the can, high and fast: it topples."""
    scene = SceneSpec((ObjectSpec("can", "can", (0.5, 0.0)), ObjectSpec("cup", "cup", (0.5, 0.2))))
    setup = Robot(scene)
    xy = setup.xy("can")
    setup.move(xy + np.array([-0.10, 0.0]), 0.25, 1.0)
    setup.move(xy + np.array([-0.10, 0.0]), 0.10, 1.0)
    setup.move(xy + np.array([0.12, 0.0]), 0.10, 1.0)
    return setup


def test_a_knocked_bystander_and_a_tipped_push_are_described() -> None:
    setup = _toppled_can()
    verdict = judge_subtask(setup.judge, "PUSH_FORWARD(can)")
    assert not setup.robot.ground_truth_object_poses()["can"].up_axis[2] > 0.7
    assert verdict.feedback is not None
    assert verdict.feedback.startswith("The can tipped over instead of sliding."), verdict.feedback
    verdict = judge_subtask(setup.judge, "PUSH_FORWARD(cup)")
    assert verdict.feedback == "The cup did not move.", verdict.feedback


@pytest.mark.parametrize(
    ("task", "accepted"),
    [("knock over the can", True), ("please topple the can", True), ("knock over the cup", False)],
)
def test_a_push_that_tips_what_the_task_says_to_knock_over_is_accepted(
    task: str, accepted: bool
) -> None:
    """The subtask is judged by its intent in the task: the same toppling push is a fault when
    the can should slide, and the goal when the task is to knock the can over."""
    setup = _toppled_can()
    subtask = "PUSH_FORWARD(can)"
    verdict = setup.judge.judge(
        JudgeRequest(task, subtask, "", "", parsed_subtask=parse_subtask(subtask))
    )
    assert verdict.success is accepted, verdict.feedback
    if not accepted:
        assert (verdict.feedback or "").startswith("The can tipped over instead of sliding.")


def test_sim_parses_as_the_scripted_judge() -> None:
    assert parse_judge(" Sim ") == JudgeSpec("sim")
    assert JudgeSpec("sim").describe() == SIM_JUDGE_NAME
    assert "scripted" in SIM_JUDGE_NAME


def test_langmp_run_with_the_sim_judge_records_its_accepts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    argv = ["run", "put the cube on the plate", "--scene", "pick-and-place", "--judge", "sim"]
    code = main([*argv, "--no-video", "--out", str(out)])
    capsys.readouterr()
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["judge"] == SIM_JUDGE_NAME and summary["success"] is True
    events = [json.loads(line) for line in (out / "transcript.jsonl").read_text().splitlines()]
    verdicts = [e for e in events if e.get("role") == "judge"]
    assert [e["subtask"] for e in verdicts] == ["GRASP(box)", "PLACE(box) TO (plate)"]
    assert all(e["success"] and e["source"] == SIM_JUDGE_NAME for e in verdicts)


class CameraOnlyRobot:
    """A robot with no ground truth, as a real arm: the Robot protocol of a SimRobot, no more."""

    def __init__(self, scene: SceneSpec) -> None:
        self._sim = SimRobot(scene)

    @property
    def description(self) -> RobotDescription:
        return self._sim.description

    @property
    def control_rate_hz(self) -> float:
        return self._sim.control_rate_hz

    def observe(self) -> Observation:
        return self._sim.observe()

    def execute(self, trajectory: CartesianTrajectory, **kwargs: Any) -> ExecutionResult:
        return self._sim.execute(trajectory, **kwargs)

    def snapshot(self) -> Any:
        return self._sim.snapshot()

    def restore(self, snapshot: Any) -> None:
        self._sim.restore(snapshot)

    def end_effector_state(self) -> EndEffectorState:
        return self._sim.end_effector_state()

    def add_frame_listener(self, listener: Any, **kwargs: Any) -> None:
        self._sim.add_frame_listener(listener, **kwargs)

    def remove_frame_listener(self, listener: Any) -> None:
        self._sim.remove_frame_listener(listener)

    def close(self) -> None:
        self._sim.close()


def test_the_sim_judge_on_a_robot_without_ground_truth_is_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    argv = ["run", "put the cube on the plate", "--scene", "pick-and-place", "--judge", "sim"]
    robot = ["--robot", "test_sim_judge:CameraOnlyRobot"]
    code = main([*argv, *robot, "--no-video", "--out", str(out)])
    text = " ".join(capsys.readouterr().err.split())
    assert code == EXIT_BAD_INPUT
    assert "--judge sim needs a simulated robot with ground truth" in text
    assert "CameraOnlyRobot" in text and not out.exists()


def _suite_robot(task_name: str, seed: int) -> tuple[Robot, list[str]]:
    from langmp.tasks.suite import get_task

    task = get_task(task_name)
    scene = task.scene(seed)
    return Robot(scene, task.make_checker(scene)), list(task.objects(scene))


def test_picking_the_look_alike_is_called_the_wrong_one() -> None:
    robot, (left_bag,) = _suite_robot("pick-left-chip-bag", 1)
    names = robot.judge._names(dict(robot.robot.ground_truth_object_poses()))
    other = next(n for n in names if n.startswith("chip bag") and n != left_bag)
    xy, bag_yaw = robot.xy(other), robot.robot.ground_truth_object_poses()[other].yaw_rad
    from langmp.angles import half_turn_near

    yaw = half_turn_near(bag_yaw, float(np.arctan2(xy[1], xy[0])))
    for z, grip in ((0.2, 0.0), (0.043, 0.0), (0.043, 1.0), (0.2, 1.0)):
        robot.robot.move_to(np.array([xy[0], xy[1], z, yaw, grip]), 1.2)
    verdict = judge_subtask(robot.judge, f"PICK({names[other]})")
    assert not verdict.success
    assert f"The {names[other]} is not the one the instruction asks for." in (
        verdict.feedback or ""
    )


def test_a_can_left_short_of_the_table_center_is_told_where_it_landed() -> None:
    robot, _ = _suite_robot("can-to-table-center", 0)
    verdict = judge_subtask(robot.judge, "PLACE(can) TO (table)")
    assert not verdict.success
    assert "the center of the table" in (verdict.feedback or ""), verdict.feedback
