"""The ``langmp`` command line: ``run``, ``eval``, ``tasks``, ``scenes``, ``plot`` and ``dmp-demo``.

Every input is parsed and validated into a ``RunSpec`` (``langmp.app.spec``), the scene is
loaded and every model is built before the run folder is made, so bad input exits 2 with a
message and leaves nothing behind.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from langmp.errors import InvalidInputError, LangmpError

if TYPE_CHECKING:
    from langmp.app.compose import Policies
    from langmp.app.run import RunOutcome
    from langmp.app.spec import PolicySpec, RunSpec
    from langmp.eval.suite import Task
    from langmp.policy.calls import PolicyCall

DEFAULT_SCENE = "banana-plate-obstacle"

EXIT_SUCCESS = 0
"""The scene's checker passed."""
EXIT_TASK_FAILED = 1
"""The checker failed, or the run stopped on an error before the decomposer said done."""
EXIT_BAD_INPUT = 2
"""Bad arguments: nothing ran."""
EXIT_UNCHECKED = 3
"""The decomposer said done, but the scene has no checker: success is unknown."""

EXIT_CODES_HELP = f"""exit codes:
  {EXIT_SUCCESS}  success: the scene's checker passed
  {EXIT_TASK_FAILED}  the checker failed, or the run stopped before the task was done
  {EXIT_BAD_INPUT}  bad input (instruction, scene, policy strings, --out folder in use); nothing ran
  {EXIT_UNCHECKED}  finished, but the scene has no checker (a scene file): success is unknown
"""


class _Parser(argparse.ArgumentParser):
    """argparse, but its usage errors name the program and exit 2 without a traceback."""


def build_parser() -> argparse.ArgumentParser:
    from langmp.app.spec import RULE_BASED

    parser = _Parser(prog="langmp", description="Language Movement Primitives")
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("dmp-demo", help="plot a five-DoF DMP family to a PNG")
    demo.add_argument("--out", default="runs/dmp-demo", help="output folder")
    demo.add_argument("--duration", type=float, default=4.0, help="DMP duration T in seconds")
    demo.set_defaults(handler=dmp_demo_command)

    run = commands.add_parser(
        "run",
        help="run an instruction in a simulated scene (default: the rule-based planner, no key)",
        description="Run Algorithm 1 of the paper on a simulated tabletop (or on --robot). "
        "Without model options the rule-based planner decomposes the task and generates the "
        "DMPs.",
        epilog=EXIT_CODES_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    run.add_argument("task", nargs="?", help='the instruction, e.g. "put the banana on the plate"')
    run.add_argument(
        "--resume",
        metavar="DIR",
        default=None,
        help="continue a run that stopped (killed, crashed or failed on an error): run its "
        "command again in DIR; model calls it already made are answered from its transcript",
    )
    run.add_argument(
        "--task",
        dest="task_name",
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
    run.set_defaults(handler=run_command)

    plot = commands.add_parser(
        "plot",
        help="draw the DMP plots of recorded runs (run folders, or an eval folder's runs)",
    )
    plot.add_argument("folders", nargs="+", help="run folders, or folders holding them")
    plot.set_defaults(handler=plot_command)

    scenes = commands.add_parser("scenes", help="list the built-in scenes")
    scenes.set_defaults(handler=scenes_command)

    from langmp.eval.command import add_eval_parsers, eval_command, tasks_command

    add_eval_parsers(commands, eval_command, tasks_command)
    from langmp.demos.command import add_demos_parser

    add_demos_parser(commands)
    return parser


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


def parse_run_spec(args: argparse.Namespace) -> RunSpec:
    """Every command-line input of ``langmp run``, validated, as a ``RunSpec``."""
    from langmp.app.spec import (
        ImageView,
        PolicySpec,
        RunSpec,
        validate_fps,
        validate_instruction,
        validate_seed,
    )

    instruction = validate_instruction(args.task)
    seed = validate_seed(args.seed)
    fps = None if args.no_video else validate_fps(args.fps)
    policies = _method_spec(args) or PolicySpec.parse(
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
    )
    policies = _with_adapt(
        policies, getattr(args, "adapt", False), getattr(args, "model_latency", None)
    )
    out = Path(args.out) if args.out else _default_out(instruction)
    scene = args.scene or DEFAULT_SCENE
    return RunSpec(
        instruction,
        scene,
        seed,
        policies,
        out,
        args.overwrite,
        fps,
        args.robot,
        plots=not args.no_plots,
    )


def _with_adapt(policies: PolicySpec, adapt: bool, latency: str | None) -> PolicySpec:
    """``--adapt`` (and ``--model-latency``) on the run's policies."""
    from dataclasses import replace

    from langmp.agent.adapt.settings import (
        AdaptSettings,
        default_model_latency,
        parse_model_latency,
    )

    if not adapt and policies.adapt is None:
        if latency is not None:
            raise InvalidInputError("--model-latency goes with --adapt (LMP-Adapt)")
        return policies
    if latency is None and policies.adapt is not None:
        return policies
    seconds = (
        parse_model_latency(latency)
        if latency is not None
        else default_model_latency(policies.generator.model)
    )
    return replace(policies, adapt=AdaptSettings(model_latency_s=seconds))


def _method_spec(args: argparse.Namespace) -> PolicySpec | None:
    """The policies of ``--method NAME`` (with ``--model``), or None without ``--method``."""
    from langmp.app.spec import RULE_BASED
    from langmp.eval.methods import MethodOptions, get_method

    if args.method is None:
        if args.model is not None:
            raise InvalidInputError(
                "--model goes with --method NAME; without a method pass --decomposer and "
                "--generator"
            )
        return None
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
            f"--method {args.method} sets the policies itself; drop " + ", ".join(clashes)
        )
    method = get_method(args.method)
    return method.spec(
        MethodOptions(args.model, args.judge, args.detector, orientation=args.orientation)
    )


def resume_arguments(folder: Path) -> tuple[argparse.Namespace, Path]:
    """The arguments of the run in ``folder`` (to run again there) and the transcript that holds
    every model call its earlier tries made (``RECORDED_TRANSCRIPT``, brought up to date)."""
    from langmp.agent.records import write_bytes_atomically
    from langmp.agent.run_folder import RECORDED_TRANSCRIPT
    from langmp.models.transcript import read_events

    summary_path = folder / "summary.json"
    try:
        summary = json.loads(summary_path.read_text("utf-8"))
        command = [str(a) for a in summary["command"]]
    except (OSError, ValueError, KeyError, TypeError):
        raise InvalidInputError(
            f"--resume {str(folder)!r}: no langmp run folder with a recorded command there "
            f"({summary_path.name} missing or unreadable)"
        ) from None
    if summary.get("error") is None and summary.get("finished"):
        raise InvalidInputError(
            f"--resume {str(folder)!r}: that run finished; there is nothing to resume"
        )
    not_a_run = InvalidInputError(f"--resume {str(folder)!r}: its recorded command is not a run")
    if command[:1] != ["run"]:
        raise not_a_run
    try:
        args = build_parser().parse_args(command)
    except SystemExit:
        raise not_a_run from None
    if args.resume is not None or (args.task is None and args.task_name is None):
        raise not_a_run
    args.out, args.overwrite, args.argv = str(folder), True, command
    recorded, current = folder / RECORDED_TRANSCRIPT, folder / "transcript.jsonl"
    if current.is_file():
        merged = merge_recordings(
            list(read_events(recorded)) if recorded.is_file() else [], list(read_events(current))
        )
        text = "".join(json.dumps(e) + "\n" for e in merged)
        write_bytes_atomically(recorded, text.encode("utf-8"))
    cwd = summary.get("cwd")
    if cwd:
        if not Path(cwd).is_dir():
            raise InvalidInputError(
                f"--resume {str(folder)!r}: the run was started in {cwd!r}, which is gone; its "
                "relative paths cannot be resolved"
            )
        os.chdir(cwd)
    return args, recorded


def merge_recordings(
    recorded: list[dict[str, Any]], current: list[dict[str, Any]]
) -> list[dict[str, Any]]:
    """Every answered model call of both transcripts, each as often as the more frequent of
    the two holds it: a resumed run replays the recording first, so its own transcript repeats
    the calls it replayed, then adds new ones (which may repeat an earlier request)."""
    from collections import Counter

    def calls(events: list[dict[str, Any]]) -> list[tuple[str, list[dict[str, Any]]]]:
        requests: dict[tuple[object, object], dict[str, Any]] = {}
        pairs = []
        for event in events:
            key = (event.get("call_id"), event.get("request_hash"))
            if event.get("event") == "request":
                requests[key] = event
            elif event.get("event") == "response" and key in requests:
                pairs.append((str(key[1]), [requests.pop(key), event]))
        return pairs

    merged = calls(recorded)
    seen = Counter(h for h, _ in merged)
    for request_hash, pair in calls(current):
        if seen[request_hash] > 0:
            seen[request_hash] -= 1
        else:
            merged.append((request_hash, pair))
    return [event for _, pair in merged for event in pair]


def run_command(args: argparse.Namespace, console: Console) -> int:
    from langmp.agent.run_folder import check_run_folder
    from langmp.app.compose import build_policies, check_sim_judge
    from langmp.app.robots import load_robot_factory, make_robot
    from langmp.app.run import run_agent
    from langmp.app.scenes import is_builtin, load_scene
    from langmp.app.spec import AgentKind
    from langmp.policy.rule_based.grammar import check_instruction
    from langmp.sim import SimRobot

    recorded: Path | None = None
    if args.resume is not None:
        if args.task is not None:
            raise InvalidInputError("--resume DIR takes no instruction: it reruns the run in DIR")
        args, recorded = resume_arguments(Path(args.resume).resolve())
        console.print(f"[bold]resuming[/bold] {escape(args.out)}")
    task = _suite_task(args)
    if task is None and args.task is None:
        raise InvalidInputError('say what the robot should do: langmp run "INSTRUCTION"')
    if args.method == "openpi" and args.policy_server is None:
        raise InvalidInputError(
            "--method openpi needs --policy-server HOST:PORT, the openpi policy server that "
            "drives the arm"
        )
    if args.policy_server is not None:
        if args.method not in (None, "openpi"):
            raise InvalidInputError(
                f"--policy-server runs the openpi method; drop --method {args.method}"
            )
        return openpi_run_command(args, task, console)
    spec = parse_run_spec(args)
    if task is not None:
        scene = task.scene(spec.seed)
    else:
        scene = load_scene(spec.scene, spec.seed, randomize=args.randomize)
    if spec.policies.parses_instruction:
        check_instruction(spec.instruction, scene.labels, tuple(o.name for o in scene.objects))
    factory = load_robot_factory(spec.robot) if spec.robot is not None else SimRobot
    check_run_folder(spec.out, spec.overwrite)
    check_writable(spec.out)
    # A suite task's episode builds its own simulated robot from the task's scene.
    robot = (
        make_robot(factory, scene, spec.robot or "the MuJoCo tabletop") if task is None else None
    )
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
        if p.agent is AgentKind.LMP
        else f"method: {p.agent.value}, model: {escape(p.generator.describe())}"
    )
    console.print(
        f"[bold]langmp run[/bold] {escape(repr(spec.instruction))} in scene "
        f"[cyan]{escape(spec.scene)}[/cyan] (seed {spec.seed}); {roles}, "
        f"detector: {escape(p.detector.describe())}"
        + (f", robot: {escape(spec.robot)}" if spec.robot else "")
    )

    def progress(raw: str) -> None:
        line = escape(raw)
        if raw.startswith(("[subtask", "[sequence")):
            console.print(f"[bold yellow]{line}[/bold yellow]")
        elif "[feedback]" in raw or "[safety]" in raw:
            console.print(f"[magenta]{line}[/magenta]")
        elif raw.startswith("[error]"):
            console.print(f"[red]{line}[/red]")
        else:
            console.print(line)

    def call(record: PolicyCall) -> None:
        console.print(f"  [dim]{escape(record.line())}[/dim]")

    started = time.monotonic()
    checked = is_builtin(spec.scene)
    try:
        if task is not None:
            from langmp.eval.episode import run_task_episode

            outcome, _ = run_task_episode(
                task,
                spec.policies,
                spec.seed,
                spec.out,
                video_fps=spec.video_fps,
                command=args.argv,
                overwrite=spec.overwrite,
                progress=progress,
                on_call=call,
                resume=recorded is not None,
                policies=policies,
                plots=spec.plots,
            )
        else:
            assert robot is not None
            from langmp.agent.config import AgentConfig
            from langmp.app.scenes import scene_checker
            from langmp.video import VideoRecorder

            camera = AgentConfig().camera
            recorder = VideoRecorder(robot, camera, spec.video_fps) if spec.video_fps else None
            outcome = run_agent(
                robot,
                spec.instruction,
                policies,
                out=spec.out,
                overwrite=spec.overwrite,
                checker=scene_checker(scene.name, spec.instruction) if checked else None,
                recorder=recorder,
                scene=scene,
                seed=spec.seed,
                progress=progress,
                on_call=call,
                command=args.argv,
                resume=recorded is not None,
                plots=spec.plots,
            )
    finally:
        policies.close()
        _close(robot)
    return _report(console, outcome, time.monotonic() - started)


def openpi_run_command(args: argparse.Namespace, task: Task | None, console: Console) -> int:
    """``langmp run --task T --policy-server HOST:PORT``: the openpi method on one episode."""
    from langmp.agent.run_folder import check_run_folder
    from langmp.app.spec import validate_fps, validate_seed
    from langmp.baselines.openpi.episode import OpenpiConfig
    from langmp.baselines.openpi.task_run import run_openpi_task

    if task is None:
        raise InvalidInputError(
            "--policy-server runs a suite task: pass --task NAME (see `langmp tasks`)"
        )
    seed = validate_seed(args.seed)
    out = Path(args.out) if args.out else _default_out(task.name)
    check_run_folder(out, args.overwrite)
    check_writable(out)
    console.print(
        f"[bold]langmp run[/bold] task [cyan]{escape(task.name)}[/cyan] (seed {seed}) with the "
        f"openpi policy server at {escape(args.policy_server)}"
    )
    result = run_openpi_task(
        task,
        seed,
        args.policy_server,
        out,
        config=OpenpiConfig(time_limit_s=args.time_limit),
        video_fps=None if args.no_video else validate_fps(args.fps),
    )
    if result.error is not None:
        console.print(f"[red]{escape(result.error)}[/red]")
    verdict = "[green]success[/green]" if result.success else "[red]failure[/red]"
    console.print(f"{verdict}: {escape(result.check)} ({result.chunks_received} chunks)")
    return 0 if result.success else EXIT_TASK_FAILED


def _suite_task(args: argparse.Namespace) -> Task | None:
    """The suite task of ``--task`` (its instruction becomes the run's), or None."""
    if args.task_name is None:
        return None
    from langmp.eval.suite import get_task

    clashes = [
        flag
        for flag, given in (
            ("an instruction", args.task is not None),
            ("--scene", args.scene is not None),
            ("--randomize", args.randomize),
            ("--robot", args.robot is not None),
        )
        if given
    ]
    if clashes:
        raise InvalidInputError(
            f"--task {args.task_name!r} sets the instruction, the scene and the checker; drop "
            + ", ".join(clashes)
        )
    task = get_task(args.task_name)
    args.task, args.scene = task.instruction, task.scene_name
    return task


def _check_cameras(robot: Any, video_fps: float | None) -> None:
    """Refuse a robot without the camera the agent perceives with (and the video records)."""
    from langmp.agent.config import AgentConfig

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
    from langmp.models.replay import ReplayBackend

    roles = (policies.decomposer, policies.generator, policies.judge)
    found = [m for r in roles if (m := getattr(r, "model", None)) is not None]
    if policies.programmer is not None:
        found.append(policies.programmer)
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
        console.print(f"[red]failed:[/red] {escape(outcome.result.error)}")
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


def plot_command(args: argparse.Namespace, console: Console) -> int:
    from langmp.agent.run_folder import SUMMARY_FILE, plot_recorded_attempts

    runs: list[Path] = []
    for folder in map(Path, args.folders):
        if not folder.is_dir():
            raise InvalidInputError(f"{str(folder)!r} is not a folder")
        found = sorted(p.parent for p in folder.rglob(SUMMARY_FILE))
        if not found:
            raise InvalidInputError(f"{str(folder)!r} holds no run folder ({SUMMARY_FILE})")
        runs.extend(found)
    drawn = 0
    for run in runs:
        drawn += len(plot_recorded_attempts(run))
    console.print(f"drew {drawn} plots in {len(runs)} run folders")
    return EXIT_SUCCESS


def scenes_command(args: argparse.Namespace, console: Console) -> int:
    from langmp.app.scenes import DESK_SCENE
    from langmp.checkers import SCENE_TASKS
    from langmp.sim.builtin_scenes import builtin_scenes

    table = Table(title="built-in scenes (langmp run ... --scene NAME)")
    table.add_column("name", style="cyan")
    table.add_column("objects")
    table.add_column("description")
    table.add_column("checked instruction")
    for scene in builtin_scenes():
        task = SCENE_TASKS.get(scene.name)
        table.add_row(
            scene.name,
            ", ".join(o.name for o in scene.objects),
            scene.description,
            task.instruction if task else "-",
        )
    from langmp.eval.chains.desk_scene import BLOCKS as DESK_BLOCKS
    from langmp.eval.chains.desk_scene import FIXTURES

    table.add_row(
        DESK_SCENE,
        ", ".join((*(o.name for o in FIXTURES), *DESK_BLOCKS)),
        "the CALVIN-style desk of langmp eval --suite chains, at rest",
        "any desk task's (langmp tasks)",
    )
    console.print(table)
    return EXIT_SUCCESS


def dmp_demo_command(args: argparse.Namespace, console: Console) -> int:
    from langmp.dmp.demo import run_demo

    if not (args.duration > 0 and args.duration < 1e3):
        raise InvalidInputError(f"--duration must be in (0, 1000) s, got {args.duration}")
    result = run_demo(Path(args.out), duration_s=args.duration)
    for label, trajectory in zip(result.labels, result.trajectories, strict=True):
        final = trajectory.positions[-1]
        console.print(
            f"[bold]{label}[/bold]: ends at x={final[0]:.4f} y={final[1]:.4f} z={final[2]:.4f} m, "
            f"yaw={final[3]:.4f} rad, gripper={final[4]:.3f}"
        )
    console.print(f"wrote [green]{result.figure_path}[/green]")
    return EXIT_SUCCESS


def main(argv: Sequence[str] | None = None) -> int:
    # Headless software rendering unless the user chose otherwise (read when MuJoCo loads).
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
    console = Console(stderr=False)
    args = build_parser().parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    cwd = Path.cwd()
    try:
        code: int = args.handler(args, console)
    except LangmpError as error:
        Console(stderr=True).print(f"[red]error:[/red] {escape(str(error))}")
        return EXIT_BAD_INPUT
    finally:
        os.chdir(cwd)  # --resume runs in the folder the run was started in
    return code


if __name__ == "__main__":
    sys.exit(main())
