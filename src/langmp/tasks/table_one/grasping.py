"""Table I's grasping rows: objects whose grasp or placement needs the right part or the right
turn. The bread goes into the toaster's slot only turned along it; the bowl is lifted by its rim
(it is wider than the gripper opens); the shirt hangs by its hook from the rail's bar.
"""

from __future__ import annotations

from collections.abc import Callable

from langmp.checkers.base import TaskChecker
from langmp.checkers.compose import AllOf
from langmp.checkers.inserted import HangingChecker, InSlotChecker
from langmp.checkers.lifted import LiftedChecker
from langmp.checkers.undisturbed import Undisturbed
from langmp.sim.objects import TOASTER_SLOT_LENGTH, TOASTER_SLOT_WIDTH_M
from langmp.sim.scene_spec import SceneSpec
from langmp.tasks.table_one.layouts import draw, obj
from langmp.tasks.task import Tag, Task


def _others(scene: SceneSpec, *names: str) -> tuple[str, ...]:
    return tuple(o.name for o in scene.objects if o.name not in names)


def _fixed(*names: str) -> Callable[[SceneSpec], tuple[str, ...]]:
    return lambda scene: names


def _size(scene: SceneSpec, name: str) -> tuple[float, float, float]:
    return next(o.resolved_size_m for o in scene.objects if o.name == name)


# -- insert the bread into the toaster ------------------------------------------------------------


def _toaster_bread(seed: int) -> SceneSpec:
    return draw("toaster-bread", (obj("toaster"), obj("bread"), obj("apple")), seed)


def _in_toaster(scene: SceneSpec) -> TaskChecker:
    length, _, height = _size(scene, "toaster")
    bread_l, bread_w, bread_h = _size(scene, "bread")
    slot_half = (
        (TOASTER_SLOT_LENGTH * length - bread_l) / 2 + 0.01,
        (TOASTER_SLOT_WIDTH_M - bread_w) / 2 + 0.005,
    )
    return AllOf(
        (
            InSlotChecker("bread", "toaster", slot_half, height, bread_h / 2),
            Undisturbed(must_stay=_others(scene, "bread")),
        ),
        "insert the bread into the toaster",
    )


# -- pick up the bowl -----------------------------------------------------------------------------


def _bowl_among_others(seed: int) -> SceneSpec:
    return draw("bowl-can-apple", (obj("bowl"), obj("can"), obj("apple")), seed)


def _bowl_lifted(scene: SceneSpec) -> TaskChecker:
    others = _others(scene, "bowl")
    return AllOf(
        (LiftedChecker("bowl", others=others), Undisturbed(must_stay=others)),
        "pick up the bowl",
    )


# -- hang the shirt -------------------------------------------------------------------------------


def _shirt_and_rail(seed: int) -> SceneSpec:
    return draw("shirt-hanger", (obj("shirt"), obj("hanger")), seed)


def _hung(scene: SceneSpec) -> TaskChecker:
    return HangingChecker("shirt", "hanger")


TASKS: tuple[Task, ...] = (
    Task(
        name="insert-bread-into-toaster",
        instruction="insert the bread into the toaster",
        tags=frozenset(),
        scene_name="toaster-bread",
        scene=_toaster_bread,
        make_checker=_in_toaster,
        checker_line=(
            "the bread ends released in the toaster's slot (its center inside the slot's "
            "footprint, its bottom at least half its height below the toaster's top); the "
            "toaster and the apple stay upright within 3 cm of where they stood"
        ),
        objects=_fixed("bread", "toaster"),
        paper_row="insert the bread into the toaster",
        approximations=(
            "the toaster is a fixed-shape box with one slot 4 cm wide and no lever; the slice "
            "is a rigid 9 x 2.5 x 8 cm box standing on its edge"
        ),
    ),
    Task(
        name="pick-up-bowl",
        instruction="pick up the bowl",
        tags=frozenset(),
        scene_name="bowl-can-apple",
        scene=_bowl_among_others,
        make_checker=_bowl_lifted,
        checker_line=(
            "the bowl is held at least 5 cm above where it rested; the can and the apple are "
            "not lifted and stay upright within 3 cm of where they stood"
        ),
        objects=_fixed("bowl"),
        paper_row="pick up the bowl",
        approximations=(
            "the bowl is rigid wall segments with a 2 cm upright rim band, pinched one finger "
            "inside and one outside (16 cm across: it does not fit the 8 cm opening)"
        ),
    ),
    Task(
        name="hang-shirt",
        instruction="hang the shirt",
        tags=frozenset({Tag.SEMANTIC}),
        scene_name="shirt-hanger",
        scene=_shirt_and_rail,
        make_checker=_hung,
        checker_line=(
            "the shirt, released, hangs from the hanger: it touches the hanger and neither the "
            "table, another object nor the gripper"
        ),
        objects=_fixed("shirt", "hanger"),
        paper_row="hang the shirt",
        approximations=(
            "no cloth: the shirt is a rigid slab on a rigid clothes hanger whose hook (open "
            "below, with a block on its crown to pinch) is lowered over the rail's bar; it "
            "then swings down and hangs from the hook"
        ),
    ),
)
"""Table I rows of this group (see ``langmp.tasks.table_one``)."""
