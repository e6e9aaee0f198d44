"""``langmp scenes``: the built-in scenes, their objects and checked instructions."""

from __future__ import annotations

import argparse
from typing import Any

from rich.console import Console
from rich.table import Table

from langmp.checkers import SCENE_TASKS
from langmp.cli.exit_codes import EXIT_SUCCESS
from langmp.run.scenes import DESK_SCENE
from langmp.sim.builtin_scenes import builtin_scenes
from langmp.tasks.desk_scene import BLOCKS as DESK_BLOCKS
from langmp.tasks.desk_scene import FIXTURES


def add_scenes_parser(commands: Any) -> None:
    scenes = commands.add_parser("scenes", help="list the built-in scenes")
    scenes.set_defaults(handler=command)


def command(args: argparse.Namespace, console: Console) -> int:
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
    table.add_row(
        DESK_SCENE,
        ", ".join((*(o.name for o in FIXTURES), *DESK_BLOCKS)),
        "the CALVIN-style desk of langmp eval --suite chains, at rest",
        "any desk task's (langmp tasks)",
    )
    console.print(table)
    return EXIT_SUCCESS
