"""The run folder: everything a run leaves behind, written as it happens.

Layout::

    RUN/summary.json         task, policies, subtasks with every attempt, success, timings
    RUN/scenes.md            every scene description the policy read, in order
    RUN/transcript.jsonl     every model call (written by the model layer)
    RUN/plots/NN-ATTEMPT-SUBTASK.png   per attempt: each DoF and its basis activations
    RUN/video.mp4            the whole run from the front camera

``summary.json`` is rewritten after every event, so a run stopped halfway still explains
itself.
"""

from __future__ import annotations

import json
import re
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from langmp.dmp import CartesianDMP
from langmp.dmp.plot import plot_trajectories
from langmp.robot import ExecutionResult
from langmp.trajectory import CartesianTrajectory


@dataclass
class AttemptRecord:
    """One try at a subtask: what was planned, whether it was safe, ran, and was accepted."""

    attempt: int
    subtask: str
    goal_object: str = ""
    goal: list[float] = field(default_factory=list)
    dz_m: float = 0.0
    dyaw_rad: float = 0.0
    duration_s: float = 0.0
    reason: str = ""
    safety: str | None = None
    executed: bool = False
    execution: str = ""
    verdict: str = ""
    feedback: str | None = None
    plot: str | None = None
    planning_s: float = 0.0
    execution_s: float = 0.0
    judge_s: float = 0.0


@dataclass
class SubtaskRecord:
    subtask: str
    reason: str = ""
    attempts: list[AttemptRecord] = field(default_factory=list)
    accepted: bool = False


@dataclass
class RunSummary:
    task: str
    scene: str
    seed: int | None
    decomposer: str
    generator: str
    judge: str
    ablation: str
    subtasks: list[SubtaskRecord] = field(default_factory=list)
    calls: list[str] = field(default_factory=list)
    feedback_rounds: int = 0
    finished: bool = False
    success: bool | None = None
    check: str = ""
    error: str | None = None
    started_at: str = ""
    wall_s: float = 0.0
    sim_s: float = 0.0
    timings_s: dict[str, float] = field(default_factory=dict)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-")[:48] or "subtask"


class RunFolder:
    """Writes one run's artefacts under ``root``."""

    def __init__(self, root: Path, summary: RunSummary) -> None:
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        (self.root / "plots").mkdir(exist_ok=True)
        self.summary = summary
        self.summary.started_at = time.strftime("%Y-%m-%dT%H:%M:%S")
        self._started = time.monotonic()
        self.scenes_path.write_text(f"# Scene descriptions for: {summary.task}\n", "utf-8")
        self.write_summary()

    @property
    def summary_path(self) -> Path:
        return self.root / "summary.json"

    @property
    def scenes_path(self) -> Path:
        return self.root / "scenes.md"

    @property
    def transcript_path(self) -> Path:
        return self.root / "transcript.jsonl"

    @property
    def video_path(self) -> Path:
        return self.root / "video.mp4"

    def add_scene(self, heading: str, description: str) -> None:
        with self.scenes_path.open("a", encoding="utf-8") as handle:
            handle.write(f"\n## {heading}\n\n{description}\n")

    def add_call(self, line: str) -> None:
        self.summary.calls.append(line)
        self.write_summary()

    def plot_attempt(
        self,
        index: int,
        attempt: int,
        subtask: str,
        planned: CartesianTrajectory,
        result: ExecutionResult | None,
        dmp: CartesianDMP,
        duration_s: float,
        control_rate_hz: float,
    ) -> Path:
        """Each DoF of the planned DMP (and what the robot measured) with the bases."""
        trajectories = [planned]
        labels = ["DMP reference"]
        if result is not None and len(result.measured_poses) >= 2:
            measured = result.measured_poses
            times = planned.times_s[0] + np.arange(1, len(measured) + 1) / control_rate_hz
            zeros = np.zeros_like(measured)
            trajectories.append(CartesianTrajectory(times, measured, zeros, zeros))
            labels.append("measured")
        path = self.root / "plots" / f"{index:02d}-{attempt}-{_slug(subtask)}.png"
        plot_trajectories(
            trajectories, labels, dmp, duration_s, path, title=f"{subtask} (attempt {attempt})"
        )
        return path

    def write_summary(self) -> None:
        self.summary.wall_s = time.monotonic() - self._started
        data: dict[str, Any] = asdict(self.summary)
        temporary = self.summary_path.with_suffix(".json.tmp")
        temporary.write_text(json.dumps(data, indent=2, default=_jsonable), "utf-8")
        temporary.replace(self.summary_path)


def _jsonable(value: object) -> object:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)
