"""``langmp eval --suite chains``: the chains harness on the command line, parsed into a
``ChainSpec`` before anything runs (bad input exits 2 with a message)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from rich.console import Console
from rich.markup import escape

from langmp.cli.report import report_outcome
from langmp.errors import InvalidInputError

if TYPE_CHECKING:
    from langmp.eval.chains.spec import ChainSpec


def parse_chain_spec(args: argparse.Namespace) -> ChainSpec:
    from langmp.config.options import MethodOptions
    from langmp.config.run import validate_fps
    from langmp.eval.chains.spec import ChainSpec
    from langmp.methods.registry import parse_methods

    if args.tasks != "all":
        raise InvalidInputError("--suite chains draws its own tasks; leave --tasks out")
    if args.backend != "process" or args.ray_address:
        raise InvalidInputError("--suite chains runs in local processes; leave --backend out")
    return ChainSpec(
        methods=parse_methods(args.methods),
        options=MethodOptions.parse(
            args.model, args.judge, args.detector, args.policy_server, args.time_limit
        ),
        chains=args.chains,
        out=Path(args.out),
        workers=args.workers,
        video_fps=None if args.no_video else validate_fps(args.fps),
        plots=args.plots,
    )


def chains_command(args: argparse.Namespace, console: Console) -> int:
    from langmp.eval.chains.harness import run_chains
    from langmp.eval.chains.runner import ChainRecord

    spec = parse_chain_spec(args)
    console.print(
        f"[bold]langmp eval --suite chains[/bold]: {spec.chains} chains x {len(spec.methods)} "
        f"methods, {spec.workers} workers into [green]{escape(str(spec.out))}[/green]"
    )

    def on_progress(record: ChainRecord | None, done: int, total: int) -> None:
        if record is None:
            console.print(f"{done} of {total} chains finished earlier")
            return
        console.print(
            f"[{done}/{total}] {record.method} chain {record.seed}: {record.completed}/"
            f"{len(record.tasks)} ({', '.join(record.tasks)}) in {record.chain_s:.0f} s"
        )

    outcome = run_chains(spec, on_progress=on_progress)
    return report_outcome(
        console, "chains", outcome.ran, outcome.skipped, spec.out, outcome.table.markdown(),
        outcome.crashed,
    )  # fmt: skip
