"""One run on any robot: ``run_agent`` wires a robot, policies, a run folder, an optional
checker and video recorder to Algorithm 1; ``run_scene`` is the same for the built-in MuJoCo
tabletop (it builds the ``SimRobot``, the scene's checker and the video).

A run folder is created only once every input has been validated and every model has loaded;
``overwrite`` replaces an earlier run's files only at that moment.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from langmp.agent.config import AgentConfig
from langmp.agent.loop import History, LMPAgent, RunResult
from langmp.agent.run_folder import (
    RECORDED_TRANSCRIPT,
    RunFolder,
    RunSummary,
    check_run_folder,
)
from langmp.app.compose import Policies, build_policies, check_sim_judge, sim_judge
from langmp.app.spec import AgentKind, PolicySpec
from langmp.baselines.trajgen.agent import TrajGenAgent
from langmp.checkers.base import CheckResult, TaskChecker
from langmp.errors import InvalidInputError, LangmpError
from langmp.ground_truth import GroundTruthRobot
from langmp.policy.calls import PolicyCall
from langmp.policy.judge import Judge
from langmp.policy.sim_judge import SimJudge
from langmp.robot import Robot
from langmp.sim.scene_spec import SceneSpec
from langmp.video import VideoRecorder


@dataclass(frozen=True)
class RunOutcome:
    """The run's result, its summary and folder, and the checker's verdict (None without one,
    or when the run failed before it was checked)."""

    result: RunResult
    summary: RunSummary
    folder: RunFolder
    check: CheckResult | None = None
    history: History | None = None
    """What the run leaves a next task in the same scene (None: a TrajGen run)."""


def run_agent(
    robot: Robot[Any],
    instruction: str,
    policies: Policies,
    *,
    out: Path,
    overwrite: bool = False,
    config: AgentConfig | None = None,
    checker: TaskChecker | None = None,
    recorder: VideoRecorder | None = None,
    scene: SceneSpec | str = "",
    seed: int | None = None,
    progress: Callable[[str], None] | None = None,
    on_call: Callable[[PolicyCall], None] | None = None,
    plots: bool = True,
    command: Sequence[str] = (),
    resume: bool = False,
    scene_script: str = "",
    history: History | None = None,
) -> RunOutcome:
    """Run ``instruction`` on ``robot`` and write the run folder ``out``.

    ``checker`` (it needs a robot with ground truth, ``langmp.ground_truth.GroundTruthRobot``)
    decides success; without one success is unknown. ``recorder`` records video through the
    robot's frame hook into ``out/video.mp4``. ``scene`` (a ``SceneSpec`` or its name) and
    ``seed`` are recorded in the summary, and ``command`` (the ``langmp`` arguments, if any) so
    the run can be resumed. ``history`` carries an earlier task's run in the same scene over
    (a chain's tasks; LMP agents only); ``scene_script`` says what a reactive task changes while it
    runs.
    ``out`` must be new or empty unless ``overwrite``; ``resume`` keeps its recorded
    transcript (``RECORDED_TRANSCRIPT``). ``--judge sim`` (``policies.spec``) builds the
    simulator judge here, from ``robot``, ``checker`` and ``scene`` (a ``SceneSpec`` then).
    """
    if checker is not None and not isinstance(robot, GroundTruthRobot):
        raise InvalidInputError(
            f"a checker needs a simulated robot with ground truth; {type(robot).__name__} has "
            "none (use a judge instead)"
        )
    scene_spec = scene if isinstance(scene, SceneSpec) else None
    check_sim_judge(policies.spec, robot, scene_spec)
    config = config or AgentConfig()
    spec = policies.spec
    config = replace(config, detector=policies.detector, orientation=spec.orientation)
    summary = RunSummary(
        task=instruction,
        scene=scene_spec.name if scene_spec is not None else str(scene),
        seed=seed,
        decomposer=_describe_decomposer(spec),
        generator=spec.generator.describe(),
        judge=spec.judge.describe(),
        ablation=spec.ablation,
        goal_form=spec.goal_form.value,
        orientation=spec.orientation.value,
        image_view=spec.image_view.describe(),
        robot=robot.description.name,
        command=list(command),
        cwd=str(Path.cwd()) if command else "",
        scene_script=scene_script,
    )
    keep = (RECORDED_TRANSCRIPT,) if resume else ()
    folder = RunFolder(out, summary, overwrite=overwrite, keep=keep)

    def record_call(call: PolicyCall) -> None:
        folder.add_call(call.line())
        if on_call is not None:
            on_call(call)

    policies.listeners.append(record_call)
    started = time.monotonic()
    judge = None
    carried: History | None = None
    result = RunResult((), False, 0)
    check: CheckResult | None = None
    try:
        policies.attach(folder.transcript, folder.usage)
        if checker is not None:
            checker.attach(robot)  # type: ignore[arg-type]
        judge = sim_judge(policies, robot, scene_spec, checker)
        agent = _agent(robot, policies, judge, config, folder, progress, plots, checker)
        if recorder is not None:
            with recorder:
                result = _run(agent, instruction, history)
            recorder.save(folder.video_path)
        else:
            result = _run(agent, instruction, history)
        if isinstance(agent, LMPAgent):
            carried = agent.history()
        if isinstance(robot, GroundTruthRobot):
            summary.sim_s = robot.ground_truth_time_s()
        if checker is not None:
            check = checker.check(robot)  # type: ignore[arg-type]
            summary.success = bool(result.finished and check.success)
            summary.check = check.details
        else:
            summary.success = None
            summary.check = "no checker for this scene; success is unknown"
        summary.timings_s = _timings(summary, time.monotonic() - started)
        summary.replayed_calls = policies.replayed_calls
        folder.write_summary()
    except LangmpError as error:  # after the folder exists: a failed run, not bad input
        summary.error = str(error)
        summary.success = False if checker is not None else None
        folder.write_summary()
        result = RunResult(result.completed, False, result.feedback_rounds, str(error))
    finally:
        if isinstance(judge, SimJudge):
            judge.close()
        policies.listeners.remove(record_call)
        folder.close()
    return RunOutcome(result, summary, folder, check, carried)


def _run(agent: LMPAgent | TrajGenAgent, instruction: str, history: History | None) -> RunResult:
    if isinstance(agent, LMPAgent):
        return agent.run(instruction, history)
    if history is not None:
        raise InvalidInputError("a TrajGen run cannot carry an earlier task's history over")
    return agent.run(instruction)


def run_scene(
    instruction: str,
    scene: SceneSpec | str,
    *,
    spec: PolicySpec | None = None,
    policies: Policies | None = None,
    out: Path,
    seed: int = 0,
    overwrite: bool = False,
    config: AgentConfig | None = None,
    checked: bool | None = None,
    video_fps: float | None = 12.0,
    progress: Callable[[str], None] | None = None,
    on_call: Callable[[PolicyCall], None] | None = None,
    plots: bool = True,
    model_options: dict[str, Any] | None = None,
    command: Sequence[str] = (),
    resume: bool = False,
) -> RunOutcome:
    """``run_agent`` on the MuJoCo tabletop holding ``scene`` (a ``SceneSpec``, or a built-in
    scene's name or a scene file, loaded with ``seed``), with video at ``video_fps`` (None:
    none). ``checked`` (default: whether ``scene`` is a built-in scene) scores the run with the
    built-in scene's checker of that name.

    Give ``policies`` (closed by the caller) or a ``spec`` to build them from (closed here).
    """
    from langmp.app.scenes import is_builtin, load_scene, scene_checker
    from langmp.sim import SimRobot

    if isinstance(scene, str):
        if checked is None:
            checked = is_builtin(scene)
        scene = load_scene(scene, seed)
    elif checked is None:
        checked = True
    check_run_folder(out, overwrite)
    owned = policies is None
    with SimRobot(scene) as robot:
        if policies is None:
            policies = build_policies(
                spec or PolicySpec(), description=robot.description, model_options=model_options
            )
        try:
            checker = scene_checker(scene.name, instruction) if checked else None
            camera = (config or AgentConfig()).camera
            recorder = VideoRecorder(robot, camera, video_fps) if video_fps else None
            return run_agent(
                robot,
                instruction,
                policies,
                out=out,
                overwrite=overwrite,
                config=config,
                checker=checker,
                recorder=recorder,
                scene=scene,
                seed=seed,
                progress=progress,
                on_call=on_call,
                plots=plots,
                command=command,
                resume=resume,
            )
        finally:
            if owned:
                policies.close()


def _describe_decomposer(spec: PolicySpec) -> str:
    if spec.agent is AgentKind.TRAJGEN:
        return "none (TrajGen)"
    return spec.decomposer.describe() if spec.decomposer is not None else "none (D/F)"


def _agent(
    robot: Robot[Any],
    policies: Policies,
    judge: Judge | None,
    config: AgentConfig,
    folder: RunFolder,
    progress: Callable[[str], None] | None,
    plots: bool,
    checker: TaskChecker | None,
) -> LMPAgent | TrajGenAgent:
    """The loop ``policies.spec.agent`` names, over the run's robot, policies and folder."""
    on_restore = getattr(checker, "restart", None)
    if policies.spec.agent is AgentKind.TRAJGEN:
        assert policies.programmer is not None  # build_policies loads it
        return TrajGenAgent(
            robot,
            policies.programmer,
            config=config,
            folder=folder,
            progress=progress,
            on_call=policies.notify,
            on_restore=on_restore,
        )
    if policies.spec.adapt is not None:
        from langmp.agent.adapt.agent import AdaptiveLMPAgent

        return AdaptiveLMPAgent(
            robot,
            policies.decomposer,
            policies.generator,
            judge,
            settings=policies.spec.adapt,
            config=config,
            dmp=policies.dmp,
            folder=folder,
            progress=progress,
            plots=plots,
            on_restore=on_restore,
        )
    return LMPAgent(
        robot,
        policies.decomposer,
        policies.generator,
        judge,
        config=config,
        dmp=policies.dmp,
        folder=folder,
        progress=progress,
        plots=plots,
        on_restore=on_restore,
    )


def _timings(summary: RunSummary, total_s: float) -> dict[str, float]:
    attempts = [a for s in summary.subtasks for a in s.attempts]
    return {
        "total": total_s,
        "planning": sum(a.planning_s for a in attempts),
        "execution": sum(a.execution_s for a in attempts),
        "judging": sum(a.judge_s for a in attempts),
    }
