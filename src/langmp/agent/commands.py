"""``langmp run`` and ``langmp scenes``: argument handling and the rich progress display."""

from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from langmp.agent.config import AgentConfig
from langmp.agent.run_folder import check_run_folder
from langmp.agent.session import PolicySpec, run_scene
from langmp.agent.specs import (
    RULE_BASED,
    describe_policy,
    is_rule_based,
    parse_detector,
    parse_judge,
)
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


def add_run_parser(commands: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    run = commands.add_parser(
        "run",
        help="run an instruction in a simulated scene (default: the rule-based planner, no key)",
        description="Run Algorithm 1 of the paper on a simulated tabletop. Without model "
        "options the rule-based planner decomposes the task and generates the DMPs.",
        epilog=EXIT_CODES_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    run.add_argument("task", help='the instruction, e.g. "put the banana on the plate"')
    run.add_argument(
        "--scene",
        default=DEFAULT_SCENE,
        help="built-in scene name (see `langmp scenes`) or a scene JSON file; "
        f"default {DEFAULT_SCENE}",
    )
    run.add_argument("--seed", type=int, default=0, help="seed of the object poses (default 0)")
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
        "--judge",
        default="none",
        help="none or off (judge-free, J/F), human (console), human:DIR (manual provider) or "
        "vlm:MODEL",
    )
    run.add_argument(
        "--detector",
        default="sim",
        help="what labels and segments the camera image: sim (the simulator's segmentation "
        "render, default) or vlm:MODEL (the model names and points at the objects, using the "
        "object library's kinds as labels), e.g. vlm:gemini:gemini-robotics-er-1.5-preview",
    )
    run.add_argument(
        "--decomposer-free",
        action="store_true",
        help="D/F ablation: the generator plans the whole task as a sequence of DMPs",
    )
    run.add_argument(
        "--out", default=None, help="run folder, new or empty (default runs/TIME-TASK)"
    )
    run.add_argument(
        "--overwrite",
        action="store_true",
        help="reuse a --out folder: first delete the files an earlier langmp run wrote there",
    )
    run.add_argument("--no-video", action="store_true", help="skip the video (faster)")
    run.add_argument("--fps", type=float, default=12.0, help="video frames per second (default 12)")
    run.set_defaults(handler=run_command)


def add_scenes_parser(commands: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    scenes = commands.add_parser("scenes", help="list the built-in scenes")
    scenes.set_defaults(handler=scenes_command)


def _default_out(task: str) -> Path:
    slug = re.sub(r"[^a-z0-9]+", "-", task.lower()).strip("-")[:40] or "run"
    return Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}-{slug}"


def run_command(args: argparse.Namespace, console: Console) -> int:
    from langmp.agent.session import load_scene
    from langmp.policy.rule_based.grammar import parse_instruction

    if not args.task.strip():
        raise_bad = "the instruction is empty; say what the robot should do"
        Console(stderr=True).print(f"[red]error:[/red] {raise_bad}")
        return EXIT_BAD_INPUT
    if is_rule_based(args.decomposer) or (args.decomposer_free and is_rule_based(args.generator)):
        parse_instruction(args.task)  # fail before the simulator starts
    load_scene(args.scene, args.seed)  # unknown scene or bad file: fail early
    judge = parse_judge(args.judge)
    parse_detector(args.detector)
    config = AgentConfig(use_judge=judge.enabled, use_decomposer=not args.decomposer_free)
    out = Path(args.out) if args.out else _default_out(args.task)
    check_run_folder(out, args.overwrite)
    decomposer = describe_policy(args.decomposer) if config.use_decomposer else "none (D/F)"
    console.print(
        f"[bold]langmp run[/bold] {escape(repr(args.task))} in scene "
        f"[cyan]{escape(args.scene)}[/cyan] "
        f"(seed {args.seed}); decomposer: {escape(decomposer)}, "
        f"generator: {escape(describe_policy(args.generator))}, "
        f"judge: {escape(args.judge if judge.enabled else 'none (J/F)')}, "
        f"detector: {escape(args.detector)}"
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
    outcome = run_scene(
        args.task,
        args.scene,
        seed=args.seed,
        spec=PolicySpec(args.decomposer, args.generator, args.judge, args.detector),
        out=out,
        overwrite=args.overwrite,
        config=config,
        progress=progress,
        on_call=call,
        video=not args.no_video,
        video_fps=args.fps,
    )
    summary = outcome.summary
    wall = time.monotonic() - started
    console.print(
        f"run folder: [green]{outcome.folder.root}[/green] "
        f"({wall:.1f} s, {summary.sim_s:.1f} s simulated)"
    )
    if summary.model_usage is not None:
        console.print(f"model usage: {escape(summary.model_usage.describe())}")
    if summary.exhausted:
        console.print(
            f"[yellow]not accepted by the judge[/yellow] (feedback still outstanding after "
            f"{config.max_refinements} refinements; Algorithm 1 moved on): "
            + escape(", ".join(summary.exhausted))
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


def scenes_command(args: argparse.Namespace, console: Console) -> int:
    from langmp.sim.builtin_scenes import builtin_scenes
    from langmp.tasks import SCENE_TASKS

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
    console.print(table)
    return EXIT_SUCCESS
