"""Table I's picking rows: which object the words mean ("on the left", "rightmost", "in the
middle", "to the right of the can"), picked up and held, and no other.

Each scene mixes the referent with look-alikes (the other chip bag, the other cans) and
distractors, drawn from the seed until the words pick out one object unambiguously.
"""

from __future__ import annotations

from collections.abc import Callable

from langmp.checkers.base import TaskChecker
from langmp.checkers.compose import AllOf
from langmp.checkers.lifted import LiftedChecker
from langmp.checkers.undisturbed import Undisturbed
from langmp.sim.scene_spec import SceneSpec
from langmp.tasks.table_one.layouts import (
    DISTINCT_Y_M,
    by_y,
    distinct_in_y,
    draw,
    obj,
    of_kind,
    right_of,
    xy,
)
from langmp.tasks.task import Tag, Task

_BAG_BLUE = (0.2, 0.6, 0.9, 1.0)
_CAN_GREEN = (0.1, 0.5, 0.2, 1.0)
_FRUITS = ("banana", "apple", "orange", "pear")

CHECK_LINE = (
    "{what} is held at least 5 cm above where it rested; no other {kind} is lifted, and every "
    "other object stays upright within 3 cm of where it stood"
)


def _pick_check(scene: SceneSpec, chosen: str, look_alikes: tuple[str, ...]) -> TaskChecker:
    others = tuple(o.name for o in scene.objects if o.name != chosen)
    return AllOf(
        (
            LiftedChecker(chosen, others=look_alikes),
            Undisturbed(must_stay=tuple(n for n in others if n not in look_alikes)),
        ),
        f"pick the {chosen}",
    )


def _bags_and_cans(seed: int) -> SceneSpec:
    return draw(
        "chip-bags-cans",
        (
            obj("chip bag 1", "chip bag"),
            obj("chip bag 2", "chip bag", rgba=_BAG_BLUE),
            obj("can 1", "can"),
            obj("can 2", "can", rgba=_CAN_GREEN),
        ),
        seed,
        accept=lambda s: (
            distinct_in_y(s, of_kind(s, ("chip bag",))) and distinct_in_y(s, of_kind(s, ("can",)))
        ),
    )


def _left_bag(scene: SceneSpec) -> tuple[str, ...]:
    return by_y(scene, of_kind(scene, ("chip bag",)))[:1]


def _rightmost_can(scene: SceneSpec) -> tuple[str, ...]:
    return by_y(scene, of_kind(scene, ("can",)))[-1:]


def _fruits_in_a_row(seed: int) -> SceneSpec:
    return draw(
        "fruits",
        (obj("banana"), obj("apple"), obj("orange"), obj("can")),
        seed,
        accept=lambda s: distinct_in_y(s, of_kind(s, _FRUITS)),
    )


def _middle_fruit(scene: SceneSpec) -> tuple[str, ...]:
    fruits = by_y(scene, of_kind(scene, _FRUITS))
    return (fruits[len(fruits) // 2],)


def _bags_beside_a_can(seed: int) -> SceneSpec:
    def one_each_side(s: SceneSpec) -> bool:
        can_y = float(xy(s, "can")[1])
        ys = sorted(float(xy(s, n)[1]) for n in of_kind(s, ("chip bag",)))
        return ys[0] <= can_y - DISTINCT_Y_M and ys[1] >= can_y + DISTINCT_Y_M

    return draw(
        "chip-bags-can",
        (
            obj("chip bag 1", "chip bag"),
            obj("chip bag 2", "chip bag", rgba=_BAG_BLUE),
            obj("can"),
            obj("apple"),
        ),
        seed,
        accept=one_each_side,
    )


def _bag_right_of_can(scene: SceneSpec) -> tuple[str, ...]:
    return right_of(scene, of_kind(scene, ("chip bag",)), "can")[:1]


def _task(
    name: str,
    instruction: str,
    scene: Callable[[int], SceneSpec],
    referent: Callable[[SceneSpec], tuple[str, ...]],
    kinds: tuple[str, ...],
    what: str,
    kind_words: str,
) -> Task:
    def make_checker(s: SceneSpec) -> TaskChecker:
        (chosen,) = referent(s)
        return _pick_check(s, chosen, tuple(n for n in of_kind(s, kinds) if n != chosen))

    return Task(
        name=name,
        instruction=instruction,
        tags=frozenset({Tag.SPATIAL}),
        scene_name=name,
        scene=scene,
        make_checker=make_checker,
        checker_line=CHECK_LINE.format(what=what, kind=kind_words),
        objects=referent,
        paper_row=instruction,
    )


TASKS: tuple[Task, ...] = (
    _task(
        "pick-left-chip-bag",
        "pick the chip bag on the left of the table",
        _bags_and_cans,
        _left_bag,
        ("chip bag",),
        "the chip bag farther left (+y)",
        "chip bag",
    ),
    _task(
        "pick-rightmost-can",
        "pick the rightmost can",
        _bags_and_cans,
        _rightmost_can,
        ("can",),
        "the can farthest right (-y)",
        "can",
    ),
    _task(
        "pick-middle-fruit",
        "pick the fruit in the middle",
        _fruits_in_a_row,
        _middle_fruit,
        _FRUITS,
        "the middle one of the three fruits from left to right",
        "fruit",
    ),
    _task(
        "pick-chip-bag-right-of-can",
        "pick the chip bag which is to the right of the can",
        _bags_beside_a_can,
        _bag_right_of_can,
        ("chip bag",),
        "the chip bag on the can's right (-y)",
        "chip bag",
    ),
)
