"""``langmp run``: one instruction (or one suite task) in a scene, with the policies one by one or
a method's; ``--resume DIR`` runs a stopped run again from its ``spec.json``.

Every input is parsed and validated into a ``RunSpec`` before the run folder is made, so bad
input exits 2 with a message and leaves nothing behind.
"""

from __future__ import annotations

import argparse
import re
import tempfile
import time
from pathlib import Path
from typing import Any, Final

from rich.console import Console
from rich.markup import escape

from langmp.agent.config import AgentConfig
from langmp.agent.progress import ProgressKind, ProgressLine
from langmp.agent.prompt_set import DEFAULT_PROMPT_SET, PromptSet
from langmp.agent.run_folder import check_run_folder
from langmp.cli.exit_codes import (
    EXIT_CODES_HELP,
    EXIT_SUCCESS,
    EXIT_TASK_FAILED,
    EXIT_UNCHECKED,
)
from langmp.cli.resume import resume_spec
from langmp.config.options import MethodOptions
from langmp.config.run import RunSpec, validate_fps, validate_instruction, validate_seed
from langmp.config.spec import RULE_BASED, PolicySpec
from langmp.errors import InvalidInputError
from langmp.methods.base import Method, TaskRequest
from langmp.methods.registry import get_method
from langmp.models.replay import ReplayBackend
from langmp.policy.calls import PolicyCall
from langmp.policy.image_view import ImageView
from langmp.policy.rule_based.grammar.references import check_instruction
from langmp.run.policies import Policies, build_policies, check_sim_judge
from langmp.run.robots import load_robot_factory, make_robot
from langmp.run.scenes import is_builtin, load_scene, scene_checker
from langmp.run.wiring import RunOutcome, run_agent
from langmp.tasks.suite import get_task
from langmp.tasks.task import Task
from langmp.video import VideoRecorder

DEFAULT_SCENE = "banana-plate-obstacle"
_PROGRESS_STYLES: Final = {
    ProgressKind.STEP: "bold yellow",
    ProgressKind.FEEDBACK: "magenta",
    ProgressKind.ERROR: "red",
}


def add_run_parser(commands: Any) -> None:
    run = commands.add_parser(
        "run",
        help="run an instruction in a simulated scene (default: the rule-based planner, no key)",
        description="Run Algorithm 1 of the paper on a simulated tabletop (or on --robot). "
        "Without model options the rule-based planner decomposes the task and generates the "
        "DMPs.",
        epilog=EXIT_CODES_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    run.add_argument(
        "instruction",
        nargs="?",
        help='what the robot should do, e.g. "put the banana on the plate"',
    )
    run.add_argument(
        "--resume",
        metavar="DIR",
        default=None,
        help="continue a run that stopped (killed, crashed or failed on an error): run its "
        "command again in DIR; model calls it already made are answered from its transcript",
    )
    run.add_argument(
        "--task",
        dest="suite_task",
        metavar="NAME",
        default=None,
        help="run a task of the evaluation suite (see `langmp tasks`) on its scene drawn from "
        "--seed, judged by its checker; takes no instruction and no --scene",
    )
    run.add_argument(
        "--scene",
        default=None,
        help="built-in scene name (see `langmp scenes`) or a scene JSON file, whose poses are "
        f"used as written; default {DEFAULT_SCENE}",
    )
    run.add_argument("--seed", type=int, default=0, help="seed of the object poses (default 0)")
    run.add_argument(
        "--randomize",
        action="store_true",
        help="re-draw every pose of a scene file from the seed (built-in scenes always are)",
    )
    run.add_argument(
        "--decomposer",
        default=RULE_BASED,
        help="rule-based (the rule-based planner) or a model string such as openai:gpt-5.2",
    )
    run.add_argument(
        "--generator",
        default=RULE_BASED,
        help="rule-based (the rule-based planner) or a model string such as gemini:MODEL",
    )
    run.add_argument(
        "--generator-tools",
        default="none",
        help="tools the model generator may call before it answers: none (default, the paper) "
        "or rollout (roll a DMP out without moving: path, closest approach to each object, "
        "safety verdict)",
    )
    run.add_argument(
        "--max-tool-calls",
        type=int,
        default=None,
        help="tool calls per subtask with --generator-tools (default 4)",
    )
    run.add_argument(
        "--judge",
        default="none",
        help="none or off (judge-free, J/F), human (console), human:DIR (manual provider), "
        "vlm:MODEL, or sim (the simulator judge, scripted: feedback from ground truth)",
    )
    run.add_argument(
        "--detector",
        default="sim",
        help="what labels and segments the camera image: sim (the simulator's segmentation "
        "render, default) or vlm:MODEL (the model names and points at the objects, using the "
        "object library's kinds as labels), e.g. vlm:gemini:gemini-robotics-er-1.5-preview",
    )
    run.add_argument(
        "--method",
        default=None,
        metavar="NAME",
        help="run a method of `langmp eval` instead of choosing the policies one by one, e.g. "
        "trajgen (the TrajGen baseline) with --model, or openpi with --policy-server; see "
        "`langmp eval --help` for the names",
    )
    run.add_argument(
        "--model",
        default=None,
        help="the model string of --method (any provider, replay: and manual:DIR too)",
    )
    run.add_argument(
        "--decomposer-free",
        action="store_true",
        help="D/F ablation: the generator plans the whole task as a sequence of DMPs",
    )
    run.add_argument(
        "--goal-form",
        default="paper",
        choices=("paper", "extended"),
        help="paper (default): a goal is the target object's center plus dz, dyaw; extended "
        "(beyond the paper): the model generator also sets dx, dy and may anchor the goal at the "
        "table's center, edges and corners or between two objects",
    )
    run.add_argument(
        "--orientation",
        default="euler",
        choices=("euler", "quaternion"),
        help="euler (default, the paper's): each DMP turns the downward gripper by yaw; "
        "quaternion: the full orientation on unit quaternions (rx, ry, rz weights and a goal "
        "rotation), tilt bounded by the safety envelope",
    )
    run.add_argument(
        "--prompts",
        default=str(DEFAULT_PROMPT_SET.value),
        choices=tuple(str(p.value) for p in PromptSet),
        help="the prompt set the model policies are sent, so that a run recorded with an "
        "earlier set replays: "
        + "; ".join(p.describe() for p in PromptSet)
        + f" (default {DEFAULT_PROMPT_SET.value}); recorded in spec.json and summary.json",
    )
    run.add_argument(
        "--image-overlay",
        action="store_true",
        help="draw the base frame's axes and a 0.1 m grid on the table over the image the model "
        "generator is sent (recorded in the summary and the transcript)",
    )
    run.add_argument(
        "--image-width",
        type=int,
        default=None,
        metavar="PX",
        help="resize the image the model generator is sent to PX pixels wide (default: the "
        "camera's resolution)",
    )
    run.add_argument(
        "--policy-server",
        metavar="HOST:PORT",
        default=None,
        help="with --task: an openpi policy server (e.g. pi-0.5) drives the arm in action "
        "chunks instead of Algorithm 1, until the time limit; the task's checker decides",
    )
    run.add_argument(
        "--time-limit",
        type=float,
        default=60.0,
        help="robot seconds of a --policy-server episode (default 60)",
    )
    run.add_argument(
        "--adapt",
        action="store_true",
        help="LMP-Adapt: each motion follows its target (perception at 20 Hz, a "
        "constant-velocity filter moves the DMP's goal) and the generator re-shapes it while "
        "it runs",
    )
    run.add_argument(
        "--model-latency",
        default=None,
        metavar="S|real",
        help="with --adapt: release each re-generation reply S seconds of simulated time after "
        "its request, or real: pace the simulator to the wall clock (default: 1 for the "
        "rule-based planner and replay:, real for a live model)",
    )
    run.add_argument(
        "--robot",
        default=None,
        metavar="MODULE:FACTORY",
        help="run on your own robot: a callable factory(scene) -> langmp.robot.Robot, e.g. "
        "langmp.pybullet:PyBulletRobot (default: the MuJoCo tabletop)",
    )
    run.add_argument(
        "--out", default=None, help="run folder, new or empty (default runs/TIME-TASK)"
    )
    run.add_argument(
        "--overwrite",
        action="store_true",
        help="reuse a --out folder: replace the files an earlier langmp run wrote there, once "
        "the new run starts",
    )
    run.add_argument("--no-video", action="store_true", help="skip the video (faster)")
    run.add_argument("--fps", type=float, default=12.0, help="video frames per second (default 12)")
    run.add_argument(
        "--no-plots",
        action="store_true",
        help="skip each attempt's DMP plot (faster; `langmp plot DIR` draws them later)",
    )
    run.set_defaults(handler=command)


def _default_out(task: str) -> Path:
    slug = re.sub(r"[^a-z0-9]+", "-", task.lower()).strip("-")[:40] or "run"
    return Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}-{slug}"


def check_writable(folder: Path) -> None:
    """Refuse an ``--out`` whose nearest existing ancestor cannot take a new file."""
    ancestor = folder.resolve()
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InvalidInputError(f"--out {str(folder)!r}: {str(ancestor)!r} is a file")
    try:
        with tempfile.TemporaryFile(dir=ancestor):
            pass
    except OSError as error:
        raise InvalidInputError(
            f"--out {str(folder)!r} cannot be written ({error.strerror} in {str(ancestor)!r}); "
            "pass a folder you can write to"
        ) from None


def _suite_task(args: argparse.Namespace) -> Task | None:
    """The suite task of ``--task`` (its instruction becomes the run's), or None."""
    if args.suite_task is None:
        return None
    clashes = [
        flag
        for flag, given in (
            ("an instruction", args.instruction is not None),
            ("--scene", args.scene is not None),
            ("--randomize", args.randomize),
            ("--robot", args.robot is not None),
        )
        if given
    ]
    if clashes:
        raise InvalidInputError(
            f"--task {args.suite_task!r} sets the instruction, the scene and the checker; drop "
            + ", ".join(clashes)
        )
    task = get_task(args.suite_task)
    args.instruction, args.scene = task.instruction, task.scene_name
    return task


def _check_cameras(robot: Any, video_fps: float | None) -> None:
    """Refuse a robot without the camera the agent perceives with (and the video records)."""
    camera = AgentConfig().camera
    cameras = tuple(robot.observe().frames)
    if camera not in cameras:
        raise InvalidInputError(
            f"--robot has no {camera!r} camera, which the agent perceives with"
            + (" and the video records" if video_fps else "")
            + f"; its cameras: {', '.join(cameras) or 'none'}"
        )


def _check_replays(policies: Policies, instruction: str) -> None:
    """Refuse a ``replay:`` transcript recorded for another task (it could not answer)."""
    roles = (policies.decomposer, policies.generator, policies.judge)
    found = [m for r in roles if (m := getattr(r, "model", None)) is not None]
    found.extend(policies.models.values())
    for model in {id(m): m for m in found}.values():
        backend = model.backend
        if isinstance(backend, ReplayBackend) and not backend.mentions(instruction):
            policies.close()
            raise InvalidInputError(
                f"replay transcript {backend.path} was not recorded for {instruction!r}: none "
                "of its requests holds this instruction; replay the run it came from"
            )


def _close(robot: object) -> None:
    close = getattr(robot, "close", None)
    if callable(close):
        close()


def _report(console: Console, outcome: RunOutcome, wall_s: float) -> int:
    summary = outcome.summary
    console.print(
        f"run folder: [green]{outcome.folder.root}[/green] "
        f"({wall_s:.1f} s, {summary.sim_s:.1f} s simulated)"
    )
    if summary.model_usage is not None:
        console.print(f"model usage: {escape(summary.model_usage.describe())}")
    if summary.exhausted:
        console.print(
            "[yellow]not accepted by the judge[/yellow] (feedback still outstanding after the "
            "last refinement; Algorithm 1 moved on): " + escape(", ".join(summary.exhausted))
        )
    if outcome.result.error:
        bound = f" (bound {summary.stopped_by})" if summary.stopped_by else ""
        console.print(f"[red]failed{bound}:[/red] {escape(outcome.result.error)}")
        return EXIT_TASK_FAILED
    if summary.success is None:
        if not outcome.result.finished:
            console.print(f"[red]not finished[/red]; {escape(summary.check)}")
            return EXIT_TASK_FAILED
        console.print(f"[yellow]finished, unchecked[/yellow]: {escape(summary.check)}")
        return EXIT_UNCHECKED
    if summary.success:
        console.print(f"[bold green]success[/bold green]: {escape(summary.check)}")
        return EXIT_SUCCESS
    console.print(f"[bold red]task failed[/bold red]: {escape(summary.check)}")
    return EXIT_TASK_FAILED


def parse_run_spec(args: argparse.Namespace) -> RunSpec:
    """Every command-line input of ``langmp run``, validated, as a ``RunSpec``."""
    instruction = validate_instruction(args.instruction)
    seed = validate_seed(args.seed)
    fps = None if args.no_video else validate_fps(args.fps)
    options = MethodOptions.parse(
        args.model,
        args.judge,
        args.detector,
        args.policy_server,
        args.time_limit,
        args.model_latency,
        args.orientation,
        args.prompts,
    )
    method = _method_name(args)
    if args.method is None and args.policy_server is None:  # the flags choose the policies
        policies = PolicySpec.parse(
            args.decomposer,
            args.generator,
            args.judge,
            args.detector,
            decomposer_free=args.decomposer_free,
            generator_tools=args.generator_tools,
            max_tool_calls=args.max_tool_calls,
            goal_form=args.goal_form,
            image_view=ImageView(overlay=args.image_overlay, width_px=args.image_width),
            orientation=args.orientation,
            prompts=args.prompts,
        )
    else:
        policies = get_method(method).spec(options)
    if args.model_latency is not None and method != "lmp-adapt":
        raise InvalidInputError("--model-latency goes with --adapt (LMP-Adapt)")
    return RunSpec(
        instruction,
        args.scene or DEFAULT_SCENE,
        seed,
        policies,
        Path(args.out) if args.out else _default_out(instruction),
        args.overwrite,
        fps,
        args.robot,
        plots=not args.no_plots,
        task=args.suite_task,
        method=method,
        options=options,
        randomize=args.randomize,
        command=tuple(getattr(args, "argv", ())),
    )


def _method_name(args: argparse.Namespace) -> str:
    """The method whose loop runs: ``--method``, ``--adapt`` (LMP-Adapt over the policies the
    flags choose), ``openpi`` for ``--policy-server``, else ``lmp`` (Algorithm 1)."""
    if args.policy_server is not None and args.method not in (None, "openpi"):
        raise InvalidInputError(
            f"--policy-server runs the openpi method; drop --method {args.method}"
        )
    method = "openpi" if args.policy_server is not None else args.method
    if method is None:
        if args.model is not None:
            raise InvalidInputError(
                "--model goes with --method NAME; without a method pass --decomposer and "
                "--generator"
            )
        return "lmp-adapt" if args.adapt else "lmp"
    if args.adapt:
        raise InvalidInputError(
            f"--adapt is LMP-Adapt: it adapts LMP's DMPs, not {method}'s motions"
        )
    clashes = [
        flag
        for flag, given in (
            ("--decomposer", args.decomposer != RULE_BASED),
            ("--generator", args.generator != RULE_BASED),
            ("--decomposer-free", args.decomposer_free),
        )
        if given
    ]
    if clashes:
        raise InvalidInputError(
            f"--method {method} sets the policies itself; drop " + ", ".join(clashes)
        )
    return get_method(method).name


def command(args: argparse.Namespace, console: Console) -> int:
    recorded: Path | None = None
    if args.resume is not None:
        if args.instruction is not None or args.suite_task is not None:
            raise InvalidInputError("--resume DIR takes no instruction: it reruns the run in DIR")
        spec, recorded = resume_spec(Path(args.resume).resolve())
        console.print(f"[bold]resuming[/bold] {escape(str(spec.out))}")
    else:
        _suite_task(args)
        if args.instruction is None:
            raise InvalidInputError('say what the robot should do: langmp run "INSTRUCTION"')
        spec = parse_run_spec(args)
    return run_spec(spec, console, recorded=recorded)


def run_spec(spec: RunSpec, console: Console, *, recorded: Path | None = None) -> int:
    """Run ``spec``, printing its progress; ``recorded`` answers the model calls it holds."""
    task = get_task(spec.task) if spec.task is not None else None
    method = get_method(spec.method)
    if task is None and method.drives_robot_itself:
        raise InvalidInputError(
            f"--method {method.name} drives the robot itself on a suite task: pass --task NAME "
            "(see `langmp tasks`)"
        )
    scene = (
        task.scene(spec.seed)
        if task is not None
        else load_scene(spec.scene, spec.seed, randomize=spec.randomize)
    )
    if not method.drives_robot_itself and spec.policies.parses_instruction:
        check_instruction(spec.instruction, scene.labels, tuple(o.name for o in scene.objects))
    check_run_folder(spec.out, spec.overwrite)
    check_writable(spec.out)
    if method.drives_robot_itself:
        assert task is not None
        return _run_itself(method, spec, task, console)
    loop = method.loop(spec.policies, spec.options)
    # A suite task's episode builds its own simulated robot from the task's scene.
    robot = None
    if task is None:
        if spec.robot is not None:
            factory = load_robot_factory(spec.robot)
            robot = make_robot(factory, scene, spec.robot)
        else:
            from langmp.sim import SimRobot

            robot = make_robot(SimRobot, scene, "the MuJoCo tabletop")
    try:
        if robot is not None:
            check_sim_judge(spec.policies, robot, scene)
        policies = build_policies(
            spec.policies,
            description=robot.description if robot is not None else None,
            recorded=recorded if recorded is not None and recorded.is_file() else None,
        )
        _check_replays(policies, spec.instruction)
        if robot is not None:
            _check_cameras(robot, spec.video_fps)
    except BaseException:
        _close(robot)
        raise
    p = spec.policies
    roles = (
        f"decomposer: {escape(p.decomposer.describe() if p.decomposer else 'none (D/F)')}, "
        f"generator: {escape(p.generator.describe())}, judge: {escape(p.judge.describe())}"
        if loop.decomposer is None
        else f"method: {loop.name}, model: {escape(p.generator.describe())}"
    )
    console.print(
        f"[bold]langmp run[/bold] {escape(repr(spec.instruction))} in scene "
        f"[cyan]{escape(spec.scene)}[/cyan] (seed {spec.seed}); {roles}, "
        f"detector: {escape(p.detector.describe())}"
        + (f", robot: {escape(spec.robot)}" if spec.robot else "")
    )

    def progress(line: ProgressLine) -> None:
        style = _PROGRESS_STYLES.get(line.kind)
        console.print(f"[{style}]{escape(line.text)}[/{style}]" if style else escape(line.text))

    def call(record: PolicyCall) -> None:
        if not record.adapting:  # LMP-Adapt announces what its re-generations change
            console.print(f"  [dim]{escape(record.line())}[/dim]")

    started = time.monotonic()
    try:
        if task is not None:
            outcome = method.run_task(
                TaskRequest(
                    task,
                    spec,
                    spec.out,
                    video_fps=spec.video_fps,
                    plots=spec.plots,
                    overwrite=spec.overwrite,
                    resume=recorded is not None,
                    command=spec.command,
                    policies=policies,
                    progress=progress,
                    on_call=call,
                )
            )
            assert outcome.run is not None  # a method with a loop writes a run folder
            run = outcome.run
        else:
            assert robot is not None
            camera = AgentConfig().camera
            recorder = VideoRecorder(robot, camera, spec.video_fps) if spec.video_fps else None
            run = run_agent(
                robot,
                spec.instruction,
                policies,
                out=spec.out,
                overwrite=spec.overwrite,
                checker=scene_checker(scene.name, spec.instruction)
                if is_builtin(spec.scene)
                else None,
                recorder=recorder,
                scene=scene,
                seed=spec.seed,
                progress=progress,
                on_call=call,
                command=spec.command,
                resume=recorded is not None,
                plots=spec.plots,
                loop=loop,
                run_spec=spec,
            )
    finally:
        policies.close()
        _close(robot)
    return _report(console, run, time.monotonic() - started)


def _run_itself(method: Method, spec: RunSpec, task: Task, console: Console) -> int:
    """A method that drives the robot itself (an openpi policy server) on one suite task."""
    console.print(
        f"[bold]langmp run[/bold] task [cyan]{escape(task.name)}[/cyan] (seed {spec.seed}) with "
        f"{escape(method.description)}"
    )
    outcome = method.run_task(TaskRequest(task, spec, spec.out, video_fps=spec.video_fps))
    if outcome.error is not None:
        console.print(f"[red]{escape(outcome.error)}[/red]")
    verdict = "[green]success[/green]" if outcome.success else "[red]failure[/red]"
    detail = f" ({escape(outcome.detail)})" if outcome.detail else ""
    console.print(f"{verdict}: {escape(outcome.check)}{detail}")
    return EXIT_SUCCESS if outcome.success else EXIT_TASK_FAILED
