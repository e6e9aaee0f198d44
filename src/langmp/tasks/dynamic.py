"""The reactive-adaptation tasks: Table II's five rows with their target moved by a scripted
motion, and Table III's two rows with an obstacle that appears on the path or is removed from
it while the arm carries the object (``langmp.sim.scene_script``).

Each is a Table I row's scene and checker; the checker judges at the target's final pose, and
"stays where it stood" no longer applies to the object the script moves (the target, or the
obstacle; "never touched" still does). The motion and the event are drawn from the seed.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, Final

import numpy as np

from langmp.checkers.base import TaskChecker
from langmp.sim.scene_script import (
    ObstacleChange,
    SceneScript,
    draw_event,
    draw_motion,
)
from langmp.sim.scene_spec import SceneSpec
from langmp.sim.world import TABLE_CENTER_XY_M
from langmp.tasks.table_one import TABLE_ONE
from langmp.tasks.table_one.layouts import xy
from langmp.tasks.task import Dynamics, Task

_BY_NAME: Final = {t.name: t for t in TABLE_ONE}


def exempt(checker: Any, name: str) -> Any:
    """``checker`` with ``name`` left out of every ``must_stay`` in it (the script moves that
    object, so "it stays where it stood" would judge the script, not the robot)."""
    if not dataclasses.is_dataclass(checker) or isinstance(checker, type):
        return checker
    changes: dict[str, Any] = {}
    for f in dataclasses.fields(checker):
        if not f.init:
            continue
        value = getattr(checker, f.name)
        if f.name == "must_stay":
            changes[f.name] = tuple(n for n in value if n != name)
        elif isinstance(value, tuple) and value and dataclasses.is_dataclass(value[0]):
            changes[f.name] = tuple(exempt(part, name) for part in value)
    return dataclasses.replace(checker, **changes) if changes else checker


def _exempting(
    base: Callable[[SceneSpec], TaskChecker], target: Callable[[SceneSpec], str]
) -> Callable[[SceneSpec], TaskChecker]:
    def make(scene: SceneSpec) -> TaskChecker:
        return exempt(base(scene), target(scene))

    return make


def _named(name: str) -> Callable[[SceneSpec], str]:
    return lambda scene: name


def _first_object(row: Task) -> Callable[[SceneSpec], str]:
    return lambda scene: row.objects(scene)[0]


def _moving(row_name: str, target: Callable[[SceneSpec], str], after_lift: str | None) -> Task:
    row = _BY_NAME[row_name]

    def script(scene: SceneSpec, seed: int) -> SceneScript:
        name = target(scene)
        toward = np.asarray(TABLE_CENTER_XY_M) - xy(scene, name)
        return SceneScript(
            motions=(
                draw_motion(
                    name, seed, toward=(float(toward[0]), float(toward[1])), after_lift=after_lift
                ),
            )
        )

    return dataclasses.replace(
        row,
        name=f"{row.name}-moving",
        make_checker=_exempting(row.make_checker, target),
        checker_line=row.checker_line
        + "; judged where the moved target ends (its own shift from the script does not count)",
        dynamics=Dynamics.MOVING,
        script=script,
        approximations=(row.approximations + "; " if row.approximations else "")
        + "the target slides kinematically (its pose is set each tick) until the arm touches it",
    )


def _obstacle(row_name: str, obstacle: str, carried: str, change: ObstacleChange) -> Task:
    row = _BY_NAME[row_name]

    def script(scene: SceneSpec, seed: int) -> SceneScript:
        return SceneScript(events=(draw_event(obstacle, change, seed, after_lift=carried),))

    words = "appears on the way" if change is ObstacleChange.APPEARS else "is removed"
    base = row.name.removesuffix("-obstacle")
    return dataclasses.replace(
        row,
        name=f"{base}-obstacle-{change.value}",
        make_checker=_exempting(row.make_checker, _named(obstacle)),
        checker_line=row.checker_line
        + f" (the {obstacle} {words} while the {carried} is carried, so only its never being "
        "touched counts, not where it stands)",
        dynamics=Dynamics.DYNAMIC,
        script=script,
        paper_row=(row.paper_row or row.instruction).replace(
            "(obstacles included)",
            "(emerging obstacle)" if change is ObstacleChange.APPEARS else "(obstacle removed)",
        ),
    )


def _banana_plate(change: ObstacleChange) -> Task:
    task = _obstacle("banana-plate-obstacle", "bottle", "banana", change)
    return dataclasses.replace(task, name=f"banana-on-plate-obstacle-{change.value}")


MOVING_TASKS: Final = (
    _moving("apple-in-bowl", _named("bowl"), "apple"),
    _moving("wipe-plate", _named("plate"), "sponge"),
    _moving("hang-shirt", _named("hanger"), "shirt"),
    _moving("knock-over-left-bottle", _first_object(_BY_NAME["knock-over-left-bottle"]), None),
    _moving("stir-mug", _named("mug"), None),
)
"""Table II, in the paper's order."""

DYNAMIC_TASKS: Final = (
    _banana_plate(ObstacleChange.APPEARS),
    _banana_plate(ObstacleChange.REMOVED),
    _obstacle("ball-into-cup-obstacle", "bottle", "ball", ObstacleChange.APPEARS),
    _obstacle("ball-into-cup-obstacle", "bottle", "ball", ObstacleChange.REMOVED),
)
"""Table III's T1-T4, in the paper's order."""
