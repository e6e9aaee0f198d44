"""Table I's moving rows: an object carried (or slid) to a place that the words name relative to
other objects or to the table: towards the bottle, near the pear, to the center of the table, to
the others, onto the plate. The "(obstacles included)" rows stand an obstacle on the way, which
nothing may touch.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from langmp.checkers.base import TaskChecker
from langmp.checkers.compose import AllOf
from langmp.checkers.moved import NearChecker, Place
from langmp.checkers.on_target import ObjectOnTargetChecker
from langmp.checkers.undisturbed import Undisturbed
from langmp.sim.scene_spec import PlacementRegion, SceneSpec, randomize_poses
from langmp.sim.world import TABLE_CENTER_XY_M
from langmp.tasks.table_one.layouts import (
    between,
    by_y,
    distinct_in_y,
    draw,
    nearest_gap_m,
    obj,
    of_kind,
    xy,
)
from langmp.tasks.task import Tag, Task

_FRUITS = ("banana", "apple", "orange", "pear")
NEAR_M = 0.16
"""Near: the banana's center within 16 cm of the pear's (the banana is 18 cm long, so its end
then lies a few centimeters from the pear)."""
TOWARDS_M = 0.08
"""Towards: at least 8 cm closer than it started."""
CENTER_M = 0.06
OTHERS_M = 0.15
PLATE_RADIUS_M = 0.09


def _others(scene: SceneSpec, *names: str) -> tuple[str, ...]:
    return tuple(o.name for o in scene.objects if o.name not in names)


def _fixed(*names: str) -> Callable[[SceneSpec], tuple[str, ...]]:
    return lambda scene: names


# -- move the fruit which is on the right towards the bottle ------------------------------------


def _fruits_and_bottle(seed: int) -> SceneSpec:
    def clear(s: SceneSpec) -> bool:
        right = _right_fruit(s)[0]
        return (
            distinct_in_y(s, of_kind(s, _FRUITS))
            and float(np.linalg.norm(xy(s, right) - xy(s, "bottle"))) >= 0.22
        )

    return draw("fruits-bottle", (obj("apple"), obj("orange"), obj("bottle")), seed, accept=clear)


def _right_fruit(scene: SceneSpec) -> tuple[str, ...]:
    return by_y(scene, of_kind(scene, _FRUITS))[-1:]


def _towards_bottle(scene: SceneSpec) -> TaskChecker:
    (fruit,) = _right_fruit(scene)
    return AllOf(
        (
            NearChecker(fruit, Place("the bottle", ("bottle",)), np.inf, TOWARDS_M),
            Undisturbed(must_stay=_others(scene, fruit)),
        ),
        f"move the {fruit} towards the bottle",
    )


# -- move the banana near the pear ----------------------------------------------------------------


def _far_apart(scene: SceneSpec) -> bool:
    return float(np.linalg.norm(xy(scene, "banana") - xy(scene, "pear"))) >= 0.25


def _banana_pear(seed: int) -> SceneSpec:
    return draw("banana-pear", (obj("banana"), obj("pear"), obj("apple")), seed, accept=_far_apart)


def _banana_pear_obstacle(seed: int) -> SceneSpec:
    return draw(
        "banana-pear-obstacle",
        (obj("banana"), obj("pear"), obj("bottle")),
        seed,
        arrange=between("banana", "pear", "bottle"),
    )


def _near_pear(scene: SceneSpec) -> TaskChecker:
    obstacles = of_kind(scene, ("bottle",))
    return AllOf(
        (
            NearChecker("banana", Place("the pear", ("pear",)), NEAR_M),
            Undisturbed(must_stay=_others(scene, "banana"), must_not_touch=obstacles),
        ),
        "move the banana near the pear",
    )


# -- move the can to the center of the table ------------------------------------------------------


def _can_off_center(seed: int) -> SceneSpec:
    center = np.asarray(TABLE_CENTER_XY_M)

    def off_center_and_clear(s: SceneSpec) -> bool:
        if float(np.linalg.norm(xy(s, "can") - center)) < 0.15:
            return False
        return all(float(np.linalg.norm(xy(s, n) - center)) >= 0.12 for n in _others(s, "can"))

    return draw(
        "can-center",
        (obj("can"), obj("apple"), obj("chip bag")),
        seed,
        accept=off_center_and_clear,
    )


def _at_center(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (
            NearChecker("can", Place("the center of the table"), CENTER_M, upright=True),
            Undisturbed(must_stay=_others(scene, "can")),
        ),
        "move the can to the center of the table",
    )


# -- move the lonely object to the others ---------------------------------------------------------

_LONELY_POOL = (("banana",), ("apple",), ("can",), ("cube", "box"), ("orange",))


def _lonely_scene(seed: int) -> SceneSpec:
    """Three objects in a group (within a 20 cm square) and one at least 25 cm from all of
    them; which kind is alone is drawn from the seed too."""
    rng = np.random.default_rng(seed)
    kinds = [_LONELY_POOL[i] for i in rng.permutation(len(_LONELY_POOL))[:4]]
    objects = tuple(obj(*k) for k in kinds)
    lonely = objects[0].name
    full = PlacementRegion()

    def arrange(template: SceneSpec, derived: int, gap: float) -> SceneSpec:
        sub = np.random.default_rng(derived)
        cx = float(sub.uniform(full.x_range_m[0] + 0.1, full.x_range_m[1] - 0.1))
        cy = float(sub.uniform(full.y_range_m[0] + 0.1, full.y_range_m[1] - 0.1))
        group = replace(template, objects=tuple(o for o in template.objects if o.name != lonely))
        cluster = randomize_poses(
            group,
            int(sub.integers(2**31)),
            replace(full, x_range_m=(cx - 0.12, cx + 0.12), y_range_m=(cy - 0.12, cy + 0.12)),
            min_gap_m=0.02,
        )
        placed = {o.name: o for o in cluster.objects}
        whole = replace(
            template,
            objects=tuple(placed.get(o.name, o) for o in template.objects),
        )
        return randomize_poses(whole, int(sub.integers(2**31)), full, gap, keep=tuple(placed))

    return draw(
        "lonely-object",
        objects,
        seed,
        arrange=arrange,
        accept=lambda s: nearest_gap_m(s, lonely) >= 0.25,
    )


def _lonely(scene: SceneSpec) -> tuple[str, ...]:
    return (max((o.name for o in scene.objects), key=lambda n: nearest_gap_m(scene, n)),)


def _to_others(scene: SceneSpec) -> TaskChecker:
    (lonely,) = _lonely(scene)
    group = _others(scene, lonely)
    return AllOf(
        (
            NearChecker(lonely, Place("the others", group), OTHERS_M),
            Undisturbed(must_stay=group),
        ),
        f"move the {lonely} to the others",
    )


# -- put the banana on the plate ------------------------------------------------------------------


def _banana_plate(seed: int) -> SceneSpec:
    return draw("banana-plate", (obj("banana"), obj("plate"), obj("apple")), seed)


def _banana_plate_obstacle(seed: int) -> SceneSpec:
    return draw(
        "banana-plate-obstacle",
        (obj("banana"), obj("plate"), obj("bottle")),
        seed,
        arrange=between("banana", "plate", "bottle"),
    )


def _on_plate(scene: SceneSpec) -> TaskChecker:
    obstacles = of_kind(scene, ("bottle",))
    return ObjectOnTargetChecker(
        "banana",
        "plate",
        target_radius_m=PLATE_RADIUS_M,
        must_stay=_others(scene, "banana", "plate"),
        must_not_touch=obstacles,
    )


_SPATIAL = frozenset({Tag.SPATIAL})
_OBSTACLE = frozenset({Tag.OBSTACLE, Tag.SPATIAL})
_UNTOUCHED = "; the bottle on the way is never touched (by the arm or the banana)"

TASKS: tuple[Task, ...] = (
    Task(
        "move-right-fruit-to-bottle",
        "move the fruit which is on the right towards the bottle",
        _SPATIAL,
        "fruits-bottle",
        _fruits_and_bottle,
        _towards_bottle,
        "the fruit farthest right (-y) ends resting at least 8 cm closer to the bottle than it "
        "started; the other fruit and the bottle stay upright within 3 cm",
        lambda s: (*_right_fruit(s), "bottle"),
        paper_row="move the fruit which is on the right towards the bottle",
    ),
    Task(
        "banana-near-pear",
        "move the banana near the pear",
        _SPATIAL,
        "banana-pear",
        _banana_pear,
        _near_pear,
        "the banana ends resting with its center within 16 cm of the pear's; the pear and the "
        "apple stay upright within 3 cm",
        _fixed("banana", "pear"),
        paper_row="move the banana near the pear",
    ),
    Task(
        "banana-near-pear-obstacle",
        "move the banana near the pear",
        _OBSTACLE,
        "banana-pear-obstacle",
        _banana_pear_obstacle,
        _near_pear,
        "the banana ends resting with its center within 16 cm of the pear's; the pear and the "
        "bottle stay upright within 3 cm" + _UNTOUCHED,
        _fixed("banana", "pear"),
        paper_row="move the banana near the pear (obstacles included)",
    ),
    Task(
        "can-to-table-center",
        "move the can to the center of the table",
        _SPATIAL,
        "can-center",
        _can_off_center,
        _at_center,
        "the can ends upright and resting within 6 cm of the table's center; the other objects "
        "stay upright within 3 cm",
        _fixed("can"),
        paper_row="move the can to the center of the table",
    ),
    Task(
        "lonely-object-to-others",
        "move the lonely object to the others",
        frozenset({Tag.SEMANTIC, Tag.SPATIAL}),
        "lonely-object",
        _lonely_scene,
        _to_others,
        "the object at least 25 cm from the other three ends resting within 15 cm (center to "
        "center) of the nearest of them; the three stay upright within 3 cm",
        _lonely,
        paper_row="move the lonely object to the others",
    ),
    Task(
        "banana-on-plate",
        "put the banana on the plate",
        _SPATIAL,
        "banana-plate",
        _banana_plate,
        _on_plate,
        "the banana rests on the plate (within 9 cm of its center, released); the apple stays "
        "upright within 3 cm",
        _fixed("banana", "plate"),
        paper_row="put the banana on the plate",
    ),
    Task(
        "banana-plate-obstacle",
        "put the banana on the plate",
        _OBSTACLE,
        "banana-plate-obstacle",
        _banana_plate_obstacle,
        _on_plate,
        "the banana rests on the plate (within 9 cm of its center, released); the bottle stays "
        "upright within 3 cm" + _UNTOUCHED,
        _fixed("banana", "plate"),
        paper_row="put the banana on the plate (obstacles included)",
    ),
)
