"""Throughput of ``langmp eval`` with the rule-based planner: the whole suite, 2 workers.

    .venv/bin/python bench/eval_throughput.py                # 5 trials, then a timed pass
    .venv/bin/python bench/eval_throughput.py --trials 2 --stage-trials 1
    .venv/bin/python bench/eval_throughput.py --tasks banana-on-plate --trials 1 --stage-trials 1

Pass 1 gives the wall time, the episodes per core-hour and the harness's own overhead per
episode: the time outside the episodes' own work (dispatch, evidence, records, tables and
report), as a share of the mean episode. Pass 2 runs the same episodes with a timer around each
stage's function in every worker and splits the workers' time into physics (``mj_step1/2``), IK
(``SiteIK.velocity``), rendering (every camera frame: video and perception), contacts, perception
(``perceive`` without its camera frame), DMP plots, video encoding and the harness's evidence.
Each moment counts for the innermost stage running, so the shares add up, and the rest is the
control loop's own Python (reference, watchdog, contacts, checkers) and planning. Timers, not
cProfile: a profiler inflates Python code against the C it calls by several times.
Floors: 31 x 5 episodes in at most 10 minutes on 2 cores with video (issue 27; issue 12 asked
for 20); the harness's overhead under 2% (issue 12).
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

from langmp.config.options import MethodOptions
from langmp.eval.backends import ProcessBackend
from langmp.eval.episode import EpisodeJob, EpisodeRecord, run_episode
from langmp.eval.harness import EvalSpec, run_eval, write_outputs
from langmp.eval.results import read_results
from langmp.methods.registry import parse_methods
from langmp.tasks.suite import select_tasks

CORES = 2
TABLE_I_FLOOR_MIN = 10.0
STAGES: dict[str, list[tuple[str, str]]] = {
    "physics": [("mujoco", "mj_step1"), ("mujoco", "mj_step2"), ("mujoco", "mj_step")],
    "IK": [("langmp.sim.ik:SiteIK", "velocity")],
    "rendering": [("langmp.sim.camera:CameraRenderer", "render")],
    "contacts (recorder, watchdog's forbidden pairs)": [
        ("langmp.sim.world:ContactRecorder", "update"),
        ("langmp.sim.arm_contacts:ArmContactClasses", "forbidden_pair"),
    ],
    "perception": [("langmp.agent.perceived", "perceive")],
    "DMP plots": [("langmp.agent.run_folder", "plot_trajectories")],
    "video encoding": [("langmp.video", "write_mp4")],
    "harness (evidence, thumbnail, record)": [
        ("langmp.run.task", "_attempt_evidence"),
        ("langmp.run.task", "seen_positions"),
        ("langmp.run.task", "_save_thumbnail"),
        ("langmp.eval.episode", "assign_failure"),
    ],
}
_seconds: dict[str, float] = {}
_stack: list[list[Any]] = []


def _timed(stage: str, function: Callable[..., Any]) -> Callable[..., Any]:
    """``function`` charging its time, less that of stages it calls, to ``stage``."""

    def timed(*args: Any, **kwargs: Any) -> Any:
        now = time.perf_counter()
        if _stack:
            outer = _stack[-1]
            _seconds[outer[0]] += now - outer[1]
        _stack.append([stage, now])
        try:
            return function(*args, **kwargs)
        finally:
            end = time.perf_counter()
            _seconds[stage] += end - _stack.pop()[1]
            if _stack:
                _stack[-1][1] = end

    return timed


def _install_timers() -> None:
    """Wrap every stage's functions, or none: a name that moved raises before anything is
    wrapped (a stage that silently timed nothing would read as 0%)."""
    if _seconds:
        return
    patches = []
    for stage, places in STAGES.items():
        for place, name in places:
            module_name, _, class_name = place.partition(":")
            owner: Any = importlib.import_module(module_name)
            if class_name:
                owner = getattr(owner, class_name)
            patches.append((owner, name, _timed(stage, getattr(owner, name))))
    for owner, name, timed in patches:
        setattr(owner, name, timed)
    _seconds.update(dict.fromkeys(STAGES, 0.0))


def timed_episode(job: EpisodeJob) -> EpisodeRecord:
    """``run_episode`` with stage timers; the stage seconds go to ``out/stages``."""
    _install_timers()
    before = dict(_seconds)
    started = time.perf_counter()
    record = run_episode(job)
    total = time.perf_counter() - started
    folder = job.out / "stages"
    folder.mkdir(exist_ok=True)
    stages = {k: _seconds[k] - before[k] for k in _seconds}
    (folder / f"{job.method.name}--{job.task}--{job.seed}.json").write_text(
        json.dumps({"total_s": total, "stages_s": stages})
    )
    return record


def _spec(out: Path, tasks: str, trials: int) -> EvalSpec:
    return EvalSpec(
        select_tasks(tasks), parse_methods("rule-based"), MethodOptions.parse(), trials, out, CORES
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tasks", default="all", help="as langmp eval --tasks (default all)")
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--stage-trials", type=int, default=1)
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp(prefix="langmp-eval-bench-"))

    spec = _spec(root / "plain", args.tasks, args.trials)
    started = time.monotonic()
    outcome = run_eval(spec)
    wall_s = time.monotonic() - started
    records = read_results(spec.out / "results.jsonl")
    n = len(records)
    episode_s = sum(r.episode_s for r in records)
    worker_s = sum(r.worker_s for r in records)
    t0 = time.monotonic()
    write_outputs(spec, records)
    outputs_s = time.monotonic() - t0
    mean_episode_s = episode_s / n
    mean_sim_s = sum(r.sim_s for r in records) / n
    in_worker_s = (worker_s - episode_s) / n
    idle_s = (wall_s * CORES - worker_s) / n
    print(
        f"episodes: {n} ({len(spec.tasks)} tasks x {args.trials} trials), rule-based planner, "
        f"{CORES} workers, video {spec.video_fps:g} fps, no plots (the eval's default)"
    )
    print(f"wall: {wall_s:.1f} s; success {sum(bool(r.success) for r in records)}/{n}")
    print(
        f"episodes per core-hour: {n / (wall_s * CORES / 3600):.1f} "
        f"(mean episode {mean_episode_s:.1f} s, mean simulated {mean_sim_s:.1f} s)"
    )
    projected_min = 155 * wall_s / n / 60
    verdict = "PASS" if projected_min <= TABLE_I_FLOOR_MIN else "FAIL"
    print(
        f"projected 31 x 5 episodes at this rate: {projected_min:.1f} min "
        f"(floor {TABLE_I_FLOOR_MIN:g} min: {verdict})"
    )
    print(
        f"harness overhead per episode, in the worker outside the episode: "
        f"{in_worker_s * 1e3:.1f} ms ({100 * in_worker_s / mean_episode_s:.3f}%)"
    )
    print(
        f"harness overhead per episode, tables + charts + report at the end: "
        f"{outputs_s / n * 1e3:.1f} ms ({100 * outputs_s / n / mean_episode_s:.3f}%)"
    )
    print(
        f"cores not running an episode (process start, the last episodes' tail), per "
        f"episode: {idle_s:.2f} s ({100 * idle_s / mean_episode_s:.1f}%)"
    )
    print(f"crashed: {len(outcome.crashed)}")

    timed = _spec(root / "timed", args.tasks, args.stage_trials)
    timed_outcome = run_eval(timed, backend=ProcessBackend(CORES, timed_episode))
    if timed_outcome.crashed:
        print(f"timed pass: {len(timed_outcome.crashed)} episodes crashed; shares exclude them")
    totals = dict.fromkeys(STAGES, 0.0)
    total_s = 0.0
    for path in sorted((timed.out / "stages").glob("*.json")):
        found = json.loads(path.read_text())
        total_s += found["total_s"]
        for stage, seconds in found["stages_s"].items():
            totals[stage] += seconds
    print(
        f"timed pass ({args.stage_trials} trials per task, stage timers in the workers): "
        f"share of the episodes' time"
    )
    for stage, seconds in totals.items():
        print(f"  {stage:40s} {100 * seconds / total_s:5.1f}%  ({seconds:.1f} s)")
    rest = total_s - sum(totals.values())
    print(
        f"  {'rest (control loop, checkers, planning)':40s} "
        f"{100 * rest / total_s:5.1f}%  ({rest:.1f} s)"
    )
    print(f"table.md of pass 1: {spec.out / 'table.md'}")
    print((spec.out / "table.md").read_text())
    return 0 if verdict == "PASS" else 1


if __name__ == "__main__":
    sys.exit(main())
