"""The ``langmp`` command line: ``run``, ``eval``, ``tasks``, ``demos``, ``scenes``, ``plot`` and
``dmp-demo``, one module each. Headless rendering is chosen before any command loads MuJoCo."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from rich.console import Console
from rich.markup import escape

from langmp.cli.exit_codes import (
    EXIT_BAD_INPUT,
    EXIT_SUCCESS,
    EXIT_TASK_FAILED,
    EXIT_UNCHECKED,
)
from langmp.errors import LangmpError
from langmp.sim.headless import use_headless_rendering

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_SUCCESS",
    "EXIT_TASK_FAILED",
    "EXIT_UNCHECKED",
    "build_parser",
    "main",
]


class _Parser(argparse.ArgumentParser):
    """argparse, but its usage errors name the program and exit 2 without a traceback."""


def build_parser() -> argparse.ArgumentParser:
    """Every command's parser (each command module adds its own)."""
    from langmp.cli import demos, dmp_demo, eval, plot, run, scenes

    parser = _Parser(prog="langmp", description="Language Movement Primitives")
    commands = parser.add_subparsers(dest="command", required=True)
    dmp_demo.add_dmp_demo_parser(commands)
    run.add_run_parser(commands)
    plot.add_plot_parser(commands)
    scenes.add_scenes_parser(commands)
    eval.add_eval_parsers(commands, eval.eval_command, eval.tasks_command)
    demos.add_demos_parser(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """``langmp ARGS``: the exit code (``langmp.cli.exit_codes``)."""
    use_headless_rendering()
    console = Console(stderr=False)
    args = build_parser().parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    try:
        code: int = args.handler(args, console)
    except LangmpError as error:
        Console(stderr=True).print(f"[red]error:[/red] {escape(str(error))}")
        return EXIT_BAD_INPUT
    return code


if __name__ == "__main__":
    sys.exit(main())
