"""Throughput of ``langmp eval`` with the rule-based planner: the whole suite, 2 workers.

    .venv/bin/python bench/eval_throughput.py                # 5 trials, then a profiled pass
    .venv/bin/python bench/eval_throughput.py --trials 2 --profile-trials 1

Pass 1 (unprofiled) gives the wall time, the episodes per core-hour and the harness's own
overhead per episode: the time outside the episodes' own work (dispatch, evidence, records,
tables and report), as a share of the mean episode. Pass 2 runs the same episodes under
cProfile in each worker and splits the workers' time into physics (``mj_step1/2``), IK
(``mink.solve_ik``), rendering (every camera frame: video and perception), perception
(``perceive``, which includes its segmentation render), DMP plots and video encoding.
Floors (issue 12): 31 x 5 episodes under 20 minutes on 2 cores; overhead under 2%.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

from langmp.eval.backends import ProcessBackend
from langmp.eval.episode import EpisodeJob, EpisodeRecord, run_episode
from langmp.eval.harness import EvalSpec, run_eval, write_outputs
from langmp.eval.methods import MethodOptions, parse_methods
from langmp.eval.results import read_results
from langmp.eval.suite import select_tasks

CORES = 2
STAGES = {
    "physics": [
        ("~", "<built-in method mujoco._functions.mj_step1>"),
        ("~", "<built-in method mujoco._functions.mj_step2>"),
    ],
    "IK": [("mink/solve_ik.py", "solve_ik")],
    "rendering": [("langmp/sim/camera.py", "render")],
    "perception": [("langmp/perception/pipeline.py", "perceive")],
    "DMP plots": [("langmp/dmp/plot.py", "plot_trajectories")],
    "video encoding": [("langmp/video.py", "write_mp4")],
    "harness (evidence, thumbnail, record)": [
        ("langmp/eval/episode.py", "_attempt_evidence"),
        ("langmp/eval/episode.py", "seen_positions"),
        ("langmp/eval/episode.py", "_save_thumbnail"),
        ("langmp/eval/failures.py", "assign_failure"),
    ],
}


def profiled_episode(job: EpisodeJob) -> EpisodeRecord:
    """``run_episode`` under cProfile; the stats go to ``out/profiles``."""
    profiler = cProfile.Profile()
    record = profiler.runcall(run_episode, job)
    folder = job.out / "profiles"
    folder.mkdir(exist_ok=True)
    profiler.dump_stats(folder / f"{job.method.name}--{job.task}--{job.seed}.prof")
    return record


def _spec(out: Path, trials: int) -> EvalSpec:
    return EvalSpec(
        select_tasks("all"), parse_methods("rule-based"), MethodOptions(), trials, out, CORES
    )


def _stage_seconds(stats: pstats.Stats) -> dict[str, float]:
    table = stats.stats  # type: ignore[attr-defined]
    found = dict.fromkeys(STAGES, 0.0)
    for (path, _, name), (_, _, _, cumulative, _) in table.items():
        for stage, patterns in STAGES.items():
            if any(path.endswith(p) and name == n for p, n in patterns if p != "~") or any(
                p == "~" and path == "~" and name == n for p, n in patterns
            ):
                found[stage] += cumulative
    return found


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--profile-trials", type=int, default=2)
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp(prefix="langmp-eval-bench-"))

    spec = _spec(root / "plain", args.trials)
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
    in_worker_s = (worker_s - episode_s) / n
    idle_s = (wall_s * CORES - worker_s) / n
    print(
        f"episodes: {n} ({len(spec.tasks)} tasks x {args.trials} trials), rule-based planner, "
        f"{CORES} workers, video 12 fps"
    )
    print(f"wall: {wall_s:.1f} s; success {sum(bool(r.success) for r in records)}/{n}")
    print(
        f"episodes per core-hour: {n / (wall_s * CORES / 3600):.1f} "
        f"(mean episode {mean_episode_s:.1f} s)"
    )
    print(f"projected 31 x 5 episodes at this rate: {155 * wall_s / n / 60:.1f} min")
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

    profiled = _spec(root / "profiled", args.profile_trials)
    run_eval(profiled, backend=ProcessBackend(CORES, profiled_episode))
    totals = dict.fromkeys(STAGES, 0.0)
    total_s = 0.0
    for path in sorted((profiled.out / "profiles").glob("*.prof")):
        stats = pstats.Stats(str(path))
        for stage, seconds in _stage_seconds(stats).items():
            totals[stage] += seconds
        total_s += stats.total_tt  # type: ignore[attr-defined]
    print(
        f"profiled pass ({args.profile_trials} trials per task, cProfile in the workers): "
        f"share of the workers' time"
    )
    for stage, seconds in totals.items():
        print(f"  {stage:40s} {100 * seconds / total_s:5.1f}%  ({seconds:.1f} s)")
    print(f"table.md of pass 1: {spec.out / 'table.md'}")
    print((spec.out / "table.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
