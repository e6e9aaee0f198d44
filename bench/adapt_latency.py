"""LMP-Adapt's floors (issues 13 and 24), on the MuJoCo tabletop:

    .venv/bin/python bench/adapt_latency.py                  # floors, sweep, Tables II/III
    .venv/bin/python bench/adapt_latency.py --trials 1       # a quicker pass of sweep and tables
    .venv/bin/python bench/adapt_latency.py --no-tables --no-sweep   # the floors alone

1. Goal update: every new perception estimate that moves the goal is the robot's reference one
   control tick later (the reference at tick k + 1 is the new motion's sample, to 1e-9 m).
2. Control loop: no tick waits on a model request, with a request that takes 3 s of wall time
   and with one that never returns, in real-time mode paced at 4 wall seconds per simulated
   second. Printed: the ticks whose request path (send, poll, take the reply) took more than
   the 8 ms period, and the longest; beside them, as the reference, the ticks over their period
   for any reason and those behind the clock, and the same motion with no request at all. On a
   loaded machine none of these is 0 even without a request (preemption, perception's renders);
   the check is that the request path stays under 100 ms (a wait would last the 3 s, or for
   ever) and that the hanging request is dropped when the motion ends.
3. Perception off the control thread: a real-time motion at the wall clock's own pace (1 wall
   second per simulated second) whose looks are captured on the control thread and rendered
   and perceived in a process of their own; floor: 0 ticks that spent over a control period in
   perception, and at least 75% of the 20 Hz looks used (a look renders in software here, about
   35 ms of the 50 ms between looks, on a core the control loop shares). Beside it, as the
   reference, the same motion with its looks taken inline (every look tick is late by a render
   and perception).
4. With simulated latency 1 s: weight updates applied at 0.9 Hz or more.
5. The sweep: ``lmp-adapt-jf`` over Table III (and ``--sweep-tasks``) at simulated model
   latencies 0.3, 1 and 3 s: success, reaction time (scripted change to the first changed
   reference executed: the reactive lift's, whatever the latency), update rate and dropped
   replies; floor: every reaction within 0.1 s.
6. The rule-based planner with adaptation (``lmp-adapt-jf``) against the same planner without
   it (``lmp-jf``) on Table II's and Table III's tasks, seeds 0..trials-1, through the harness;
   the tables are printed whatever they are, with the run folder.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

import numpy as np

from langmp.agent.adapt.executor import AdaptiveMotion
from langmp.agent.adapt.looks import ProcessLooks
from langmp.agent.adapt.records import MotionAdaptation
from langmp.agent.adapt.settings import AdaptSettings
from langmp.agent.config import AgentConfig
from langmp.agent.execution import execute_checked
from langmp.agent.loop import observe_scene
from langmp.config.options import MethodOptions
from langmp.dmp import CartesianDMP
from langmp.eval.harness import EvalSpec, run_eval
from langmp.methods.registry import parse_methods
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator import MotionPlan
from langmp.sim import SimRobot
from langmp.sim.reference import sample_at
from langmp.sim.scene_script import SceneScript, ScriptDriver, TargetMotion
from langmp.tasks.suite import get_task, select_tasks


def _motion(
    robot: SimRobot,
    plan: MotionPlan,
    settings: AdaptSettings,
    call: Any = None,
    looks: ProcessLooks | None = None,
) -> tuple[AdaptiveMotion, list[tuple[int, Any]]]:
    """An adaptive motion of ``plan`` from where the arm is; ``call()`` answers each request;
    with ``looks``, its looks are captured and rendered and perceived in that process."""
    config = AgentConfig()
    perception = config.perception
    seen = observe_scene(robot, config, perception)
    start = seen.scene.end_effector.planning_pose
    anchored = rollout_plan(
        plan, seen.scene, start, CartesianDMP(), config.rollout_rate_hz, config.settle_tolerance
    )
    events: list[tuple[int, Any]] = []

    def look(last: Any) -> tuple[Any, float]:
        perceived = observe_scene(robot, config, perception, last)
        return perceived.scene, perceived.observation.time_s

    regenerate = None if call is None else (lambda scene, phase: call)
    motion = AdaptiveMotion(
        robot, anchored, start, seen.scene, dmp=CartesianDMP(),
        rollout_rate_hz=config.rollout_rate_hz, settle_tolerance=config.settle_tolerance,
        settings=settings, look=look, regenerate=regenerate,
        record=lambda event, **f: events.append((0, (event, f))),
        motion=MotionAdaptation(plan.label, 0.0),
        process_looks=None if looks is None else (looks, lambda look: (look.scene, look.time_s)),
    )  # fmt: skip
    return motion, events


SWEEP_LATENCIES_S = (0.3, 1.0, 3.0)
WORDS = {"appears": "appears", "removed": "is removed"}


def _plan(goal_object: str, duration_s: float = 3.0) -> MotionPlan:
    return MotionPlan(np.zeros((5, 11)), 0.15, 0.0, duration_s, goal_object, label="bench")


def goal_update_floor() -> tuple[int, int]:
    """(goal updates, those not the reference one tick later) on a target that slides."""
    scene = get_task("apple-in-bowl-moving").scene(0)
    with SimRobot(scene) as robot:
        ScriptDriver(robot, SceneScript((TargetMotion("bowl", 0.2, 0.04, 1.5, 2.5),))).attach()
        motion, _ = _motion(robot, _plan("bowl"), AdaptSettings(regenerate=False))
        targets: list[np.ndarray] = []
        robot.add_tick_listener(
            lambda r: targets.append(np.array(r._last_target)), every_s=1.0 / 500
        )
        replaced: list[tuple[int, Any]] = []

        def on_step(k: int, state: Any) -> Any:
            rest = motion.on_step(k, state)
            if rest is not None:
                replaced.append((k, rest))
            return rest

        start = robot.end_effector_state().planning_pose
        offset = len(targets)
        execute_checked(robot, motion.current, start, on_step=on_step)
    misses = 0
    dt = 1.0 / robot.control_rate_hz
    for k, rest in replaced:
        expected = sample_at(rest, np.array([rest.times_s[0] + dt]))[0]
        applied = targets[offset + k + 1]
        expected[3] = applied[3] + np.angle(np.exp(1j * (expected[3] - applied[3])))
        misses += int(np.max(np.abs(applied - expected)) > 1e-9)
    return motion.motion.goal_updates, misses


def loop_floor(kind: str) -> tuple[int, float, int, int, int, float, float, int, int]:
    """(ticks waiting on a request, longest request path ms, stalled ticks, late ticks, ticks,
    worst tick s, worst lag s, requests, dropped) of a real-time motion whose requests take 3 s
    (``slow``), never return (``hang``), or that sends none (``none``)."""
    scene = get_task("banana-on-plate-obstacle-appears").scene(0)
    plan = _plan("plate", 4.0)
    never = threading.Event()

    def slow() -> MotionPlan:
        time.sleep(3.0)
        return plan

    def hang() -> MotionPlan:
        never.wait()
        return plan

    call = {"slow": slow, "hang": hang, "none": None}[kind]
    settings = AdaptSettings(model_latency_s=None, wall_s_per_sim_s=4.0)
    with SimRobot(scene) as robot:
        motion, _ = _motion(robot, plan, settings, call)
        start = robot.end_effector_state().planning_pose
        run = execute_checked(robot, motion.current, start, on_step=motion.on_step)
        assert run.result is not None, run.unsafe
        motion.finish(len(run.result.measured_poses))
    pacer = motion.pacer
    assert pacer is not None
    m = motion.motion
    return (
        m.request_stalls, m.longest_request_path_ms, pacer.stalled_ticks, pacer.late_ticks,
        pacer.ticks, pacer.worst_tick_s, pacer.worst_lag_s, m.requests, m.dropped,
    )  # fmt: skip


def perception_floor(captured: bool) -> tuple[int, int, int, int, float]:
    """(ticks over a period in perception, late ticks, ticks, looks used, motion s) of a 4 s
    real-time motion at the wall clock's pace, its looks captured or taken inline."""
    scene = get_task("banana-on-plate-obstacle-appears").scene(0)
    plan = _plan("plate", 4.0)
    settings = AdaptSettings(model_latency_s=None, regenerate=False)
    with SimRobot(scene) as robot:
        config = AgentConfig()
        looks = ProcessLooks(robot, config, config.perception) if captured else None
        if looks is not None:
            looks.start(None, 0.0).wait(60.0)  # warm: the process imports and builds its world
        motion, _ = _motion(robot, plan, settings, None, looks)
        start = robot.end_effector_state().planning_pose
        run = execute_checked(robot, motion.current, start, on_step=motion.on_step)
        assert run.result is not None, run.unsafe
        ticks = len(run.result.measured_poses)
        motion.finish(ticks)
        if looks is not None:
            looks.close()
    m = motion.motion
    return m.perception_late_ticks, m.late_ticks, ticks, m.looks, ticks / robot.control_rate_hz


def sweep(trials: int, out: Path, selection: str, workers: int) -> bool:
    """Success, reaction, update rate and dropped replies at each simulated latency; True if
    every reaction to an appearing obstacle came within 0.1 s (a removed one needs none of the
    reactive layer: the re-generation straightens the path)."""
    ok = True
    print(f"sweep of the simulated model latency, lmp-adapt-jf, rule-based planner, {selection}, "
          f"seeds 0..{trials - 1}: {out}")  # fmt: skip
    for latency in SWEEP_LATENCIES_S:
        spec = EvalSpec(
            tasks=select_tasks(selection),
            methods=parse_methods("lmp-adapt-jf"),
            options=MethodOptions.parse(model="rule-based", model_latency=str(latency)),
            trials=trials,
            out=out / f"latency-{latency:g}",
            workers=workers,
            video_fps=None,
        )
        started = time.monotonic()
        run_eval(spec)
        records = [
            json.loads(line)
            for line in (spec.out / "results.jsonl").read_text("utf-8").splitlines()
            if line.strip()
        ]
        success = sum(bool(r["success"]) for r in records)
        adapt = [r["adapt"] for r in records if r.get("adapt")]
        rates = [a["update_rate_hz"] for a in adapt if a["requests"]]
        line = f"  latency {latency:g} s: success {success}/{len(records)}"
        for change in ("appears", "removed"):
            of = [r["adapt"] for r in records if change in r["task"] and r.get("adapt")]
            reacted = [a["reaction_latency_s"] for a in of if a["reaction_latency_s"] is not None]
            if of:
                mean = float(np.mean(reacted)) if reacted else float("nan")
                worst = max(reacted, default=float("nan"))
                line += (
                    f"; reaction to an obstacle that {WORDS[change]}: {len(reacted)} of {len(of)} "
                    f"episodes, mean {mean:.3f} s, worst {worst:.3f} s"
                    + (" (floor 0.1)" if change == "appears" else " (the re-generation's)")
                )
            if change == "appears" and of:
                ok &= bool(reacted) and max(reacted) <= 0.1
        rate = float(np.mean(rates)) if rates else 0.0
        print(
            f"{line}; update rate {rate:.2f} Hz; dropped {sum(a['dropped'] for a in adapt)} of "
            f"{sum(a['requests'] for a in adapt)} requests; {time.monotonic() - started:.0f} s",
            flush=True,
        )
    return ok


def rate_floor() -> tuple[float, int]:
    """(weight updates per second, updates) at 1 s of simulated latency, instant replies."""
    scene = get_task("banana-on-plate-obstacle-appears").scene(0)
    plan = _plan("plate", 6.0)
    with SimRobot(scene) as robot:
        motion, _ = _motion(robot, plan, AdaptSettings(model_latency_s=1.0), lambda: plan)
        start = robot.end_effector_state().planning_pose
        run = execute_checked(robot, motion.current, start, on_step=motion.on_step)
        assert run.result is not None
        motion.finish(len(run.result.measured_poses))
    m = motion.motion
    return (m.weight_updates / m.shaping_s if m.shaping_s else 0.0), m.weight_updates


def tables(trials: int, out: Path, selection: str = "moving,dynamic", workers: int = 1) -> str:
    spec = EvalSpec(
        tasks=select_tasks(selection),
        methods=parse_methods("lmp-adapt-jf,lmp-jf"),
        options=MethodOptions.parse(model="rule-based", model_latency="1.0"),
        trials=trials,
        out=out,
        workers=workers,
        video_fps=None,
    )
    started = time.monotonic()
    run_eval(spec)
    print(f"  {len(spec.jobs())} episodes in {time.monotonic() - started:.0f} s", flush=True)
    return (out / "table.md").read_text("utf-8")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--no-tables", action="store_true")
    parser.add_argument("--no-floors", action="store_true")
    parser.add_argument("--no-sweep", action="store_true")
    parser.add_argument("--sweep-tasks", default="dynamic", help="the sweep's tasks")
    parser.add_argument("--tasks", default="moving,dynamic", help="the tables' tasks")
    parser.add_argument("--out", default=None, help="evaluation folder of the tables")
    parser.add_argument("--workers", type=int, default=1, help="parallel episodes of the tables")
    args = parser.parse_args()
    ok = True
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="adapt-bench-"))
    if not args.no_floors:
        ok = floors()
    if not args.no_sweep:
        ok &= sweep(args.trials, out / "sweep", args.sweep_tasks, args.workers)
    if not args.no_tables:
        print(f"Tables II and III, rule-based planner, seeds 0..{args.trials - 1}: {out}")
        print(
            tables(args.trials, out / "tables", args.tasks, args.workers).split("## Table II", 1)[
                -1
            ]
        )
    if not (args.no_floors and args.no_sweep):
        print("floors met" if ok else "a floor was missed")
    return 0 if ok else 1


def floors() -> bool:
    ok = True
    updates, misses = goal_update_floor()
    print(f"goal update: {updates} updates, {misses} not applied at the next tick (floor 0)")
    ok &= updates > 0 and misses == 0
    for kind in ("none", "slow", "hang"):
        waited, path_ms, stalled, late, ticks, worst, lag, requests, dropped = loop_floor(kind)
        print(
            f"control loop, requests {kind:>4}: request path over the 8 ms period in {waited} of "
            f"{ticks} ticks (longest {path_ms:.2f} ms: a thread start on a loaded machine; a wait "
            f"for the model would last 3 s or for ever; floor 100 ms); {requests} requests, "
            f"{dropped} dropped; for reference, ticks over their period for any reason: "
            f"{stalled} (longest {1e3 * worst:.0f} ms), behind the clock: {late} (worst "
            f"{1e3 * lag:.0f} ms, perception's renders and this machine's load included)"
        )
        ok &= path_ms < 100.0 and (kind == "none" or (requests >= 1 and dropped == 1))
    for captured in (True, False):
        perception, late, ticks, looks, span_s = perception_floor(captured)
        how = "captured, rendered and perceived in their own process" if captured else "inline"
        print(
            f"perception at the wall clock's pace, looks {how}: {perception} of {ticks} ticks "
            f"over a period in perception, {late} behind the clock; {looks} looks used of "
            f"{round(20 * span_s)} due" + (" (floors 0 and 75%)" if captured else " (reference)")
        )
        if captured:
            ok &= perception == 0 and looks >= 0.75 * 20 * span_s
    rate, n = rate_floor()
    print(f"update rate at 1 s simulated latency: {rate:.2f} Hz over {n} updates (floor 0.9)")
    ok &= rate >= 0.9
    return ok


if __name__ == "__main__":
    sys.exit(main())
