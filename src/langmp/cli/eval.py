"""``langmp eval`` and ``langmp tasks``: the harness and the task suite on the command line.

Inputs are parsed into an ``EvalSpec`` before anything runs, so bad input exits 2 with a
message; the progress bar shows episodes done of the total, the success rate so far and the
time left.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from langmp.agent.prompt_set import DEFAULT_PROMPT_SET, PromptSet
from langmp.cli.report import EXIT_OK, report_outcome
from langmp.errors import InvalidInputError

"""Some episode's worker raised (a bug): it has no result and runs again on the next resume."""


def add_eval_parsers(commands: Any, eval_handler: Any, tasks_handler: Any) -> None:
    """Add ``eval`` and ``tasks`` to the ``langmp`` sub-command parsers."""
    from langmp.eval.backends import BACKENDS
    from langmp.methods.registry import methods

    names = ", ".join(m.name for m in methods())
    evaluate = commands.add_parser(
        "eval",
        help="run tasks x methods x seeds and write Table I, the failure modes and a report",
        description="The evaluation harness: every task of --tasks, for every method of "
        "--methods, on seeds 0..trials-1, one run folder per episode under --out. A rerun "
        "with the same --out skips the finished episodes.",
    )
    evaluate.add_argument(
        "--methods", default="rule-based", help=f"methods joined by ',' ({names})"
    )
    evaluate.add_argument(
        "--model",
        default=None,
        help="the model string of the lmp methods and trajgen (any provider, replay: and "
        "manual:DIR too)",
    )
    evaluate.add_argument(
        "--judge",
        default="none",
        help="judge of the methods that take one: sim (the simulator judge, scripted), "
        "vlm:MODEL, human (console) or human:DIR",
    )
    evaluate.add_argument("--detector", default="sim", help="sim or vlm:MODEL (as langmp run)")
    evaluate.add_argument(
        "--policy-server",
        metavar="HOST:PORT",
        default=None,
        help="the openpi policy server of the openpi method (as langmp run)",
    )
    evaluate.add_argument(
        "--time-limit",
        type=float,
        default=60.0,
        help="robot seconds of an openpi episode (default 60)",
    )
    evaluate.add_argument(
        "--tasks",
        default="all",
        help="all (Table I), a tag (semantic, obstacle, spatial), rotational (the 11 spatial tasks "
        "that need rotational alignment: quaternion against Euler), moving, dynamic (the reactive "
        "tasks of Tables II and III) or names joined by ',' (see langmp tasks)",
    )
    evaluate.add_argument(
        "--model-latency",
        default=None,
        metavar="S|real",
        help="lmp-adapt: release each re-generation reply S seconds of simulated time after its "
        "request (deterministic), or real: pace the simulator to the wall clock (default: 1 for "
        "the rule-based planner and replay:, real for a live model)",
    )
    evaluate.add_argument(
        "--suite",
        choices=("table-one", "chains"),
        default="table-one",
        help="table-one: the tasks of --tasks (default); chains: --chains 5-task chains on the "
        "CALVIN-style desk, S1..S5 per method",
    )
    evaluate.add_argument(
        "--chains", type=int, default=10, help="chains of --suite chains, seeds 0..N-1 (10)"
    )
    evaluate.add_argument(
        "--orientation",
        default="euler",
        choices=("euler", "quaternion"),
        help="how the DMP methods set the gripper's orientation: euler (default, yaw) or "
        "quaternion (the full orientation); methods named *-quat always use quaternion",
    )
    evaluate.add_argument(
        "--prompts",
        default=str(DEFAULT_PROMPT_SET.value),
        choices=tuple(str(p.value) for p in PromptSet),
        help="the prompt set the model policies are sent (as langmp run --prompts; default "
        f"{DEFAULT_PROMPT_SET.value}), in every episode's spec.json and in table.md",
    )
    evaluate.add_argument("--trials", type=int, default=5, help="seeds 0..trials-1 (default 5)")
    evaluate.add_argument("--workers", type=int, default=1, help="parallel episodes (default 1)")
    evaluate.add_argument("--backend", choices=BACKENDS, default="process")
    evaluate.add_argument(
        "--ray-address",
        default=None,
        help="address of a running Ray cluster (e.g. ray://head:10001); default: a local "
        "instance of --workers CPUs",
    )
    evaluate.add_argument("--out", required=True, help="evaluation folder (rerun it to resume)")
    evaluate.add_argument("--no-video", action="store_true", help="no videos (faster)")
    evaluate.add_argument("--fps", type=float, default=12.0, help="video frames per second")
    evaluate.add_argument(
        "--plots",
        action="store_true",
        help="draw every attempt's DMP plot (about 1 s each; `langmp plot DIR` draws them later)",
    )
    evaluate.add_argument(
        "--no-progress", action="store_true", help="one line per episode instead of a bar"
    )
    evaluate.set_defaults(handler=eval_handler)

    listing = commands.add_parser("tasks", help="list the evaluation tasks")
    listing.set_defaults(handler=tasks_handler)


def parse_eval_spec(args: argparse.Namespace) -> Any:
    from langmp.config.options import MethodOptions
    from langmp.config.run import validate_fps
    from langmp.eval.harness import EvalSpec
    from langmp.methods.registry import parse_methods
    from langmp.tasks.suite import select_tasks

    if args.ray_address and args.backend != "ray":
        raise InvalidInputError("--ray-address needs --backend ray")
    return EvalSpec(
        tasks=select_tasks(args.tasks),
        methods=parse_methods(args.methods),
        options=MethodOptions.parse(
            args.model,
            args.judge,
            args.detector,
            args.policy_server,
            args.time_limit,
            args.model_latency,
            orientation=args.orientation,
            prompts=args.prompts,
        ),
        trials=args.trials,
        out=Path(args.out),
        workers=args.workers,
        backend=args.backend,
        ray_address=args.ray_address,
        video_fps=None if args.no_video else validate_fps(args.fps),
        plots=args.plots,
    )


def eval_command(args: argparse.Namespace, console: Console) -> int:
    from langmp.eval.harness import run_eval

    if getattr(args, "suite", "table-one") == "chains":
        from langmp.cli.chains import chains_command

        return chains_command(args, console)

    spec = parse_eval_spec(args)
    total = len(spec.tasks) * len(spec.methods) * spec.trials
    console.print(
        f"[bold]langmp eval[/bold]: {len(spec.tasks)} tasks x {len(spec.methods)} methods x "
        f"{spec.trials} seeds = {total} episodes, {spec.workers} workers ({spec.backend}) "
        f"into [green]{escape(str(spec.out))}[/green]"
    )
    successes = finished = 0
    progress = Progress(
        TextColumn("[bold]episodes"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("success so far {task.fields[rate]}"),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=console,
        disable=args.no_progress,
    )
    bar = progress.add_task("eval", total=total, rate="-")

    def on_progress(record: Any, done: int, total: int) -> None:
        nonlocal successes, finished
        if record is None:  # skipped episodes must not count toward the speed behind the ETA
            progress.reset(bar, total=total, completed=done)
            return
        finished += 1
        successes += record.success is True
        rate = f"{100 * successes / finished:.0f}% ({successes}/{finished})"
        progress.update(bar, completed=done, rate=rate)
        if args.no_progress:
            verdict = "success" if record.success else f"failed ({record.failure_mode})"
            console.print(
                f"[{done}/{total}] {record.method} {record.task} seed {record.seed}: {verdict}"
            )

    with progress:
        outcome = run_eval(spec, on_progress=on_progress)
    return report_outcome(
        console, "episodes", outcome.ran, outcome.skipped, spec.out, outcome.table.markdown(),
        outcome.crashed,
    )  # fmt: skip


def tasks_command(args: argparse.Namespace, console: Console) -> int:
    """One block per task (readable at any terminal width)."""
    from langmp.tasks.suite import tasks

    for task in tasks(reactive=True):
        console.print(
            f"[bold cyan]{escape(task.name)}[/bold cyan]  tags: "
            f"{escape(', '.join(task.tag_names) or 'none (Table I ticks no category)')}; "
            f"scene {escape(task.scene_name)}"
        )
        console.print(f"  instruction: {escape(task.instruction)!r}", soft_wrap=True)
        if task.paper_row:
            table = {None: "Table I", "moving": "Table II", "dynamic": "Table III"}[
                task.dynamics.value if task.dynamics else None
            ]
            console.print(f"  {table} row: {escape(task.paper_row)}", soft_wrap=True)
        if task.script is not None:
            example = task.script(task.scene(0), 0).describe()
            console.print(
                f"  scripted ({task.dynamics.value if task.dynamics else ''}, drawn from the "
                f"seed; seed 0): {escape(example)}",
                soft_wrap=True,
            )
        console.print(f"  checker: {escape(task.checker_line)}", soft_wrap=True)
        console.print(f"  approximations: {escape(task.approximations or 'none')}", soft_wrap=True)
    from langmp.tasks.desk import DESK_TASKS

    console.print("[bold]chain tasks on the CALVIN-style desk[/bold] (langmp eval --suite chains):")
    for desk_task in DESK_TASKS:
        console.print(
            f"  {escape(desk_task.name)}: {escape(desk_task.instruction)!r}; checker: "
            f"{escape(desk_task.checker_line)}",
            soft_wrap=True,
        )
    static = len(tasks())
    console.print(
        f"{static} Table I tasks and {len(tasks(reactive=True)) - static} reactive tasks (Tables "
        "II and III): langmp run --task NAME --seed N; langmp eval --tasks ...; "
        f"{len(DESK_TASKS)} chain tasks"
    )
    return EXIT_OK
