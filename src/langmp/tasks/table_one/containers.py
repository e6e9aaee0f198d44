"""Table I's container rows: the apple placed in the bowl and taken out of it again, the ball
dropped into the cup. The "(obstacles included)" rows stand a bottle on the way, which nothing
may touch.

In means resting in the cavity: the object's center over the container's floor, below its rim,
held up by the container (not the table) and released. The bowl and the cup are the library's
(``langmp.sim.objects``); the cup is fixed to the table.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from langmp.checkers.base import TaskChecker
from langmp.checkers.compose import AllOf
from langmp.checkers.inside import InsideChecker, OutOfChecker
from langmp.checkers.undisturbed import Undisturbed
from langmp.sim.objects import get_kind
from langmp.sim.scene_spec import SceneSpec, randomize_poses
from langmp.tasks.table_one.layouts import between, draw, obj, of_kind
from langmp.tasks.task import Tag, Task

BOWL_CAVITY_M = 0.05
"""Where the center of something resting in the bowl can be: over its 5.5 cm floor (the flared
wall keeps a 7.5 cm apple's center within about 3.5 cm of the axis)."""
CUP_CAVITY_M = 0.035
"""The cup's inner radius (8 cm across, 5 mm wall)."""
BOWL_RADIUS_M = get_kind("bowl").size_m[0] / 2
BOWL_RIM_M = get_kind("bowl").size_m[2]
CUP_RIM_M = get_kind("cup").size_m[2]
_OBSTACLE = "bottle"


def _others(scene: SceneSpec, *names: str) -> tuple[str, ...]:
    return tuple(o.name for o in scene.objects if o.name not in names)


def _fixed(*names: str) -> Callable[[SceneSpec], tuple[str, ...]]:
    return lambda scene: names


def _put_in(
    moved: str, container: str, cavity_m: float, rim_m: float
) -> Callable[[SceneSpec], TaskChecker]:
    def make_checker(scene: SceneSpec) -> TaskChecker:
        return AllOf(
            (
                InsideChecker(moved, container, cavity_m, rim_m),
                Undisturbed(
                    must_stay=_others(scene, moved),
                    must_not_touch=of_kind(scene, (_OBSTACLE,)),
                ),
            ),
            f"{moved} into the {container}",
        )

    return make_checker


# -- place the apple in the bowl ------------------------------------------------------------------


def _apple_bowl(seed: int) -> SceneSpec:
    return draw("apple-bowl", (obj("apple"), obj("bowl"), obj("orange")), seed)


def _apple_bowl_obstacle(seed: int) -> SceneSpec:
    return draw(
        "apple-bowl-obstacle",
        (obj("apple"), obj("bowl"), obj(_OBSTACLE)),
        seed,
        arrange=between("apple", "bowl", _OBSTACLE),
    )


# -- pick the apple from the bowl and place it on the table -------------------------------------


def _apple_in_bowl(seed: int) -> SceneSpec:
    """The bowl and the others scattered, the apple dropped in the bowl (within 1 cm of its
    axis, turned at random)."""

    def arrange(template: SceneSpec, derived: int, gap: float) -> SceneSpec:
        rng = np.random.default_rng(derived)
        outside = replace(template, objects=tuple(o for o in template.objects if o.name != "apple"))
        placed = {
            o.name: o
            for o in randomize_poses(outside, int(rng.integers(2**31)), min_gap_m=gap).objects
        }
        x, y = np.asarray(placed["bowl"].xy_m) + rng.uniform(-0.01, 0.01, 2)
        placed["apple"] = replace(
            next(o for o in template.objects if o.name == "apple"),
            xy_m=(float(x), float(y)),
            yaw_rad=float(rng.uniform(-np.pi, np.pi)),
        )
        return replace(template, objects=tuple(placed[o.name] for o in template.objects))

    return draw("apple-in-bowl", (obj("apple"), obj("bowl"), obj("can")), seed, arrange=arrange)


def _out_of_bowl(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (
            OutOfChecker("apple", "bowl", BOWL_RADIUS_M),
            Undisturbed(must_stay=_others(scene, "apple")),
        ),
        "the apple out of the bowl onto the table",
    )


# -- drop the ball into the cup -------------------------------------------------------------------


def _ball_cup(seed: int) -> SceneSpec:
    return draw("ball-cup", (obj("ball"), obj("cup"), obj("apple")), seed)


def _ball_cup_obstacle(seed: int) -> SceneSpec:
    return draw(
        "ball-cup-obstacle",
        (obj("ball"), obj("cup"), obj(_OBSTACLE)),
        seed,
        arrange=between("ball", "cup", _OBSTACLE),
    )


_UNTOUCHED = "; the bottle on the way is never touched (by the arm or what it carries)"
_APPLE_IN = (
    "the apple rests in the bowl (center within 5 cm of its axis, below its rim, held up by the "
    "bowl, released); the bowl and the {other} stay upright within 3 cm"
)
_BALL_IN = (
    "the ball rests in the cup (center within its 3.5 cm inner radius, below its rim, held up by "
    "the cup, released); the cup and the {other} stay upright within 3 cm"
)
_SIMPLIFIED_CUP = (
    "the cup is fixed to the table (a light cup would otherwise tip when the ball hits its rim)"
)

TASKS: tuple[Task, ...] = (
    Task(
        "apple-in-bowl",
        "place the apple in the bowl",
        frozenset(),
        "apple-bowl",
        _apple_bowl,
        _put_in("apple", "bowl", BOWL_CAVITY_M, BOWL_RIM_M),
        _APPLE_IN.format(other="orange"),
        _fixed("apple", "bowl"),
        paper_row="place the apple in the bowl",
    ),
    Task(
        "apple-in-bowl-obstacle",
        "place the apple in the bowl",
        frozenset({Tag.OBSTACLE}),
        "apple-bowl-obstacle",
        _apple_bowl_obstacle,
        _put_in("apple", "bowl", BOWL_CAVITY_M, BOWL_RIM_M),
        _APPLE_IN.format(other="bottle") + _UNTOUCHED,
        _fixed("apple", "bowl"),
        paper_row="place the apple in the bowl (obstacles included)",
    ),
    Task(
        "apple-from-bowl-to-table",
        "pick the apple from the bowl and place it on the table",
        frozenset(),
        "apple-in-bowl",
        _apple_in_bowl,
        _out_of_bowl,
        "the apple, which starts in the bowl, rests on the table outside it (center more than "
        "8 cm from the bowl's axis, touching the table, released); the bowl and the can stay "
        "upright within 3 cm",
        _fixed("apple", "bowl"),
        paper_row="pick the apple from the bowl and place it on the table",
    ),
    Task(
        "ball-into-cup",
        "drop the ball into the cup",
        frozenset(),
        "ball-cup",
        _ball_cup,
        _put_in("ball", "cup", CUP_CAVITY_M, CUP_RIM_M),
        _BALL_IN.format(other="apple"),
        _fixed("ball", "cup"),
        paper_row="drop the ball into the cup",
        approximations=_SIMPLIFIED_CUP,
    ),
    Task(
        "ball-into-cup-obstacle",
        "drop the ball into the cup",
        frozenset({Tag.OBSTACLE}),
        "ball-cup-obstacle",
        _ball_cup_obstacle,
        _put_in("ball", "cup", CUP_CAVITY_M, CUP_RIM_M),
        _BALL_IN.format(other="bottle") + _UNTOUCHED,
        _fixed("ball", "cup"),
        paper_row="drop the ball into the cup (obstacles included)",
        approximations=_SIMPLIFIED_CUP,
    ),
)
