"""``langmp demos``: the command line of ``langmp.demos.record``; bad input exits 2 before
anything runs, and the closing lines say per task how many demonstrations it got."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.markup import escape

EXIT_OK = 0
EXIT_SHORT = 1
"""Some task got fewer successes than --per-task within --max-seeds."""


def add_demos_parser(commands: Any) -> None:
    demos = commands.add_parser(
        "demos",
        help="record successful episodes of suite tasks as a LeRobot (v3.0) dataset",
        description="Run each task of --tasks on seeds 0, 1, ... with --method until "
        "--per-task episodes its checker scores successful (or --max-seeds seeds), and write "
        "those episodes as a LeRobot v3.0 dataset in --out: the front camera as AV1 video, "
        "observation.state (LIBERO 8-D), action (the commanded TCP pose), the instruction as "
        "the task. Each episode's run folder is kept under OUT/runs.",
    )
    demos.add_argument("--tasks", default="all", help="all, a tag or names joined by ','")
    demos.add_argument("--per-task", type=int, default=5, help="successes per task (default 5)")
    demos.add_argument(
        "--max-seeds", type=int, default=20, help="seeds tried per task at most (default 20)"
    )
    demos.add_argument("--method", default="rule-based", help="a harness method (langmp eval)")
    demos.add_argument("--model", default=None, help="model string of an lmp method or trajgen")
    demos.add_argument("--judge", default="none", help="judge of a method that takes one")
    demos.add_argument("--detector", default="sim", help="sim or vlm:MODEL")
    demos.add_argument(
        "--policy-server", metavar="HOST:PORT", default=None, help="openpi's policy server"
    )
    demos.add_argument(
        "--time-limit", type=float, default=60.0, help="robot seconds of an openpi episode"
    )
    demos.add_argument(
        "--fps", type=int, default=10, help="frames per second of simulated time (default 10)"
    )
    demos.add_argument("--out", required=True, help="dataset folder")
    given = demos.add_mutually_exclusive_group()
    given.add_argument("--overwrite", action="store_true", help="replace a dataset in --out")
    given.add_argument("--resume", action="store_true", help="add to the dataset in --out")
    demos.set_defaults(handler=demos_command)


def parse_demos_spec(args: argparse.Namespace) -> Any:
    from langmp.config.options import MethodOptions
    from langmp.demos.record import DemosSpec
    from langmp.methods.registry import get_method
    from langmp.tasks.suite import select_tasks

    return DemosSpec(
        tasks=select_tasks(args.tasks),
        method=get_method(args.method),
        options=MethodOptions.parse(
            args.model, args.judge, args.detector, args.policy_server, args.time_limit
        ),
        per_task=args.per_task,
        max_seeds=args.max_seeds,
        out=Path(args.out),
        fps=args.fps,
        overwrite=args.overwrite,
        resume=args.resume,
    )


def demos_command(args: argparse.Namespace, console: Console) -> int:
    from langmp.demos.frames import FrameSampler
    from langmp.demos.record import record_demos

    spec = parse_demos_spec(args)
    FrameSampler(spec.fps)  # checks --fps before anything runs
    console.print(
        f"[bold]langmp demos[/bold]: {len(spec.tasks)} tasks x {spec.per_task} successes "
        f"(at most {spec.max_seeds} seeds each) by {spec.method.name} into "
        f"[green]{escape(str(spec.out))}[/green]"
    )

    def on_episode(tried: Any, tally: Any) -> None:
        if tried.error is not None:
            console.print(
                f"{escape(tried.task)} seed {tried.seed}: [red]not run[/red]: {escape(tried.error)}"
            )
            return
        verdict = "[green]success[/green]" if tried.success else "[red]failure[/red]"
        console.print(
            f"{escape(tried.task)} seed {tried.seed}: {verdict} ({tried.frames} frames); "
            f"{tally.successes}/{tally.wanted}"
        )

    tallies = record_demos(spec, on_episode=on_episode)
    for tally in tallies:
        note = "" if tally.complete else f" [red]short: {tally.seeds_tried} seeds tried[/red]"
        console.print(
            f"{escape(tally.task)}: {tally.successes}/{tally.wanted} demonstrations{note}"
        )
    return EXIT_OK if all(t.complete for t in tallies) else EXIT_SHORT
