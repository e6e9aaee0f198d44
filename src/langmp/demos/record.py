"""``langmp demos``: successful simulated episodes of suite tasks as a LeRobot dataset.

Each episode runs through the harness's episode runner (``langmp.eval.episode``) into its own
run folder under ``OUT/runs``; a ``FrameSampler`` on the robot records it. Only episodes the
task's checker scored successful become dataset episodes; a failure moves on to the next seed,
until ``per_task`` successes or ``max_seeds`` seeds. ``OUT/demos.jsonl`` records every episode
tried (task, seed, verdict, dataset episode), so ``--resume`` skips what is done.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import IO, Any, Final

from langmp.config.options import MethodOptions
from langmp.errors import InvalidInputError, LangmpError
from langmp.methods.base import Method, TaskRequest
from langmp.tasks.suite import Task

DEMOS_LOG: Final = "demos.jsonl"
SETTINGS: Final = "demos.json"
ROBOT_TYPE: Final = "franka_panda_mujoco"
MAX_PER_TASK: Final = 1000


@dataclass(frozen=True)
class DemosSpec:
    """One ``langmp demos``: up to ``per_task`` successes of each task from seeds
    0..max_seeds-1, by ``method``, sampled at ``fps`` Hz of simulated time into ``out``."""

    tasks: tuple[Task, ...]
    method: Method
    options: MethodOptions
    per_task: int
    max_seeds: int
    out: Path
    fps: int = 10
    camera: str = "front"
    overwrite: bool = False
    resume: bool = False

    def __post_init__(self) -> None:
        if not self.tasks:
            raise InvalidInputError("--tasks selects no task")
        if not 1 <= self.per_task <= MAX_PER_TASK:
            raise InvalidInputError(f"--per-task must be in 1..{MAX_PER_TASK}, got {self.per_task}")
        if self.max_seeds < self.per_task:
            raise InvalidInputError(
                f"--max-seeds {self.max_seeds} is fewer than --per-task {self.per_task}: each "
                "success takes a seed of its own"
            )
        if self.overwrite and self.resume:
            raise InvalidInputError("pass --overwrite or --resume, not both")
        self.method.spec(self.options)

    def settings(self) -> dict[str, Any]:
        """What a resumed run must share with the one it continues."""
        return {
            "method": self.method.name,
            "model": self.options.model,
            "judge": self.options.judge.describe(),
            "detector": self.options.detector.describe(),
            "policy_server": self.options.policy_server,
            "fps": self.fps,
            "camera": self.camera,
        }


@dataclass(frozen=True)
class Tried:
    """One line of ``demos.jsonl``."""

    task: str
    seed: int
    success: bool
    check: str
    run_folder: str
    episode_index: int | None
    frames: int
    error: str | None = None
    """Why the episode could not run (a seed whose scene cannot be drawn), if it could not."""


@dataclass(frozen=True)
class TaskDemos:
    """What one task gave: successes recorded and seeds tried (this run and earlier ones)."""

    task: str
    successes: int
    seeds_tried: int
    wanted: int

    @property
    def complete(self) -> bool:
        return self.successes >= self.wanted


def check_out(spec: DemosSpec) -> None:
    """A new ``out`` must be empty, unless ``--overwrite`` (start again) or ``--resume``."""
    from langmp.demos.lerobot_v3 import remove_dataset

    out = spec.out
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out {str(out)!r} is a file")
    used = out.is_dir() and any(out.iterdir())
    if spec.resume:
        if not (out / SETTINGS).is_file():
            raise InvalidInputError(f"--resume {str(out)!r}: it holds no langmp demos dataset")
        recorded = json.loads((out / SETTINGS).read_text("utf-8"))
        wanted = spec.settings()
        differ = sorted(k for k in wanted if recorded.get(k) != wanted[k])
        if differ:
            shown = ", ".join(f"{k} {recorded.get(k)!r} (now {wanted[k]!r})" for k in differ)
            raise InvalidInputError(f"--resume {str(out)!r} was recorded with {shown}")
    elif used and not spec.overwrite:
        raise InvalidInputError(
            f"--out {str(out)!r} is not empty: pass --resume to add to it or --overwrite to "
            "replace it"
        )
    elif used:
        if not (out / SETTINGS).is_file():
            raise InvalidInputError(
                f"--overwrite {str(out)!r}: it holds no langmp demos dataset ({SETTINGS}), so "
                "it is not removed; pass an empty or new --out"
            )
        remove_dataset(out)


def read_tried(out: Path) -> list[Tried]:
    """The episodes ``demos.jsonl`` records, the last line of each (task, seed); a last line
    torn by a kill is dropped (its seed runs again)."""
    path = out / DEMOS_LOG
    if not path.is_file():
        return []
    lines = [line for line in path.read_text("utf-8").splitlines() if line.strip()]
    last: dict[tuple[str, int], Tried] = {}
    for number, line in enumerate(lines, 1):
        try:
            tried = Tried(**json.loads(line))
        except (json.JSONDecodeError, TypeError):
            if number == len(lines):
                break
            raise InvalidInputError(f"{path}: line {number} is not an episode record") from None
        last[(tried.task, tried.seed)] = tried
    return list(last.values())


def record_demos(
    spec: DemosSpec, *, on_episode: Callable[[Tried, TaskDemos], None] | None = None
) -> list[TaskDemos]:
    """Run ``spec``; the per-task tally, in ``spec.tasks`` order."""
    from langmp.agent.records import write_json_atomically
    from langmp.demos.frames import FrameSampler
    from langmp.demos.lerobot_v3 import LeRobotWriter
    from langmp.eval.episode import EpisodeJob

    check_out(spec)
    spec.out.mkdir(parents=True, exist_ok=True)
    if spec.resume:
        writer = LeRobotWriter.open(spec.out)
    else:
        writer = LeRobotWriter(spec.out, spec.fps, ROBOT_TYPE)
        writer.create()
        write_json_atomically(spec.out / SETTINGS, json.dumps(spec.settings(), indent=2) + "\n")
    _drop_torn_tail(spec.out / DEMOS_LOG)
    tried = [t for t in read_tried(spec.out) if _kept(t, len(writer.episodes))]
    tallies = []
    with (spec.out / DEMOS_LOG).open("a", encoding="utf-8") as log:
        for task in spec.tasks:
            mine = [t for t in tried if t.task == task.name]
            successes = sum(t.success for t in mine)
            seed = max((t.seed for t in mine), default=-1) + 1
            while successes < spec.per_task and seed < spec.max_seeds:
                job = EpisodeJob(task.name, spec.method, seed, spec.options, spec.out)
                sampler = FrameSampler(spec.fps, spec.camera)
                try:
                    success, check = run_recorded(task, job, sampler.attach)
                except LangmpError as error:  # this seed only: the next one may run
                    record = Tried(task.name, seed, False, "", job.folder, None, 0, str(error))
                    _append(log, record)
                    seed += 1
                    if on_episode is not None:
                        on_episode(record, TaskDemos(task.name, successes, seed, spec.per_task))
                    continue
                frames = sampler.frames()
                record = Tried(
                    task.name,
                    seed,
                    success,
                    check,
                    job.folder,
                    len(writer.episodes) if success else None,
                    len(frames),
                )
                _append(log, record)  # first: see _kept
                if success:
                    writer.add_episode(frames, task.instruction)
                successes += success
                seed += 1
                if on_episode is not None:
                    on_episode(record, TaskDemos(task.name, successes, seed, spec.per_task))
            tallies.append(TaskDemos(task.name, successes, seed, spec.per_task))
    return tallies


def run_recorded(task: Task, job: Any, on_robot: Callable[[Any], None]) -> tuple[bool, str]:
    """Run ``job`` (an ``EpisodeJob``) the way the harness does, ``on_robot`` attached to its
    robot; the checker's verdict and its line."""
    from langmp.eval.episode import episode_spec

    spec = episode_spec(job)
    outcome = job.method.run_task(TaskRequest(task, spec, spec.out, on_robot=on_robot))
    return outcome.success is True, outcome.check


def _append(log: IO[str], record: Tried) -> None:
    log.write(json.dumps(asdict(record)) + "\n")
    log.flush()
    os.fsync(log.fileno())


def _drop_torn_tail(path: Path) -> None:
    """Cut a last line a kill left without its newline, so that appends start a line."""
    if path.is_file():
        data = path.read_bytes()
        if data and not data.endswith(b"\n"):
            path.write_bytes(data[: data.rfind(b"\n") + 1])


def _kept(tried: Tried, episodes: int) -> bool:
    """A success is logged before its episode is written; one whose episode the dataset does
    not hold (killed in between) is forgotten, so its seed runs again and logs anew."""
    return not tried.success or (tried.episode_index is not None and tried.episode_index < episodes)
