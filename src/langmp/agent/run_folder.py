"""The run folder: everything a run leaves behind, written as it happens.

Layout::

    RUN/summary.json         task, policies, subtasks with every attempt, success, timings
    RUN/scenes.md            every scene description the policy read, in order
    RUN/scene.json           the same looks as typed data: each detected object's name, label,
                             position, size, yaw (``langmp.agent.scene_records``)
    RUN/transcript.jsonl     every model call (written by the model layer) and every decision
                             of the decomposer, generator, safety check and judge, model-backed
                             or not (``decision``, ``safety``, ``execution`` events)
    RUN/plots/NN-ATTEMPT-SUBTASK.png    per attempt: each DoF and its basis activations (unless
                                        plots are off; `langmp plot RUN` draws them later)
    RUN/attempts/NN-ATTEMPT-SUBTASK.json  the DMP: weights per DoF with units, goal, offsets,
                                          duration, start pose, DMP configuration
    RUN/attempts/NN-ATTEMPT-SUBTASK.npz   commanded trajectory, measured poses, times, contacts
    RUN/motion/NN-ATTEMPT-SUBTASK-*.png   what the judge saw of the motion: frames during it
                                          (during-K) and the end effector's path (trace)
    RUN/video.mp4            the whole run from the front camera

A run folder belongs to one run: ``RunFolder`` refuses an existing folder that is not empty
(the old scenes, transcript and attempts would mix with the new ones); with ``overwrite=True``
it first deletes the files langmp writes there (``LANGMP_FILES``) and leaves anything else.

``summary.json`` is replaced atomically (temporary file, fsync, ``os.replace``) after every
event, ``scene.json`` after every look, and the transcript is appended and fsynced line by line,
so a run stopped halfway still explains itself and a crash never loses a finished subtask.
"""

from __future__ import annotations

import json
import re
import shutil
import threading
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from PIL import Image

from langmp.agent.records import (
    AttemptParameters,
    FloatArray,
    load_parameters,
    load_trajectories,
    measured_times,
    save_parameters,
    save_trajectories,
    write_json_atomically,
)
from langmp.agent.scene_records import SceneLook, dump_scene_records, scene_look
from langmp.dmp import CartesianDMP
from langmp.dmp.plot import plot_trajectories
from langmp.errors import InvalidInputError
from langmp.models.transcript import Transcript
from langmp.models.usage import UsageSummary, UsageTracker
from langmp.perception.scene import SceneState
from langmp.policy.generator import MotionPlan
from langmp.policy.judge import JudgeVerdict
from langmp.policy.motion_evidence import MotionEvidence
from langmp.robot import ExecutionResult
from langmp.trajectory import CartesianTrajectory

if TYPE_CHECKING:
    from langmp.agent.adapt.records import AdaptSummary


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
    verdict: JudgeVerdict = JudgeVerdict.NONE
    feedback: str | None = None
    plot: str | None = None
    parameters: str | None = None
    """Path (relative to the run folder) of the DMP's parameters JSON."""
    trajectory: str | None = None
    """Path of the commanded and measured trajectories (.npz)."""
    planning_s: float = 0.0
    execution_s: float = 0.0
    judge_s: float = 0.0

    @classmethod
    def for_plan(cls, attempt: int, subtask: str, plan: MotionPlan) -> AttemptRecord:
        """The record of a generator's plan, before it is rolled out."""
        return cls(
            attempt=attempt,
            subtask=subtask,
            goal_object=plan.goal_object,
            dz_m=plan.dz_m,
            dyaw_rad=plan.dyaw_rad,
            duration_s=plan.duration_s,
            reason=plan.reason,
        )


class SubtaskStatus(StrEnum):
    """How a subtask ended, as ``SubtaskRecord.status`` (``summary.json``) says."""

    PENDING = "pending"
    """Still being attempted (or the run stopped on an error during it)."""
    ACCEPTED = "accepted"
    """The judge accepted its last attempt."""
    UNJUDGED = "unjudged"
    """It ran inside the envelope in a judge-free run (J/F): nothing judged it."""
    EXHAUSTED = "exhausted"
    """The judge still had feedback after the last refinement; Algorithm 1 moves on
    (Pi <- Pi u phi_i) but the feedback is outstanding, so it is *not* accepted, nor completed:
    the decomposer is shown it as exhausted, with that feedback."""
    UNSAFE = "unsafe"
    """The safety check still refused it after the last refinement; the run stopped."""
    REPLACED = "replaced"
    """On a retry the decomposer proposed a different subtask (D/F: the generator a new
    sequence), recorded as a new ``SubtaskRecord``; this one's attempts got feedback. Also when a
    retry's decomposer said ``done`` instead: then no record follows, and the feedback of the
    last attempt stays in its record."""


@dataclass
class SubtaskRecord:
    """One subtask phi_i and its attempts.

    ``attempts[k].attempt`` is Algorithm 1's retry counter c, which counts refinements of the
    subtask slot: after a ``replaced`` record the next one's first attempt is not 0.
    ``accepted`` is True only for ``status`` accepted and unjudged (done with no feedback
    outstanding).
    """

    subtask: str
    reason: str = ""
    attempts: list[AttemptRecord] = field(default_factory=list)
    accepted: bool = False
    status: SubtaskStatus = SubtaskStatus.PENDING

    def settle(self, status: SubtaskStatus) -> None:
        """Set the final ``status`` and ``accepted`` with it."""
        self.status = status
        self.accepted = status in (SubtaskStatus.ACCEPTED, SubtaskStatus.UNJUDGED)


@dataclass
class RunSummary:
    task: str
    scene: str
    seed: int | None
    decomposer: str
    generator: str
    judge: str
    ablation: str
    goal_form: str = "paper"
    """What the generator could say about its goals: "paper" or "extended" (``GoalForm``)."""
    orientation: str = "euler"
    """How the DMPs set the tool's orientation: "euler" (yaw) or "quaternion" (``Orientation``)."""
    image_view: str = ""
    """How the generator was sent the image (``ImageView.describe``)."""
    robot: str = ""
    """The robot's ``RobotDescription.name``."""
    detector: str = ""
    """pi_class: what labelled and segmented the camera frames (set by the agent)."""
    prompts: int | None = None
    """The prompt set the policies were prompted with (``PromptSet``, ``--prompts``; set by the
    agent); None in runs recorded before prompt sets were numbered."""
    subtasks: list[SubtaskRecord] = field(default_factory=list)
    exhausted: list[str] = field(default_factory=list)
    """Subtasks Algorithm 1 moved on from with the judge's feedback outstanding."""
    calls: list[str] = field(default_factory=list)
    feedback_rounds: int = 0
    finished: bool = False
    success: bool | None = None
    check: str = ""
    error: str | None = None
    stopped_by: str | None = None
    """The ``AgentConfig`` bound that stopped the run as a failure ("max_subtasks",
    "max_attempts_total", "max_model_requests", "max_exhaustions_per_subtask"); None if none."""
    started_at: str = ""
    wall_s: float = 0.0
    sim_s: float = 0.0
    timings_s: dict[str, float] = field(default_factory=dict)
    model_usage: UsageSummary | None = None
    """Calls, tokens, latency percentiles and cost over every model call (None without models)."""
    command: list[str] = field(default_factory=list)
    """The ``langmp`` arguments that started the run, and the folder they were given in; what
    ``langmp run --resume`` runs again."""
    cwd: str = ""
    replayed_calls: int = 0
    """Model calls a resumed run answered from the earlier runs' transcript, not the provider."""
    scene_script: str = ""
    """What a reactive task's script changes while the run goes (``langmp.sim.scene_script``)."""
    adapt: AdaptSummary | None = None
    """LMP-Adapt's settings and measures (``langmp.agent.adapt``); None without adaptation."""


RECORDED_TRANSCRIPT = "transcript.previous.jsonl"
"""The model calls of the runs a resumed run continues (``langmp run --resume``)."""

SUMMARY_FILE = "summary.json"
SCENE_FILE = "scene.json"

LANGMP_FILES = (
    SUMMARY_FILE,
    "summary.json.tmp",
    "spec.json",
    "spec.json.tmp",
    "scenes.md",
    SCENE_FILE,
    f"{SCENE_FILE}.tmp",
    "transcript.jsonl",
    "transcript_images",
    "attempts",
    "plots",
    "motion",
    "video.mp4",
    ".video.partial.mp4",
    RECORDED_TRANSCRIPT,
)
"""What langmp writes in a run folder; ``overwrite`` deletes these and nothing else."""


def check_run_folder(root: Path, overwrite: bool = False) -> None:
    """Refuse (``InvalidInputError``) a ``root`` that is a file, or a folder in use unless
    ``overwrite``; nothing is changed (so the CLI can ask before anything starts)."""
    root = Path(root)
    if root.exists() and not root.is_dir():
        raise InvalidInputError(f"run folder {str(root)!r} is a file; pass a new --out folder")
    if not overwrite and root.is_dir() and any(root.iterdir()):
        raise InvalidInputError(
            f"run folder {str(root)!r} already exists and is not empty; pass a new --out "
            "folder, or --overwrite to delete the files of the earlier run in it"
        )


def prepare_run_folder(root: Path, overwrite: bool = False, keep: Sequence[str] = ()) -> None:
    """Make ``root`` a run folder: new, empty, or (``overwrite``) emptied of langmp's files but
    those named in ``keep``."""
    check_run_folder(root, overwrite)
    if overwrite and root.is_dir():
        for name in (n for n in LANGMP_FILES if n not in keep):
            path = root / name
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path)
            elif path.exists() or path.is_symlink():
                path.unlink()
    root.mkdir(parents=True, exist_ok=True)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-")[:48] or "subtask"


class RunFolder:
    """Writes one run's artefacts under ``root``; ``close()`` (or ``with``) closes the transcript.

    The transcript is the models layer's ``Transcript``, shared with every model of the run, so
    model round trips and the agent's decisions interleave in one file in the order they happened.
    """

    def __init__(
        self, root: Path, summary: RunSummary, *, overwrite: bool = False, keep: Sequence[str] = ()
    ) -> None:
        self.root = Path(root)
        prepare_run_folder(self.root, overwrite, keep)
        (self.root / "plots").mkdir(exist_ok=True)
        (self.root / "attempts").mkdir(exist_ok=True)
        self._lock = threading.RLock()
        self.summary = summary
        self.usage = UsageTracker()
        self.summary.started_at = time.strftime("%Y-%m-%dT%H:%M:%S")
        self._started = time.monotonic()
        self.scenes_path.write_text(f"# Scene descriptions for: {summary.task}\n", "utf-8")
        self._looks: list[SceneLook] = []
        write_json_atomically(self.scene_records_path, dump_scene_records(self._looks))
        self.transcript = Transcript(self.transcript_path)
        self.write_summary()

    def close(self) -> None:
        self.transcript.close()

    def __enter__(self) -> RunFolder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def record(self, event: str, **fields: Any) -> None:
        """Append one event to the transcript (durable before this returns)."""
        self.transcript.write(event, **fields)

    @property
    def summary_path(self) -> Path:
        return self.root / SUMMARY_FILE

    @property
    def scenes_path(self) -> Path:
        return self.root / "scenes.md"

    @property
    def scene_records_path(self) -> Path:
        return self.root / SCENE_FILE

    @property
    def transcript_path(self) -> Path:
        return self.root / "transcript.jsonl"

    @property
    def video_path(self) -> Path:
        return self.root / "video.mp4"

    def add_scene(self, heading: str, scene: SceneState, description: str) -> None:
        """Append one look: its ``description`` to ``scenes.md``, ``scene`` to ``scene.json``."""
        with self.scenes_path.open("a", encoding="utf-8") as handle:
            handle.write(f"\n## {heading}\n\n{description}\n")
        with self._lock:
            self._looks.append(scene_look(heading, scene))
            write_json_atomically(self.scene_records_path, dump_scene_records(self._looks))

    def add_call(self, line: str) -> None:
        with self._lock:
            self.summary.calls.append(line)
            self.write_summary()

    def attempt_stem(self, index: int, attempt: int, subtask: str) -> str:
        """File name stem shared by an attempt's plot, parameters and trajectories."""
        return f"{index:02d}-{attempt}-{_slug(subtask)}"

    def save_motion(self, stem: str, evidence: MotionEvidence) -> list[str]:
        """Write the key frames and the trace a judge saw; return their paths in the folder."""
        named = [(f"during-{i + 1}", f) for i, f in enumerate(evidence.key_frames)]
        if evidence.trace is not None:
            named.append(("trace", evidence.trace))
        paths = []
        for name, image in named:
            path = self.root / "motion" / f"{stem}-{name}.png"
            path.parent.mkdir(parents=True, exist_ok=True)
            Image.fromarray(image).save(path)
            paths.append(str(path.relative_to(self.root)))
        return paths

    def save_parameters(self, stem: str, record: AttemptParameters) -> str:
        """Write the DMP's parameters; return the path relative to the run folder."""
        path = self.root / "attempts" / f"{stem}.json"
        save_parameters(path, record)
        return str(path.relative_to(self.root))

    def save_trajectories(
        self,
        stem: str,
        commanded: CartesianTrajectory,
        result: ExecutionResult | None,
        control_rate_hz: float,
    ) -> str:
        """Write the commanded trajectory and what the robot measured (nothing if refused)."""
        measured = (
            result.measured_poses
            if result is not None
            else np.zeros((0, commanded.positions.shape[1]))
        )
        path = self.root / "attempts" / f"{stem}.npz"
        save_trajectories(
            path,
            result.commanded if result is not None else commanded,
            measured_times(commanded, len(measured), control_rate_hz),
            measured,
            result.contacts if result is not None else (),
        )
        return str(path.relative_to(self.root))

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
        measured = (
            result.measured_poses
            if result is not None
            else np.zeros((0, planned.positions.shape[1]))
        )
        path = self.root / "plots" / f"{self.attempt_stem(index, attempt, subtask)}.png"
        _plot_attempt(
            path,
            f"{subtask} (attempt {attempt})",
            planned,
            measured_times(planned, len(measured), control_rate_hz),
            measured,
            dmp,
            duration_s,
        )
        return path

    def write_summary(self) -> None:
        """Replace ``summary.json``; thread-safe (LMP-Adapt's requests record from workers)."""
        with self._lock:
            self.summary.wall_s = time.monotonic() - self._started
            if self.usage.records():
                self.summary.model_usage = self.usage.summary()
            data: dict[str, Any] = asdict(self.summary)
            text = json.dumps(data, indent=2, default=_jsonable)
            write_json_atomically(self.summary_path, text)


def _jsonable(value: object) -> object:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def _plot_attempt(
    path: Path,
    title: str,
    planned: CartesianTrajectory,
    measured_times_s: FloatArray,
    measured_poses: FloatArray,
    dmp: CartesianDMP,
    duration_s: float,
) -> None:
    trajectories, labels = [planned], ["DMP reference"]
    if len(measured_poses) >= 2:
        zeros = np.zeros_like(measured_poses)
        trajectories.append(CartesianTrajectory(measured_times_s, measured_poses, zeros, zeros))
        labels.append("measured")
    plot_trajectories(trajectories, labels, dmp, duration_s, path, title=title)


def plot_recorded_attempts(root: Path) -> list[Path]:
    """Draw the plot of every attempt recorded in the run folder ``root`` from its parameters
    and trajectories (for runs made without plots, such as ``langmp eval``'s by default), and
    point ``summary.json`` at them."""
    summary_path = Path(root) / SUMMARY_FILE
    try:
        summary = json.loads(summary_path.read_text("utf-8"))
    except (OSError, json.JSONDecodeError) as error:
        raise InvalidInputError(f"{str(root)!r} is not a run folder: {error}") from None
    drawn: list[Path] = []
    for subtask in summary.get("subtasks", []):
        for attempt in subtask.get("attempts", []):
            if not attempt.get("parameters") or not attempt.get("trajectory"):
                continue
            parameters = load_parameters(Path(root) / attempt["parameters"])
            saved = load_trajectories(Path(root) / attempt["trajectory"])
            relative = Path("plots") / (Path(attempt["trajectory"]).stem + ".png")
            _plot_attempt(
                Path(root) / relative,
                f"{parameters.label} (attempt {parameters.attempt})",
                saved.commanded,
                saved.measured_times_s,
                saved.measured_poses,
                parameters.cartesian_dmp(),
                parameters.duration_s,
            )
            attempt["plot"] = str(relative)
            drawn.append(Path(root) / relative)
    write_json_atomically(summary_path, json.dumps(summary, indent=2))
    return drawn
