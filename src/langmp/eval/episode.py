"""One episode: a task, a method and a seed, run in the MuJoCo tabletop into its own run folder
(exactly as ``langmp run --task`` writes it), then read back into an ``EpisodeRecord``.

``run_episode`` is what a worker process or a Ray task executes; its job and its record are
plain frozen data, so they cross process (and machine) boundaries as they are.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from langmp.config.options import MethodOptions
from langmp.config.run import RunSpec
from langmp.eval.failures import assign_failure
from langmp.methods.base import Method, TaskRequest
from langmp.sim.headless import use_headless_rendering
from langmp.tasks.suite import get_task


@dataclass(frozen=True)
class EpisodeJob:
    """What a worker needs to run one episode. ``out`` is the evaluation folder; the episode's
    run folder is ``out / folder``. ``video_fps`` None: no video. ``plots`` draws each
    attempt's DMP plot (about a second each; ``langmp plot`` draws them later from the
    records)."""

    task: str
    method: Method
    seed: int
    options: MethodOptions
    out: Path
    video_fps: float | None = None
    plots: bool = False

    @property
    def key(self) -> tuple[str, str, int]:
        return (self.task, self.method.name, self.seed)

    @property
    def folder(self) -> str:
        return f"runs/{self.method.name}/{self.task}/seed-{self.seed}"

    @property
    def thumbnail(self) -> str:
        return f"thumbnails/{self.method.name}--{self.task}--seed-{self.seed}.png"


@dataclass(frozen=True)
class EpisodeRecord:
    """One line of ``results.jsonl``."""

    task: str
    tags: tuple[str, ...]
    method: str
    seed: int
    success: bool | None
    feedback_rounds: int
    failure_mode: str | None
    failure_rule: str | None
    failure_reason: str | None
    episode_s: float
    """Wall time of the episode's own work (scene, robot, policies, Algorithm 1, checker)."""
    worker_s: float
    """Wall time in the worker from receiving the job to returning this record."""
    sim_s: float
    cost_usd: float | None
    model_usage: dict[str, Any] | None
    run_folder: str
    thumbnail: str | None
    check: str
    error: str | None
    evidence: dict[str, Any] = field(default_factory=dict)
    adapt: dict[str, Any] | None = None
    """LMP-Adapt's measures (``AdaptSummary.measures``); None without adaptation."""

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> EpisodeRecord:
        values = {k: data[k] for k in cls.__dataclass_fields__ if k in data}
        values["tags"] = tuple(values["tags"])
        return cls(**values)


def episode_spec(job: EpisodeJob) -> RunSpec:
    """The run spec of ``job``'s episode: the method's policies for the episode's options
    (a ``manual:`` model answers in the episode's own folder), into its run folder."""
    task = get_task(job.task)
    options = job.options.for_episode(job.folder)
    return RunSpec(
        task.instruction,
        task.scene_name,
        job.seed,
        job.method.spec(options),
        job.out / job.folder,
        overwrite=True,
        video_fps=job.video_fps,
        plots=job.plots,
        task=task.name,
        method=job.method.name,
        options=options,
    )


def run_episode(job: EpisodeJob) -> EpisodeRecord:
    """Run one episode (in a worker) and return its ``results.jsonl`` record."""
    received = time.monotonic()
    use_headless_rendering()
    task = get_task(job.task)
    spec = episode_spec(job)
    started = time.monotonic()
    outcome = job.method.run_task(
        TaskRequest(
            task,
            spec,
            spec.out,
            video_fps=job.video_fps,
            plots=job.plots,
            thumbnail=job.out / job.thumbnail,
        )
    )
    episode_s = time.monotonic() - started
    run = outcome.run
    summary = run.summary if run is not None else None
    assignment = assign_failure(outcome.evidence) if outcome.evidence is not None else None
    usage = (
        asdict(summary.model_usage)
        if summary is not None and summary.model_usage is not None
        else None
    )
    return EpisodeRecord(
        task=task.name,
        tags=task.tag_names,
        method=job.method.name,
        seed=job.seed,
        success=outcome.success,
        feedback_rounds=summary.feedback_rounds if summary is not None else 0,
        failure_mode=assignment.mode.value if assignment else None,
        failure_rule=assignment.rule if assignment else None,
        failure_reason=assignment.reason if assignment else None,
        episode_s=episode_s,
        worker_s=time.monotonic() - received,
        sim_s=outcome.sim_s,
        cost_usd=usage["cost_usd"] if usage else None,
        model_usage=usage,
        run_folder=job.folder,
        thumbnail=job.thumbnail if run is not None else None,
        check=outcome.check,
        error=outcome.error,
        evidence=outcome.evidence.to_json() if outcome.evidence is not None else {},
        adapt=summary.adapt.measures()
        if summary is not None and summary.adapt is not None
        else None,
    )
