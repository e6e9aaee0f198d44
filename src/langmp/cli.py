"""The ``langmp`` command line."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from rich.console import Console
from rich.markup import escape

from langmp.errors import LangmpError


def _dmp_demo(args: argparse.Namespace, console: Console) -> int:
    from langmp.dmp.demo import run_demo

    result = run_demo(Path(args.out), duration_s=args.duration)
    for label, trajectory in zip(result.labels, result.trajectories, strict=True):
        final = trajectory.positions[-1]
        console.print(
            f"[bold]{label}[/bold]: ends at x={final[0]:.4f} y={final[1]:.4f} z={final[2]:.4f} m, "
            f"yaw={final[3]:.4f} rad, gripper={final[4]:.3f}"
        )
    console.print(f"wrote [green]{result.figure_path}[/green]")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="langmp", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("dmp-demo", help="plot a five-DoF DMP family to a PNG")
    demo.add_argument("--out", default="runs/dmp-demo", help="output folder")
    demo.add_argument("--duration", type=float, default=4.0, help="DMP duration T in seconds")
    demo.set_defaults(handler=_dmp_demo)
    from langmp.agent.commands import add_run_parser, add_scenes_parser

    add_run_parser(commands)
    add_scenes_parser(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    # Headless software rendering unless the user chose otherwise (read when MuJoCo loads).
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
    console = Console(stderr=False)
    args = build_parser().parse_args(argv)
    try:
        code: int = args.handler(args, console)
    except LangmpError as error:
        Console(stderr=True).print(f"[red]error:[/red] {escape(str(error))}")
        return 2
    return code


if __name__ == "__main__":
    sys.exit(main())
