"""``langmp dmp-demo``: a figure of a five-DoF DMP family."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console

from langmp.cli.exit_codes import EXIT_SUCCESS
from langmp.dmp.demo import run_demo
from langmp.errors import InvalidInputError


def add_dmp_demo_parser(commands: Any) -> None:
    demo = commands.add_parser("dmp-demo", help="plot a five-DoF DMP family to a PNG")
    demo.add_argument("--out", default="runs/dmp-demo", help="output folder")
    demo.add_argument("--duration", type=float, default=4.0, help="DMP duration T in seconds")
    demo.set_defaults(handler=command)


def command(args: argparse.Namespace, console: Console) -> int:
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
