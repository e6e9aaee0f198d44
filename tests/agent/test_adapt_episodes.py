"""LMP-Adapt end to end on the MuJoCo tabletop with the rule-based planner: the goal follows a
sliding target, the robot's reference takes each new goal at the next tick, re-generation
replies are released after their simulated latency, and a request that never returns neither
blocks the arm nor survives the motion. Every episode writes its record."""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from langmp.agent.adapt.executor import AdaptiveMotion
from langmp.agent.adapt.looks import ProcessLooks, take_look
from langmp.agent.adapt.records import MotionAdaptation
from langmp.agent.adapt.settings import AdaptSettings
from langmp.agent.config import AgentConfig
from langmp.agent.execution import execute_checked
from langmp.agent.loop import observe_scene
from langmp.config.options import MethodOptions
from langmp.config.spec import PolicySpec
from langmp.dmp import CartesianDMP
from langmp.methods.lmp_adapt import adapt_loop
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator import MotionPlan
from langmp.run.task import run_task_episode
from langmp.sim import SimRobot
from langmp.sim.reference import sample_at
from langmp.sim.scene_script import SceneScript, ScriptDriver, TargetMotion
from langmp.tasks.suite import get_task

pytestmark = pytest.mark.slow


def _adaptive(
    robot: SimRobot,
    plan: MotionPlan,
    settings: AdaptSettings,
    call: Any = None,
    looks: ProcessLooks | None = None,
) -> AdaptiveMotion:
    config = AgentConfig()
    seen = observe_scene(robot, config, config.perception)
    start = seen.scene.end_effector.planning_pose
    anchored = rollout_plan(plan, seen.scene, start, CartesianDMP(), 100.0, config.settle_tolerance)

    def look(last: Any) -> tuple[Any, float]:
        perceived = observe_scene(robot, config, config.perception, last)
        return perceived.scene, perceived.observation.time_s

    return AdaptiveMotion(
        robot, anchored, start, seen.scene, dmp=CartesianDMP(), rollout_rate_hz=100.0,
        settle_tolerance=config.settle_tolerance, settings=settings, look=look,
        regenerate=None if call is None else (lambda scene, phase: call),
        record=lambda event, **fields: None, motion=MotionAdaptation("test", 0.0),
        process_looks=None if looks is None else (looks, lambda look: (look.scene, look.time_s)),
    )  # fmt: skip


def _plan(goal_object: str, duration_s: float) -> MotionPlan:
    return MotionPlan(np.zeros((5, 11)), 0.15, 0.0, duration_s, goal_object, label="test")


def test_the_goal_follows_a_sliding_target_and_applies_at_the_next_tick() -> None:
    scene = get_task("apple-in-bowl-moving").scene(0)
    with SimRobot(scene) as robot:
        ScriptDriver(robot, SceneScript((TargetMotion("bowl", 0.2, 0.04, 1.5, 2.0),))).attach()
        motion = _adaptive(robot, _plan("bowl", 3.0), AdaptSettings(regenerate=False))
        first_goal = motion.running.goal.copy()
        targets: list[np.ndarray] = []
        robot.add_tick_listener(lambda r: targets.append(np.array(r._last_target)), 1 / 500)
        replaced: list[tuple[int, Any]] = []

        def on_step(k: int, state: Any) -> Any:
            rest = motion.on_step(k, state)
            if rest is not None:
                replaced.append((k, rest))
            return rest

        offset = len(targets)
        run = execute_checked(
            robot, motion.current, robot.end_effector_state().planning_pose, on_step
        )
        bowl = robot.ground_truth_object_poses()["bowl"].position_m
    assert run.result is not None and run.result.completed, run.unsafe
    assert motion.motion.goal_updates >= 5 and len(replaced) == motion.motion.goal_updates
    for k, rest in replaced:
        expected = sample_at(rest, np.array([rest.times_s[0] + 1 / 500]))[0]
        np.testing.assert_allclose(targets[offset + k + 1][:3], expected[:3], atol=1e-9)
    # the goal ended over the bowl where it went (8 cm away), not where it was first seen
    assert np.linalg.norm(first_goal[:2] - bowl[:2]) > 0.06
    assert np.linalg.norm(motion.running.goal[:2] - bowl[:2]) < 0.015
    assert np.linalg.norm(run.result.measured_poses[-1, :2] - bowl[:2]) < 0.02


def test_a_request_that_never_returns_blocks_nothing_and_is_dropped() -> None:
    scene = get_task("banana-on-plate-obstacle-appears").scene(0)
    never = threading.Event()
    plan = _plan("plate", 4.0)
    with SimRobot(scene) as robot:
        motion = _adaptive(
            robot, plan, AdaptSettings(model_latency_s=None), lambda: never.wait() and plan
        )
        run = execute_checked(
            robot, motion.current, robot.end_effector_state().planning_pose, motion.on_step
        )
        assert run.result is not None and run.result.completed
        motion.finish(len(run.result.measured_poses))
    assert motion.motion.requests == 1 and motion.motion.dropped == 1
    assert motion.motion.weight_updates == 0
    assert motion.motion.longest_request_path_ms < 100.0  # a wait would last for ever
    never.set()


def test_replies_arrive_at_the_simulated_latency() -> None:
    scene = get_task("banana-on-plate-obstacle-appears").scene(0)
    plan = _plan("plate", 5.0)
    with SimRobot(scene) as robot:
        motion = _adaptive(robot, plan, AdaptSettings(model_latency_s=0.5), lambda: plan)
        run = execute_checked(
            robot, motion.current, robot.end_effector_state().planning_pose, motion.on_step
        )
        assert run.result is not None
        motion.finish(len(run.result.measured_poses))
    m = motion.motion
    gaps = np.array(m.swap_times_s) - np.array(m.swap_request_times_s)
    np.testing.assert_allclose(
        gaps, 0.5 + 1 / 500, atol=1e-6
    )  # released 0.5 s on, applied next tick
    assert m.weight_updates >= 6 and m.shape_changes == 0  # same plan: same weights
    assert m.per_dof_diff == [0.0, 0.0, 0.0, 0.0]


def test_an_adaptive_episode_records_its_adaptation(tmp_path: Path) -> None:
    task = get_task("banana-on-plate-obstacle-appears")
    spec = PolicySpec.parse()
    loop = adapt_loop(spec, MethodOptions(model_latency=0.3))
    outcome, _ = run_task_episode(
        task, spec, 1, tmp_path / "run", video_fps=None, command=[], plots=False, loop=loop
    )
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    adapt = summary["adapt"]
    assert adapt["model_latency_s"] == 0.3 and adapt["latency_mode"] == "simulated"
    assert "bottle appears" in summary["scene_script"]
    assert adapt["requests"] >= adapt["weight_updates"] >= 3
    assert adapt["reaction_latency_s"] is not None and adapt["reaction_latency_s"] <= 0.1
    events = [json.loads(line) for line in (tmp_path / "run" / "transcript.jsonl").open()]
    names = [e["event"] for e in events]
    assert names.count("adapt.swap") == adapt["weight_updates"]
    assert names.count("adapt.request") == adapt["requests"]
    reactions = [e for e in events if e["event"] == "adapt.react"]
    assert reactions[0]["objects"] == ["bottle"] and "lifting over" in reactions[0]["what"]
    carry = adapt["motions"][adapt["change_motion"]]
    assert carry["per_dof_diff"][2] > 0.0  # the lifted carry changed its height
    assert sorted((tmp_path / "run").glob("adapt-*.npz"))
    assert outcome.summary.success is True


@pytest.mark.parametrize("latency_s", [3.0, 1000.0])
def test_the_reactive_lift_clears_an_appearing_obstacle_whatever_the_model_latency(
    tmp_path: Path, latency_s: float
) -> None:
    """1000 s: no reply is ever used, so the lift alone keeps the bottle untouched."""
    task = get_task("ball-into-cup-obstacle-appears")
    spec = PolicySpec.parse()
    loop = adapt_loop(spec, MethodOptions(model_latency=latency_s))
    outcome, _ = run_task_episode(
        task, spec, 2, tmp_path / "run", video_fps=None, command=[], plots=False, loop=loop
    )
    adapt = json.loads((tmp_path / "run" / "summary.json").read_text())["adapt"]
    assert adapt["reaction_latency_s"] is not None and adapt["reaction_latency_s"] <= 0.1
    assert outcome.summary.success is True, outcome.summary.check


def test_real_time_looks_come_from_their_own_process_as_the_same_looks() -> None:
    scene = get_task("banana-on-plate-obstacle-appears").scene(0)
    plan = _plan("plate", 3.0)
    config = AgentConfig()
    with SimRobot(scene) as robot:
        looks = ProcessLooks(robot, config, config.perception)
        try:
            inline = take_look(robot.capture_observation(("front",)), config, None)
            first = looks.start(None, 0.0)
            assert first.wait(120.0)
            there = first.result()  # the same look, rendered and perceived there
            assert there.scene.names == inline.scene.names and there.time_s == inline.time_s
            for a, b in zip(there.scene.objects, inline.scene.objects, strict=True):
                np.testing.assert_array_equal(a.position_m, b.position_m)
                np.testing.assert_array_equal(a.extent_m, b.extent_m)
            np.testing.assert_array_equal(there.image, inline.image)
            settings = AdaptSettings(model_latency_s=None, regenerate=False, wall_s_per_sim_s=2.0)
            motion = _adaptive(robot, plan, settings, looks=looks)
            run = execute_checked(
                robot, motion.current, robot.end_effector_state().planning_pose, motion.on_step
            )
            assert run.result is not None and run.result.completed
            motion.finish(len(run.result.measured_poses))
        finally:
            looks.close()
    assert motion.process_looks is not None  # never fell back to inline looks
    assert motion.motion.looks >= 5  # their timing is bench/adapt_latency.py's business


def test_a_decomposer_free_sequence_is_re_generated_while_it_runs(tmp_path: Path) -> None:
    task = get_task("banana-on-plate-obstacle-appears")
    spec = PolicySpec.parse(decomposer_free=True)
    loop = adapt_loop(spec, MethodOptions(model_latency=1.0))
    outcome, _ = run_task_episode(
        task, spec, 0, tmp_path / "run", video_fps=None, command=[], plots=False, loop=loop
    )
    events = [json.loads(line) for line in (tmp_path / "run" / "transcript.jsonl").open()]
    swaps = [e for e in events if e["event"] == "adapt.swap"]
    assert {e["subtask"] for e in swaps} >= {"GRASP(banana)", "PLACE(banana) TO (plate)"}
    assert any(e["changed"] for e in swaps)  # the newest look changed the carry
    assert not [e for e in events if e["event"] == "adapt.reply"]  # every reply was usable
    assert outcome.summary.success is True
