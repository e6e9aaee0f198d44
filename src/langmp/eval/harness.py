"""``run_eval``: every (task, method, seed) episode of an ``EvalSpec``, on a backend, into one
evaluation folder, then Table I, the charts and the report from ``results.jsonl``.

Layout of ``out``::

    eval.json            what was asked (model, judge, detector, video): a rerun must match
    results.jsonl        one line per finished episode (``EpisodeRecord``)
    runs/METHOD/TASK/seed-N/   each episode's run folder, as ``langmp run`` writes it
    thumbnails/          the last video frame of each episode
    table.md, table.csv, summary.json, failures.png, report.html

A rerun with the same ``out`` skips the episodes that have a line and runs the others again.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from langmp.agent.records import write_json_atomically
from langmp.config.options import MethodOptions
from langmp.errors import InvalidInputError
from langmp.eval.backends import BackendName, EpisodeBackend, make_backend
from langmp.eval.episode import EpisodeJob, EpisodeRecord
from langmp.eval.report import write_report
from langmp.eval.results import ResultsFile
from langmp.eval.tables import Table, make_provenance, write_tables
from langmp.methods.registry import Method
from langmp.run.policies import build_policies
from langmp.tasks.suite import Task

MAX_TRIALS = 1000


@dataclass(frozen=True)
class EvalSpec:
    """One ``langmp eval``: ``trials`` seeds 0..trials-1 of every task for every method."""

    tasks: tuple[Task, ...]
    methods: tuple[Method, ...]
    options: MethodOptions
    trials: int
    out: Path
    workers: int = 1
    backend: BackendName = "process"
    ray_address: str | None = None
    video_fps: float | None = 12.0
    plots: bool = False

    def __post_init__(self) -> None:
        if not self.tasks or not self.methods:
            raise InvalidInputError("an evaluation needs at least one task and one method")
        if not 1 <= self.trials <= MAX_TRIALS:
            raise InvalidInputError(f"--trials must be in 1..{MAX_TRIALS}, got {self.trials}")
        if self.workers < 1:
            raise InvalidInputError(f"--workers must be at least 1, got {self.workers}")
        console = [
            text
            for text in (self.options.model, self.options.judge.flag())
            if text is not None and text.strip().lower() in ("manual:-", "human")
        ]
        if console and self.workers > 1:
            raise InvalidInputError(
                f"{console[0]!r} answers on the console, where the requests of "
                f"{self.workers} parallel episodes would interleave; use manual:DIR (or "
                "human:DIR), which gives each episode its own request folder, or --workers 1"
            )

    def jobs(self) -> list[EpisodeJob]:
        """Every episode, in table order: task, then method, then seed."""
        return [
            EpisodeJob(t.name, m, seed, self.options, self.out, self.video_fps, self.plots)
            for t in self.tasks
            for m in self.methods
            for seed in range(self.trials)
        ]

    def settings(self) -> dict[str, Any]:
        """What every episode in ``out`` must share, whatever tasks and methods a rerun adds."""
        return {
            "model": self.options.model,
            "judge": self.options.judge.flag(),
            "detector": self.options.detector.describe(),
            "video_fps": self.video_fps,
        }


@dataclass
class EvalOutcome:
    table: Table
    ran: int
    skipped: int
    crashed: list[str] = field(default_factory=list)


def check_settings(out: Path, wanted: dict[str, Any]) -> None:
    """Refuse an ``out`` whose recorded settings differ from ``wanted`` (its episodes could not
    be resumed into the same tables), then record ``wanted`` there."""
    path = out / "eval.json"
    if path.is_file():
        recorded = json.loads(path.read_text("utf-8"))
        differ = sorted(k for k in wanted if recorded.get(k) != wanted[k])
        if differ:
            shown = ", ".join(f"{k} {recorded.get(k)!r} (now {wanted[k]!r})" for k in differ)
            raise InvalidInputError(
                f"--out {str(out)!r} holds an evaluation with {shown}; rerun with the same "
                "settings to resume it, or pass a new --out"
            )
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomically(path, json.dumps(wanted, indent=2) + "\n")


def check_methods(spec: EvalSpec) -> None:
    """Build every method's policies once before anything runs (bad strings, missing keys)."""
    for method in spec.methods:
        job = EpisodeJob(spec.tasks[0].name, method, 0, spec.options, spec.out)
        build_policies(method.spec(job.options.for_episode(job.folder))).close()


ProgressCallback = Callable[[EpisodeRecord | None, int, int], None]


def run_eval(
    spec: EvalSpec,
    *,
    on_progress: ProgressCallback | None = None,
    backend: EpisodeBackend | None = None,
) -> EvalOutcome:
    """Run every unfinished episode of ``spec`` and write the tables and the report.

    ``on_progress(record, done, total)`` is called once before the first episode (record None)
    and after each one. ``backend`` replaces the one ``spec`` names.
    """
    for method in spec.methods:
        method.spec(spec.options)
    check_settings(spec.out, spec.settings())
    check_methods(spec)
    results = ResultsFile(spec.out / "results.jsonl")
    jobs = spec.jobs()
    todo = [j for j in jobs if j.key not in results]
    skipped = len(jobs) - len(todo)
    outcome_crashed: list[str] = []
    done = skipped
    if on_progress is not None:
        on_progress(None, done, len(jobs))

    def on_result(record: EpisodeRecord) -> None:
        nonlocal done
        results.add(record)
        done += 1
        if on_progress is not None:
            on_progress(record, done, len(jobs))

    def on_crash(job: EpisodeJob, error: BaseException) -> None:
        outcome_crashed.append(f"{job.folder}: {type(error).__name__}: {error}")

    try:
        runner = backend or make_backend(spec.backend, spec.workers, spec.ray_address)
        runner.run(todo, on_result, on_crash)
        results.rewrite_sorted([j.key for j in jobs])
    finally:
        results.close()
    table = write_outputs(spec, list(results.records.values()))
    return EvalOutcome(table, len(todo) - len(outcome_crashed), skipped, outcome_crashed)


def write_outputs(spec: EvalSpec, records: Sequence[EpisodeRecord]) -> Table:
    """Table I, its CSV, ``summary.json``, ``failures.png`` and ``report.html`` from the
    records of ``spec``'s tasks and methods, in the plan's order."""
    order = {j.key: i for i, j in enumerate(spec.jobs())}
    chosen = sorted(
        (r for r in records if (r.task, r.method, r.seed) in order),
        key=lambda r: order[(r.task, r.method, r.seed)],
    )
    provenance = make_provenance(
        spec.methods, spec.options.model, spec.options.judge, spec.trials, spec.options
    )
    table = Table(spec.tasks, spec.methods, tuple(chosen), provenance)
    write_tables(table, spec.out)
    write_report(table, spec.out)
    return table
