"""Table I's pushing rows: an object pushed (not lifted) over, to another object or a way along
the table: the left of two bottles knocked over, the bottle pushed to the orange, the can
pushed to the right, the pan moved to the left.

Each scene leaves the pushed object room and a clear corridor the way it must go (no other
object within ``CORRIDOR_M`` of its path), so a push done right disturbs nothing else.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from langmp.checkers.base import TaskChecker
from langmp.checkers.compose import AllOf
from langmp.checkers.moved import KnockedOverChecker, MovedChecker, NearChecker, Place
from langmp.checkers.undisturbed import Undisturbed
from langmp.sim.scene_spec import (
    ObjectSpec,
    PlacementRegion,
    SceneSpec,
    footprint_corners,
    randomize_poses,
    rectangles_overlap,
)
from langmp.tasks.table_one.layouts import by_y, distinct_in_y, draw, obj, of_kind, xy
from langmp.tasks.task import Tag, Task

_BOTTLE_GREEN = (0.2, 0.75, 0.35, 1.0)
CORRIDOR_M = 0.05
"""Least free table between another object's footprint and the pushed object's swept path."""
TOPPLE_REACH_M = 0.25
"""How far a toppled bottle (20 cm tall) may reach from where it stood, any way it falls."""
_HALF_WIDTH_M = 0.05
"""Half an apple or a bottle across, with a little margin."""
NEAR_ORANGE_M = 0.12
"""Pushed to the orange: centers within 12 cm (the two touch at 7 cm), so at most a 5 cm gap."""
TOWARDS_M = 0.08
MIN_OUTWARD = -0.2
"""Least cosine between the push and the way out from the robot base: a Panda pushing a 20 cm
bottle toward its base has its wrist (link 6, 9 cm nearer the base than the hand and from
15 cm up) over the bottle, so a push that comes back toward the base hits it."""
MOVED_M = 0.08
PAN_MOVED_M = 0.10


def _others(scene: SceneSpec, *names: str) -> tuple[str, ...]:
    return tuple(o.name for o in scene.objects if o.name not in names)


def _spec(scene: SceneSpec, name: str) -> ObjectSpec:
    return next(o for o in scene.objects if o.name == name)


def _corridor_clear(
    scene: SceneSpec, moved: str, end_xy: np.ndarray, target: str | None = None
) -> bool:
    """No footprint but the ``target``'s comes within ``CORRIDOR_M`` of ``moved``'s footprint
    swept to ``end_xy`` (in 1 cm steps)."""
    spec = _spec(scene, moved)
    start = np.asarray(spec.xy_m)
    steps = max(2, int(np.ceil(float(np.linalg.norm(end_xy - start)) / 0.01)) + 1)
    others = [_spec(scene, n) for n in _others(scene, moved, *([target] if target else []))]
    return not any(
        rectangles_overlap(
            footprint_corners(start + t * (end_xy - start), spec.resolved_size_m, spec.yaw_rad),
            footprint_corners(np.asarray(o.xy_m), o.resolved_size_m, o.yaw_rad, CORRIDOR_M),
        )
        for t in np.linspace(0.0, 1.0, steps)
        for o in others
    )


# -- knock over the left bottle -------------------------------------------------------------------


def _two_bottles(seed: int) -> SceneSpec:
    def clear(s: SceneSpec) -> bool:
        bottles = of_kind(s, ("bottle",))
        left = by_y(s, bottles)[0]
        return distinct_in_y(s, bottles) and all(
            float(np.linalg.norm(xy(s, n) - xy(s, left))) >= TOPPLE_REACH_M + _HALF_WIDTH_M
            for n in _others(s, left)
        )

    return draw(
        "two-bottles",
        (obj("bottle 1", "bottle"), obj("bottle 2", "bottle", rgba=_BOTTLE_GREEN), obj("apple")),
        seed,
        accept=clear,
    )


def _left_bottle(scene: SceneSpec) -> tuple[str, ...]:
    return by_y(scene, of_kind(scene, ("bottle",)))[:1]


def _knocked_over(scene: SceneSpec) -> TaskChecker:
    (left,) = _left_bottle(scene)
    return AllOf(
        (KnockedOverChecker(left), Undisturbed(must_stay=_others(scene, left))),
        f"knock over the {left}",
    )


# -- push the bottle to the orange ----------------------------------------------------------------


def _bottle_and_orange(seed: int) -> SceneSpec:
    """The orange lies beside or beyond the bottle, seen from the robot, 22 to 35 cm away."""

    def clear(s: SceneSpec) -> bool:
        bottle, orange = xy(s, "bottle"), xy(s, "orange")
        distance = float(np.linalg.norm(orange - bottle))
        outward = float((orange - bottle) @ bottle) / (distance * float(np.linalg.norm(bottle)))
        return (
            0.22 <= distance <= 0.35
            and outward >= MIN_OUTWARD
            and _corridor_clear(s, "bottle", orange, "orange")
        )

    return draw("bottle-orange", (obj("bottle"), obj("orange"), obj("cube")), seed, accept=clear)


def _pushed_to_orange(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (
            NearChecker("bottle", Place("the orange", ("orange",)), NEAR_ORANGE_M, TOWARDS_M, True),
            Undisturbed(must_stay=_others(scene, "bottle")),
        ),
        "push the bottle to the orange",
    )


# -- push the can towards the right ---------------------------------------------------------------

_RIGHT = np.array([0.0, -1.0])
_LEFT = -_RIGHT


def _room(
    moved: str, direction: np.ndarray, length_m: float, max_abs_y_m: float
) -> Callable[[SceneSpec], bool]:
    """The pushed object has ``length_m`` of clear table ``direction`` of it."""

    def accept(s: SceneSpec) -> bool:
        start = xy(s, moved)
        end = start + direction * length_m
        return abs(float(end[1])) <= max_abs_y_m and _corridor_clear(s, moved, end)

    return accept


def _can_with_room(seed: int) -> SceneSpec:
    return draw(
        "can-push-right",
        (obj("can"), obj("apple"), obj("chip bag")),
        seed,
        accept=_room("can", _RIGHT, 0.18, 0.3),
    )


def _can_right(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (
            MovedChecker("can", (0.0, -1.0), "to the right", MOVED_M, upright=True),
            Undisturbed(must_stay=_others(scene, "can")),
        ),
        "push the can towards the right",
    )


# -- move the pan to the left ---------------------------------------------------------------------


def _pan_with_room(seed: int) -> SceneSpec:
    """The pan stands right of the middle (its 20 cm width leaves little room on a 60 cm
    wide table); the can and the banana are scattered around it."""
    full = PlacementRegion()
    start = replace(full, y_range_m=(-0.3, 0.08))

    def arrange(template: SceneSpec, derived: int, gap: float) -> SceneSpec:
        rng = np.random.default_rng(derived)
        pan_only = replace(template, objects=tuple(o for o in template.objects if o.name == "pan"))
        placed = randomize_poses(pan_only, int(rng.integers(2**31)), start, gap).objects[0]
        whole = replace(
            template,
            objects=tuple(placed if o.name == "pan" else o for o in template.objects),
        )
        return randomize_poses(whole, int(rng.integers(2**31)), full, gap, keep=("pan",))

    return draw(
        "pan-left",
        (obj("pan"), obj("can"), obj("banana")),
        seed,
        arrange=arrange,
        accept=_room("pan", _LEFT, 0.15, 0.36),
    )


def _pan_left(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (
            MovedChecker("pan", (0.0, 1.0), "to the left", PAN_MOVED_M, upright=True),
            Undisturbed(must_stay=_others(scene, "pan")),
        ),
        "move the pan to the left",
    )


_SPATIAL = frozenset({Tag.SPATIAL})

TASKS: tuple[Task, ...] = (
    Task(
        "knock-over-left-bottle",
        "knock over the left bottle",
        _SPATIAL,
        "two-bottles",
        _two_bottles,
        _knocked_over,
        "the bottle farther left (+y) ends on its side (up axis over 60 degrees from vertical); "
        "the other bottle and the apple stay upright within 3 cm",
        _left_bottle,
        paper_row="knock over the left bottle",
    ),
    Task(
        "push-bottle-to-orange",
        "push the bottle to the orange",
        _SPATIAL,
        "bottle-orange",
        _bottle_and_orange,
        _pushed_to_orange,
        "the bottle ends upright and resting with its center within 12 cm of the orange's, at "
        "least 8 cm closer than it started; the orange and the cube stay upright within 3 cm",
        lambda s: ("bottle", "orange"),
        paper_row="push the bottle to the orange",
    ),
    Task(
        "push-can-right",
        "push the can towards the right",
        _SPATIAL,
        "can-push-right",
        _can_with_room,
        _can_right,
        "the can ends upright and resting at least 8 cm further right (-y), no more sideways "
        "than that; the apple and the chip bag stay upright within 3 cm",
        lambda s: ("can",),
        paper_row="push the can towards the right",
    ),
    Task(
        "move-pan-left",
        "move the pan to the left",
        _SPATIAL,
        "pan-left",
        _pan_with_room,
        _pan_left,
        "the pan ends upright and resting at least 10 cm further left (+y), no more sideways "
        "than that; the can and the banana stay upright within 3 cm",
        lambda s: ("pan",),
        paper_row="move the pan to the left",
        approximations="the pan is rigid MuJoCo primitives (a disc, a ring of 16 wall boxes, a "
        "box handle), 600 g",
    ),
)
