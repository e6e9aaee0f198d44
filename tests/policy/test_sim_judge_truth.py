"""What the simulator judge tells the model must be true (issue 22): in the real simulator, on the
Table I scenes, each subtask verdict accepts what the task's checker accepts for that step,
words what it asks for without contradicting itself, and tells the robot's doing from the
scene script's.

Each test replays the motion of a frontier model's run that the judge got wrong: a fruit set
down beside the bottle, a banana left where "near the pear" allows, a charger grasped with its
plug still in, the held sponge wiping the table, a tissue lifted but not far enough, and a
bottle that a scene script (not the robot) put on the table.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "suite"))

import numpy as np
import pytest
from agreement import Episode, Harness, Judged, judge_step, listening
from experts import Motion, across_yaw, episode, height_m, pick, xy, yaw
from test_grasping_rows import CROWN_GRASP_Z_M
from test_mechanisms_rows import PLUG_GRASP_Z_M, _tissue, _twist
from test_moving_rows import _carry, _near_pear, _toward
from test_tools_rows import _wipe_with_sponge

from langmp.angles import half_turn_near
from langmp.policy.judge import JudgeRequest
from langmp.policy.sim_judge import SimJudge
from langmp.policy.sim_judge.wording import cm
from langmp.policy.subtask import parse_subtask
from langmp.sim import SimRobot
from langmp.sim.objects import SHIRT_HOOK_RADIUS_M, get_kind, shirt_stem_x_m
from langmp.sim.objects.mechanisms import CAP_HINGE_SUFFIX
from langmp.sim.scene_script import ScriptDriver
from langmp.sim.scene_spec import SceneSpec
from langmp.tasks.dynamic import DYNAMIC_TASKS, MOVING_TASKS
from langmp.tasks.suite import get_task
from langmp.tasks.table_one.mechanisms import BOTTLE, CHARGER, TISSUE


def _run(task: str, seed: int, motion: Motion, *, checked: bool = True) -> Episode:
    """``motion`` on the task's scene, its subtask windows kept for the judge."""
    harness = Harness(checked=checked)
    with listening(harness):
        episode(task, seed, motion)
    (run,) = harness.episodes
    return run


def _feedback(judged: Judged) -> str:
    return " ".join(f.text for f in judged.findings)


def test_a_fruit_set_down_beside_the_bottle_is_accepted_as_the_checker_accepts_it() -> None:
    """ "Towards the bottle": the checker wants the fruit 8 cm closer, resting; the judge asked
    for the bottle's center within 3 cm, where a fruit can only lie on top of the bottle."""
    task = "move-right-fruit-to-bottle"
    fruit = get_task(task).objects(get_task(task).scene(1))[0]

    def beside(robot: SimRobot, scene: SceneSpec) -> None:
        _carry(robot, scene, fruit, _toward(xy(robot, fruit), xy(robot, "bottle"), 0.11))

    run = _run(task, 1, beside)
    assert run.result is not None and run.result.success, run.result
    grasp = judge_step(run, 0, ("GRASP", fruit, None))
    place = judge_step(run, 1, ("PLACE", fruit, "bottle"))
    assert not grasp.findings, _feedback(grasp)
    assert not place.findings, _feedback(place)


def test_near_the_pear_is_judged_by_the_checkers_distance_not_the_pears_center() -> None:
    task = "banana-near-pear"
    run = _run(task, 1, _near_pear)
    assert run.result is not None and run.result.success
    assert not judge_step(run, 1, ("PLACE", "banana", "pear")).findings
    assert not judge_step(run, 1, ("PLACE_NEAR", "banana", "pear")).findings

    def far(robot: SimRobot, scene: SceneSpec) -> None:
        banana, pear = xy(robot, "banana"), xy(robot, "pear")
        _carry(robot, scene, "banana", _toward(banana, pear, 0.25), lie_along=pear - banana)

    run = _run(task, 1, far)
    assert run.result is not None and not run.result.success
    said = judge_step(run, 1, ("PLACE", "banana", "pear"))
    text = _feedback(said)
    assert "it must end within 16 cm of it" in text, text
    assert "closer to the pear" in text, text
    assert "Release it further" not in text, text  # not onto the pear's center


def test_a_grasp_is_judged_by_holding_not_by_the_plug_coming_out() -> None:
    task, seed = "unplug-charger", 1

    def grasp(robot: SimRobot, scene: SceneSpec) -> None:
        at = xy(robot, CHARGER)
        pick(robot, at, PLUG_GRASP_Z_M, across_yaw(robot, CHARGER), PLUG_GRASP_Z_M + 0.012)

    run = _run(task, seed, grasp)
    assert run.result is not None and not run.result.success  # the plug is still in
    held = judge_step(run, 0, ("GRASP", CHARGER, None))
    assert not held.findings, _feedback(held)
    pull = judge_step(run, 0, ("PULL", CHARGER, None))
    assert "is not pulled out of its socket yet: it has moved" in _feedback(pull)


def test_a_missed_grasp_says_the_object_must_end_between_the_fingers() -> None:
    task, seed = "unplug-charger", 1

    def high(robot: SimRobot, scene: SceneSpec) -> None:
        pick(robot, xy(robot, CHARGER), 0.2, across_yaw(robot, CHARGER), 0.25)

    run = _run(task, seed, high)
    text = _feedback(judge_step(run, 0, ("GRASP", CHARGER, None)))
    assert "above the charger" in text and "not done" not in text, text


def test_wiping_with_the_held_sponge_is_accepted_with_or_without_the_checker() -> None:
    for checked in (True, False):
        run = _run("wipe-table-sponge", 0, _wipe_with_sponge(0.0, None, 1.5), checked=checked)
        assert run.result is not None and run.result.success
        grasp = judge_step(run, 0, ("GRASP", "sponge", None))
        assert not grasp.findings, _feedback(grasp)
        for step in (("WIPE", "sponge", None), ("WIPE", "sponge", "table")):
            wiped = judge_step(run, 1, step)
            # without a checker every hit is told (the arm does brush the bottle), never the goal
            said = [f for f in wiped.findings if checked or f.topic[0] == "goal"]
            assert not said, (checked, step, _feedback(wiped))


def test_a_tissue_lifted_too_little_is_told_how_far_it_came_not_that_it_did_not_move() -> None:
    run = _run("take-out-tissue", 1, _tissue(0.16))
    assert run.result is not None and not run.result.success
    up_m = run.result.metrics["lift_m"]
    assert up_m > 0.04
    for step in (("PULL", TISSUE, None), ("PICK", TISSUE, None)):
        text = _feedback(judge_step(run, 0, step))
        assert f"only {cm(up_m)} cm above where it rested" in text, text
        assert "at least 10 cm up" in text, text
        assert "did not move" not in text and "still" not in text, text
    grasp = judge_step(run, 0, ("GRASP", TISSUE, None))
    assert not grasp.findings, _feedback(grasp)  # held between the fingers: a grasp


def test_an_obstacle_the_scene_script_puts_down_is_not_blamed_on_the_robot() -> None:
    """The bottle appears on the table once the banana is lifted: the script's doing."""
    task = get_task("banana-on-plate-obstacle-appears")
    scene = task.scene(0)
    assert task.script is not None
    with SimRobot(scene) as robot:
        ScriptDriver(robot, task.script(scene, 0)).attach()
        checker = task.make_checker(scene)
        checker.attach(robot)
        judges = (SimJudge(robot, scene, checker), SimJudge(robot, scene, None))
        before = robot.ground_truth_object_poses()["bottle"].position_m.copy()
        pick(robot, xy(robot, "banana"), 0.02, across_yaw(robot, "banana"))
        after = robot.ground_truth_object_poses()["bottle"].position_m
        assert float(np.linalg.norm(after - before)) > 0.05  # the script put the bottle down
        text = "GRASP(banana)"
        for judge in judges:
            verdict = judge.judge(
                JudgeRequest(task.instruction, text, "", "", parsed_subtask=parse_subtask(text))
            )
            assert verdict.success, (judge.checker, verdict.feedback)


def test_a_partial_turn_of_the_cap_is_told_how_far_it_turned_and_not_asked_to_lift() -> None:
    """One regrasp's turn of the cap falls short of the full turn: ROTATE hears how far the cap
    turned in degrees, as the joint says, and nothing of holding the cap off (LIFT's part)."""
    turned_rad: list[float] = []

    def once(robot: SimRobot, scene: SceneSpec) -> None:
        _twist(robot, 1)
        turned_rad.append(robot.ground_truth_joint_value(f"{BOTTLE}{CAP_HINGE_SUFFIX}"))

    run = _run("open-bottle-cap", 1, once)
    assert run.result is not None and not run.result.success
    text = _feedback(judge_step(run, 0, ("ROTATE", BOTTLE, None)))
    degrees = round(float(np.degrees(turned_rad[0])))
    assert 30 < degrees < 360, degrees
    assert f"it has turned {degrees} of the 360 degrees it needs" in text, text
    assert "held off" not in text, text


_REACTIVE = tuple(t.name for t in (*MOVING_TASKS, *DYNAMIC_TASKS))


def _lift(robot: SimRobot, scene: SceneSpec, name: str) -> None:
    """Pick ``name`` up: a shirt by its hook's crown; anything else from above, across its
    width or, if that does not lift it (a bottle beside a ball), with the hand's long side
    toward the nearest other object."""
    if name == "shirt":
        s_yaw = yaw(robot, "shirt")
        hook_m = shirt_stem_x_m(get_kind("shirt").size_m) + SHIRT_HOOK_RADIUS_M
        crown = xy(robot, "shirt") + hook_m * np.array([np.cos(s_yaw), np.sin(s_yaw)])
        turn = half_turn_near(s_yaw, float(np.arctan2(crown[1], crown[0])))
        pick(robot, crown, CROWN_GRASP_Z_M, turn, 0.45)
        return
    at = xy(robot, name)
    others = [xy(robot, o.name) - at for o in scene.objects if o.name != name]
    nearest = min(others, key=lambda d: float(np.linalg.norm(d)))
    toward = half_turn_near(
        float(np.arctan2(nearest[1], nearest[0])), float(np.arctan2(at[1], at[0]))
    )
    start = robot.snapshot()
    z0 = float(robot.ground_truth_object_poses()[name].position_m[2])
    for turn in (across_yaw(robot, name), toward):
        pick(robot, at, max(0.012, height_m(scene, name) / 2), turn)
        if float(robot.ground_truth_object_poses()[name].position_m[2]) > z0 + 0.05:
            return
        robot.restore(start)


@pytest.mark.slow
@pytest.mark.parametrize("name", _REACTIVE)
def test_no_reactive_tasks_scripted_change_is_reported_as_the_robots_doing(name: str) -> None:
    """The script slides the target, or puts down or takes away the obstacle, while the arm
    lifts the carried object (or stands still): the judge never says the robot moved it."""
    task = get_task(name)
    scene = task.scene(1)
    assert task.script is not None
    script = task.script(scene, 1)
    scripted = next(iter([*(m.object for m in script.motions), *(e.object for e in script.events)]))
    carried = next(
        iter([m.after_lift for m in script.motions] + [e.after_lift for e in script.events])
    )
    with SimRobot(scene) as robot:
        driver = ScriptDriver(robot, script)
        driver.attach()
        checker = task.make_checker(scene)
        checker.attach(robot)
        judges = (SimJudge(robot, scene, checker), SimJudge(robot, scene, None))
        before = robot.ground_truth_object_poses()[scripted].position_m.copy()
        if carried is not None:
            _lift(robot, scene, carried)
        robot.hold(3.0)
        after = robot.ground_truth_object_poses()[scripted].position_m
        assert float(np.linalg.norm(after - before)) > 0.01  # the script did move it
        text = f"GRASP({carried or scripted})"
        label = next(o for o in scene.objects if o.name == scripted).resolved_label
        for judge in judges:
            verdict = judge.judge(
                JudgeRequest(task.instruction, text, "", "", parsed_subtask=parse_subtask(text))
            )
            blamed = [
                sentence
                for sentence in (verdict.feedback or "").split(". ")
                if label in sentence and ("was pushed" in sentence or "knocked over" in sentence)
            ]
            assert not blamed, (judge.checker, verdict.feedback)
