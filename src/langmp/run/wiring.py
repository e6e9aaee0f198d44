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
from langmp.agent.progress import Progress
from langmp.agent.records import write_json_atomically
from langmp.agent.run_folder import (
    RECORDED_TRANSCRIPT,
    RunFolder,
    RunSummary,
    check_run_folder,
)
from langmp.checkers.base import CheckResult, TaskChecker
from langmp.config.run import SPEC_FILE, RunSpec
from langmp.config.spec import PolicySpec
from langmp.errors import InvalidInputError, LangmpError
from langmp.ground_truth import GroundTruthRobot
from langmp.policy.calls import PolicyCall
from langmp.policy.sim_judge import SimJudge
from langmp.robot import Robot
from langmp.run.agents import LMP_LOOP, AgentContext, AgentLoop
from langmp.run.policies import Policies, build_policies, check_sim_judge, sim_judge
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
    """What the run leaves a next task in the same scene (None: a loop that keeps none)."""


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
    progress: Progress | None = None,
    on_call: Callable[[PolicyCall], None] | None = None,
    plots: bool = True,
    command: Sequence[str] = (),
    resume: bool = False,
    scene_script: str = "",
    history: History | None = None,
    loop: AgentLoop = LMP_LOOP,
    run_spec: RunSpec | None = None,
) -> RunOutcome:
    """Run ``instruction`` on ``robot`` and write the run folder ``out``.

    Args:
        robot: any ``langmp.robot.Robot``; a checker needs one with ground truth.
        instruction: what the robot should do, in plain language.
        policies: the run's decomposer, generator, judge and detector (``build_policies``).
        out: the run folder; new or empty unless ``overwrite``.
        loop: which loop runs the instruction (default Algorithm 1; a method brings its own).
        run_spec: the command's spec, written to ``out/spec.json`` (``langmp run --resume``
            reads it back).

    Returns:
        The run's result, its summary and folder, and the checker's verdict.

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
    if history is not None and not loop.carries_history:
        raise InvalidInputError(f"a {loop.name} run cannot carry an earlier task's history over")
    scene_spec = scene if isinstance(scene, SceneSpec) else None
    check_sim_judge(policies.spec, robot, scene_spec)
    config = config or AgentConfig()
    spec = policies.spec
    config = replace(
        config, detector=policies.detector, orientation=spec.orientation, prompts=spec.prompts
    )
    summary = RunSummary(
        task=instruction,
        scene=scene_spec.name if scene_spec is not None else str(scene),
        seed=seed,
        decomposer=loop.decomposer or _describe_decomposer(spec),
        generator=spec.generator.describe(),
        judge=spec.judge.describe(),
        ablation=loop.ablation or spec.ablation,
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
    if run_spec is not None:
        write_json_atomically(folder.root / SPEC_FILE, run_spec.to_json())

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
        context = AgentContext(
            robot,
            policies,
            judge,
            config,
            folder,
            progress,
            plots,
            getattr(checker, "restart", None),
        )
        agent = loop.build(context)
        if recorder is not None:
            with recorder:
                result = agent.run(instruction, history)
            recorder.save(folder.video_path)
        else:
            result = agent.run(instruction, history)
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
    progress: Progress | None = None,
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
    from langmp.run.scenes import is_builtin, load_scene, scene_checker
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
    return spec.decomposer.describe() if spec.decomposer is not None else "none (D/F)"


def _timings(summary: RunSummary, total_s: float) -> dict[str, float]:
    attempts = [a for s in summary.subtasks for a in s.attempts]
    return {
        "total": total_s,
        "planning": sum(a.planning_s for a in attempts),
        "execution": sum(a.execution_s for a in attempts),
        "judging": sum(a.judge_s for a in attempts),
    }
