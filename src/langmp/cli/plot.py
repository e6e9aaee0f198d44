"""``langmp plot``: draw the DMP plots of recorded runs from their records."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console

from langmp.agent.run_folder import SUMMARY_FILE, plot_recorded_attempts
from langmp.cli.exit_codes import EXIT_SUCCESS
from langmp.errors import InvalidInputError


def add_plot_parser(commands: Any) -> None:
    plot = commands.add_parser(
        "plot",
        help="draw the DMP plots of recorded runs (run folders, or an eval folder's runs)",
    )
    plot.add_argument("folders", nargs="+", help="run folders, or folders holding them")
    plot.set_defaults(handler=command)


def command(args: argparse.Namespace, console: Console) -> int:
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
