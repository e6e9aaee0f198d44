"""One suite task on one seed, in the MuJoCo tabletop, into its own run folder: what
``langmp run --task`` and the harness's episodes both run, with the evidence the failure-mode
rules read."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Final

import numpy as np

from langmp.agent.config import AgentConfig
from langmp.agent.progress import Progress
from langmp.agent.records import load_trajectories
from langmp.agent.run_folder import RECORDED_TRANSCRIPT, SubtaskStatus
from langmp.agent.scene_records import SceneLook, load_scene_records
from langmp.config.run import RunSpec
from langmp.config.spec import PolicySpec
from langmp.policy.calls import PolicyCall
from langmp.run.agents import LMP_LOOP, AgentLoop
from langmp.run.evidence import AttemptEvidence, EpisodeEvidence
from langmp.run.policies import Policies, build_policies
from langmp.run.wiring import RunOutcome, run_agent
from langmp.tasks.task import Task

THUMBNAIL_WIDTH_PX: Final = 192


def _as_printed_m(value_m: float) -> float:
    """``value_m`` as the scene description prints it: to the millimeter, no negative zero."""
    return float(f"{value_m:.3f}") + 0.0


def seen_positions(
    looks: Sequence[SceneLook], scene_labels: dict[str, str]
) -> dict[str, tuple[float, float]]:
    """Where the first look (as its scene description printed it) put each scene object: by
    name, else (another detector numbers labels, "can 1") the first entry with that object's
    label. An object resting on another ("a can on the plate") matches by name only, as when
    this was read from the text of ``scenes.md``, whose label was then "can on the plate"."""
    first = looks[0].objects if looks else ()
    entries = [
        (
            o.name,
            o.label if o.support is None else None,
            (_as_printed_m(o.position_m[0]), _as_printed_m(o.position_m[1])),
        )
        for o in first
    ]
    seen: dict[str, tuple[float, float]] = {}
    for name, label in scene_labels.items():
        exact = [xy for n, _, xy in entries if n == name]
        same_label = [xy for _, lab, xy in entries if lab == label]
        if exact or same_label:
            seen[name] = (exact or same_label)[0]
    return seen


def _attempt_evidence(root: Path, summary: Any) -> tuple[AttemptEvidence, ...]:
    found = []
    for record in summary.subtasks:
        if record.status is SubtaskStatus.REPLACED or not record.attempts:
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
                last.subtask, last.goal_object, end, contacts, record.status is SubtaskStatus.UNSAFE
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
    progress: Progress | None = None,
    on_call: Callable[[PolicyCall], None] | None = None,
    resume: bool = False,
    thumbnail: Path | None = None,
    policies: Policies | None = None,
    on_robot: Callable[[Any], None] | None = None,
    loop: AgentLoop = LMP_LOOP,
    run_spec: RunSpec | None = None,
) -> tuple[RunOutcome, EpisodeEvidence]:
    """Run ``task`` on seed ``seed`` into the run folder ``out``; the run's outcome and the
    evidence the failure-mode rules read. ``langmp run --task`` and the harness both run here.

    ``policies`` (closed by the caller) are built from ``spec`` for the robot when not given.
    ``on_robot`` sees the robot before the loop starts (a recorder attaching its listeners).
    ``loop`` runs the instruction (default Algorithm 1); ``run_spec`` goes to ``spec.json``.
    """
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
                loop=loop,
                run_spec=run_spec,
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
        seen_xy_m=seen_positions(load_scene_records(outcome.folder.scene_records_path), labels),
        subtasks=tuple(s.subtask for s in summary.subtasks),
        attempts=_attempt_evidence(outcome.folder.root, summary),
        finished=bool(outcome.result.finished),
        success=summary.success,
        check=summary.check,
        check_metrics={k: float(v) for k, v in outcome.check.metrics.items()}
        if outcome.check is not None
        else {},
        error=summary.error,
        stopped_by=summary.stopped_by,
    )
    return outcome, evidence
