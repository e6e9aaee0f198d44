"""One episode: a task, a method and a seed, run in the MuJoCo tabletop into its own run folder
(exactly as ``langmp run --task`` writes it), then read back into an ``EpisodeRecord``.

``run_episode`` is what a worker process or a Ray task executes; its job and its record are
plain frozen data, so they cross process (and machine) boundaries as they are.
"""

from __future__ import annotations

import os
import re
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Final

import numpy as np

from langmp.agent.run_folder import RECORDED_TRANSCRIPT
from langmp.app.spec import AgentKind, PolicySpec

if TYPE_CHECKING:
    from langmp.app.compose import Policies
    from langmp.app.run import RunOutcome
    from langmp.policy.calls import PolicyCall
    from langmp.sim import SimRobot
from langmp.dmp import Orientation
from langmp.eval.failures import AttemptEvidence, EpisodeEvidence, assign_failure
from langmp.eval.methods import Method, MethodOptions
from langmp.eval.suite import Task, get_task
from langmp.policy.goal import GoalForm

THUMBNAIL_WIDTH_PX: Final = 192
_SEEN = re.compile(
    r"^- (?P<name>.+?): there is an? (?P<label>.+?) located at "
    r"\(x (?P<x>-?[\d.]+), y (?P<y>-?[\d.]+), z -?[\d.]+\) m",
    re.MULTILINE,
)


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


def per_episode_model(model: str | None, folder: str) -> str | None:
    """``manual:DIR`` answers each episode's requests in its own ``DIR/<episode>`` so that
    parallel episodes never share a request folder; any other model string is kept."""
    if model is None or not model.startswith("manual:") or model == "manual:-":
        return model
    return f"{model}/{folder}"


def per_episode_judge(judge: str, folder: str) -> str:
    kind, sep, rest = judge.partition(":")
    if sep and kind.strip().lower() == "human":
        return f"human:{rest.strip()}/{folder}"
    if sep and kind.strip().lower() == "vlm":
        return f"vlm:{per_episode_model(rest.strip(), folder)}"
    return judge


def episode_options(job: EpisodeJob) -> MethodOptions:
    o = job.options
    return MethodOptions(
        per_episode_model(o.model, job.folder),
        per_episode_judge(o.judge, job.folder),
        o.detector,
        o.policy_server,
        o.time_limit_s,
        o.model_latency,
    )


def run_command(
    task: str, seed: int, spec: PolicySpec, out: Path, fps: float | None, plots: bool = True
) -> list[str]:
    """The ``langmp run`` arguments that run this episode again (``langmp run --resume``)."""
    judge = spec.judge
    judge_text = {"none": "none", "human": "human", "sim": "sim"}.get(judge.kind) or (
        f"human:{(judge.model or '').removeprefix('manual:')}"
        if judge.kind == "manual"
        else f"vlm:{judge.model}"
    )
    generator = spec.generator.model or "rule-based"
    decomposer = (spec.decomposer.model or "rule-based") if spec.decomposer else generator
    command = ["run", "--task", task, "--seed", str(seed)]
    if spec.agent is not AgentKind.LMP:
        command += ["--method", spec.agent.value, "--model", generator]
    else:
        command += ["--decomposer", decomposer, "--generator", generator]
    command += ["--judge", judge_text]
    command += ["--detector", f"vlm:{spec.detector.model}" if spec.detector.model else "sim"]
    if spec.decomposer is None and spec.agent is AgentKind.LMP:
        command.append("--decomposer-free")
    if spec.generator.tools:
        command += ["--generator-tools", ",".join(t.value for t in spec.generator.tools)]
        command += ["--max-tool-calls", str(spec.generator.max_tool_calls)]
    if spec.goal_form is not GoalForm.PAPER:
        command += ["--goal-form", spec.goal_form.value]
    if spec.orientation is not Orientation.EULER:
        command += ["--orientation", spec.orientation.value]
    if spec.image_view.overlay:
        command.append("--image-overlay")
    if spec.image_view.width_px is not None:
        command += ["--image-width", str(spec.image_view.width_px)]
    if spec.adapt is not None:
        latency = spec.adapt.model_latency_s
        command += ["--adapt", "--model-latency", "real" if latency is None else f"{latency:g}"]
    command += ["--out", str(out), "--overwrite"]
    command += ["--no-video"] if fps is None else ["--fps", f"{fps:g}"]
    return command if plots else [*command, "--no-plots"]


def seen_positions(scenes_md: str, scene_labels: dict[str, str]) -> dict[str, tuple[float, float]]:
    """Where the first scene description put each scene object: by name, else (another
    detector numbers labels, "can 1") the first entry with that object's label."""
    first = scenes_md.split("\n## ")[1] if "\n## " in scenes_md else ""
    entries = [
        (m["name"], m["label"], (float(m["x"]), float(m["y"]))) for m in _SEEN.finditer(first)
    ]
    seen: dict[str, tuple[float, float]] = {}
    for name, label in scene_labels.items():
        exact = [xy for n, _, xy in entries if n == name]
        same_label = [xy for _, lab, xy in entries if lab == label]
        if exact or same_label:
            seen[name] = (exact or same_label)[0]
    return seen


def _attempt_evidence(root: Path, summary: Any) -> tuple[AttemptEvidence, ...]:
    from langmp.agent.records import load_trajectories

    found = []
    for record in summary.subtasks:
        if record.status == "replaced" or not record.attempts:
            continue
        last = record.attempts[-1]
        end: tuple[float, float] | None = None
        contacts: tuple[tuple[str, str], ...] = ()
        if last.executed and last.trajectory:
            saved = load_trajectories(root / last.trajectory)
            if len(saved.measured_poses):
                end = (float(saved.measured_poses[-1, 0]), float(saved.measured_poses[-1, 1]))
            contacts = tuple((str(a), str(b)) for a, b in saved.contact_bodies)
        found.append(
            AttemptEvidence(
                last.subtask, last.goal_object, end, contacts, record.status == "unsafe"
            )
        )
    return tuple(found)


def _save_thumbnail(rgb: np.ndarray, path: Path) -> None:
    from PIL import Image

    image = Image.fromarray(np.asarray(rgb, dtype=np.uint8))
    height = round(image.height * THUMBNAIL_WIDTH_PX / image.width)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".tmp.png")
    image.resize((THUMBNAIL_WIDTH_PX, height)).save(temporary)
    os.replace(temporary, path)


def run_task_episode(
    task: Task,
    spec: PolicySpec,
    seed: int,
    out: Path,
    *,
    video_fps: float | None,
    command: list[str],
    plots: bool = True,
    overwrite: bool = False,
    progress: Callable[[str], None] | None = None,
    on_call: Callable[[PolicyCall], None] | None = None,
    resume: bool = False,
    thumbnail: Path | None = None,
    policies: Policies | None = None,
    on_robot: Callable[[SimRobot], None] | None = None,
) -> tuple[RunOutcome, EpisodeEvidence]:
    """Run ``task`` on seed ``seed`` into the run folder ``out``; the run's outcome and the
    evidence the failure-mode rules read. ``langmp run --task`` and the harness both run here.

    ``policies`` (closed by the caller) are built from ``spec`` for the robot when not given.
    ``on_robot`` sees the robot before Algorithm 1 starts (a recorder attaching its listeners).
    """
    from langmp.agent.config import AgentConfig
    from langmp.app.compose import build_policies
    from langmp.app.run import run_agent
    from langmp.sim import SimRobot
    from langmp.sim.scene_script import ScriptDriver
    from langmp.video import VideoRecorder

    scene = task.scene(seed)
    recorded = out / RECORDED_TRANSCRIPT if resume else None
    with SimRobot(scene) as robot:
        if on_robot is not None:
            on_robot(robot)
        true_xy = {
            n: (float(p.position_m[0]), float(p.position_m[1]))
            for n, p in robot.ground_truth_object_poses().items()
        }
        script = task.script(scene, seed) if task.script is not None else None
        driver = ScriptDriver(robot, script) if script is not None else None
        if driver is not None:
            driver.attach()
        owned = policies is None
        if policies is None:
            policies = build_policies(
                spec,
                description=robot.description,
                recorded=recorded if recorded is not None and recorded.is_file() else None,
            )
        try:
            checker = task.make_checker(scene)
            camera = AgentConfig().camera
            recorder = VideoRecorder(robot, camera, video_fps) if video_fps else None
            outcome = run_agent(
                robot,
                task.instruction,
                policies,
                out=out,
                overwrite=overwrite,
                checker=checker,
                recorder=recorder,
                scene=scene,
                seed=seed,
                progress=progress,
                on_call=on_call,
                command=command,
                resume=resume,
                plots=plots,
                scene_script=script.describe() if script is not None else "",
            )
            if thumbnail is not None:
                frames = recorder.frames if recorder is not None else []
                rgb = frames[-1] if frames else robot.observe().frames[camera].rgb
                _save_thumbnail(rgb, thumbnail)
        finally:
            if owned:
                policies.close()
    summary = outcome.summary
    if driver is not None and summary.adapt is not None and driver.event_times_s:
        from langmp.agent.adapt.records import reaction

        latency, motion = reaction(summary.adapt, min(driver.event_times_s.values()))
        summary.adapt.reaction_latency_s, summary.adapt.change_motion = latency, motion
        outcome.folder.write_summary()
    labels = {o.name: o.resolved_label for o in scene.objects}
    evidence = EpisodeEvidence(
        task_objects=task.objects(scene),
        scene_objects=tuple(labels),
        labels=labels,
        true_xy_m=true_xy,
        seen_xy_m=seen_positions(outcome.folder.scenes_path.read_text("utf-8"), labels),
        subtasks=tuple(s.subtask for s in summary.subtasks),
        attempts=_attempt_evidence(outcome.folder.root, summary),
        finished=bool(outcome.result.finished),
        success=summary.success,
        check=summary.check,
        check_metrics={k: float(v) for k, v in outcome.check.metrics.items()}
        if outcome.check is not None
        else {},
        error=summary.error,
    )
    return outcome, evidence


def run_episode(job: EpisodeJob) -> EpisodeRecord:
    """Run one episode (in a worker) and return its ``results.jsonl`` record."""
    received = time.monotonic()
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
    if job.method.run_episode is not None:
        job.method.spec(episode_options(job))
        record: EpisodeRecord = job.method.run_episode(job)
        return replace(record, worker_s=time.monotonic() - received)
    task = get_task(job.task)
    spec = job.method.spec(episode_options(job))
    folder = job.out / job.folder
    started = time.monotonic()
    outcome, evidence = run_task_episode(
        task,
        spec,
        job.seed,
        folder,
        video_fps=job.video_fps,
        command=run_command(task.name, job.seed, spec, folder, job.video_fps, job.plots),
        plots=job.plots,
        overwrite=True,
        thumbnail=job.out / job.thumbnail,
    )
    episode_s = time.monotonic() - started
    summary = outcome.summary
    assignment = assign_failure(evidence)
    usage = asdict(summary.model_usage) if summary.model_usage is not None else None
    return EpisodeRecord(
        task=task.name,
        tags=task.tag_names,
        method=job.method.name,
        seed=job.seed,
        success=summary.success,
        feedback_rounds=summary.feedback_rounds,
        failure_mode=assignment.mode.value if assignment else None,
        failure_rule=assignment.rule if assignment else None,
        failure_reason=assignment.reason if assignment else None,
        episode_s=episode_s,
        worker_s=time.monotonic() - received,
        sim_s=summary.sim_s,
        cost_usd=usage["cost_usd"] if usage else None,
        model_usage=usage,
        run_folder=job.folder,
        thumbnail=job.thumbnail,
        check=summary.check,
        error=summary.error,
        evidence=evidence.to_json(),
        adapt=summary.adapt.measures() if summary.adapt is not None else None,
    )
