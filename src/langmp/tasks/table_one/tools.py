"""Table I's tool rows: a held tool used on a surface (a sponge wiping the plate or the table, a
spoon stirring in the mug) and drawing (a marker's star, a circle with the closed gripper).

What the tool did is judged from the run, not from the end state: the wiped path in contact, the
turns the spoon's bowl made inside the mug, the ink on the table. Distractors must stay put.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from langmp.checkers.base import TaskChecker
from langmp.checkers.compose import AllOf
from langmp.checkers.registry import SCENE_TASKS
from langmp.checkers.stir import StirChecker
from langmp.checkers.trace import TraceChecker
from langmp.checkers.undisturbed import Undisturbed
from langmp.checkers.wipe import TABLE, WipeChecker
from langmp.sim.objects import get_kind, stir_spoon_bowl_m
from langmp.sim.scene_spec import SceneSpec, randomize_poses
from langmp.sim.world import GRIPPER_TRACE
from langmp.tasks.table_one.layouts import draw, obj, xy
from langmp.tasks.task import Tag, Task

TABLE_WIPE_PATH_M = 0.2
"""Wiping the table: 20 cm of sponge path in contact (a person's two or three small circles)."""


def _others(scene: SceneSpec, *names: str) -> tuple[str, ...]:
    return tuple(o.name for o in scene.objects if o.name not in names)


def _fixed(*names: str) -> Callable[[SceneSpec], tuple[str, ...]]:
    return lambda scene: names


def _apart(a: str, b: str, min_m: float) -> Callable[[SceneSpec], bool]:
    return lambda s: float(np.linalg.norm(xy(s, a) - xy(s, b))) >= min_m


# -- wipe the plate -------------------------------------------------------------------------------


def _sponge_plate(seed: int) -> SceneSpec:
    return draw(
        "wipe-plate",
        (obj("sponge"), obj("plate"), obj("apple"), obj("can")),
        seed,
        accept=_apart("sponge", "plate", 0.2),
    )


def _wipe_plate(scene: SceneSpec) -> TaskChecker:
    wipe = SCENE_TASKS["wipe-plate"].make_checker()
    return AllOf((wipe, Undisturbed(must_stay=_others(scene, "sponge"))), "wipe the plate")


# -- wipe the table with the sponge ---------------------------------------------------------------


def _sponge_table(seed: int) -> SceneSpec:
    return draw("sponge-table", (obj("sponge"), obj("bottle"), obj("apple")), seed)


def _wipe_table(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (
            WipeChecker(
                "sponge", TABLE, 0.0, np.inf, min_path_m=TABLE_WIPE_PATH_M, contact_tol_m=0.008
            ),
            Undisturbed(must_stay=_others(scene, "sponge")),
        ),
        "wipe the table with the sponge",
    )


# -- stir the mug with the spoon -----------------------------------------------------------------

MUG_WALL_M = 0.005
SPOON_FROM_AXIS_M = 0.022
"""The leaning spoon's lowest point, from the mug's axis away from where it leans: its handle then
rests on the opposite rim (``langmp.sim.objects``, stirring spoon)."""
MUG_MAX_SHIFT_M = 0.03


def _mug_cavity(size_m: tuple[float, float, float]) -> tuple[tuple[float, float], float]:
    """The cavity's centre in the mug's frame and its inner radius (``objects._mug``)."""
    d = min(size_m[0], size_m[1])
    return (-(size_m[0] - d) / 2, 0.0), d / 2 - MUG_WALL_M


def _spoon_in_mug(template: SceneSpec, seed: int, gap: float) -> SceneSpec:
    """The mug and distractors scattered; the spoon left standing in the mug, leaning away from
    the mug's handle by a quarter turn either way (drawn), on the rim."""
    rng = np.random.default_rng(seed)
    spoon = next(o for o in template.objects if o.name == "spoon")
    rest = replace(template, objects=tuple(o for o in template.objects if o.name != "spoon"))
    placed = randomize_poses(rest, int(rng.integers(2**31)), min_gap_m=gap)
    mug = next(o for o in placed.objects if o.name == "mug")
    (cx, cy), _ = _mug_cavity(get_kind("mug").size_m)
    c, s = np.cos(mug.yaw_rad), np.sin(mug.yaw_rad)
    axis = np.array(mug.xy_m) + np.array([c * cx - s * cy, s * cx + c * cy])
    lean = mug.yaw_rad + float(rng.choice((-1.0, 1.0))) * np.pi / 2 + rng.uniform(-0.4, 0.4)
    foot = axis - SPOON_FROM_AXIS_M * np.array([np.cos(lean), np.sin(lean)])
    standing = replace(spoon, xy_m=(float(foot[0]), float(foot[1])), yaw_rad=float(lean))
    return replace(placed, objects=(*placed.objects, standing))


def _mug_spoon(seed: int) -> SceneSpec:
    return draw(
        "mug-spoon",
        (obj("mug"), obj("spoon", "stirring spoon", label="spoon"), obj("apple"), obj("can")),
        seed,
        arrange=_spoon_in_mug,
    )


def _stir(scene: SceneSpec) -> TaskChecker:
    axis_xy, radius = _mug_cavity(get_kind("mug").size_m)
    bowl = stir_spoon_bowl_m()
    return AllOf(
        (
            StirChecker(
                "spoon",
                "mug",
                (float(bowl[0]), float(bowl[1]), float(bowl[2])),
                axis_xy,
                radius,
                get_kind("mug").size_m[2],
            ),
            Undisturbed(must_stay=_others(scene, "spoon"), max_shift_m=MUG_MAX_SHIFT_M),
        ),
        "stir the mug with the spoon",
    )


# -- draw a five-pointed star / a circle with the gripper closed ----------------------------------


def _marker_scene(seed: int) -> SceneSpec:
    return draw("marker", (obj("marker"), obj("cube"), obj("banana")), seed)


def _draw_star(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (
            TraceChecker("marker", "five-pointed star"),
            Undisturbed(must_stay=_others(scene, "marker")),
        ),
        "draw a five-pointed star",
    )


def _clear_table(seed: int) -> SceneSpec:
    return draw("gripper-circle", (obj("apple"), obj("can")), seed)


def _gripper_circle(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (TraceChecker(GRIPPER_TRACE, "circle"), Undisturbed(must_stay=_others(scene))),
        "draw a circle with the gripper closed",
    )


_NOT_THE_PLATE = "every other object (the plate too) stays upright within 3 cm of where it stood"

TASKS: tuple[Task, ...] = (
    Task(
        name="wipe-plate",
        instruction="wipe the plate",
        tags=frozenset({Tag.SEMANTIC}),
        scene_name="wipe-plate",
        scene=_sponge_plate,
        make_checker=_wipe_plate,
        checker_line=(
            "the sponge slides at least 12 cm in contact with the plate (its bottom within 12 mm "
            f"of the plate's top, within 11 cm of its center); {_NOT_THE_PLATE}"
        ),
        objects=_fixed("plate", "sponge"),
        paper_row="wipe the plate",
        approximations=(
            "wiping is judged by the sponge's path in contact over the plate, not by dirt removed "
            "(the simulation has no dirt); the sponge is a rigid box"
        ),
    ),
    Task(
        name="stir-mug",
        instruction="stir the mug with the spoon",
        tags=frozenset({Tag.SEMANTIC}),
        scene_name="mug-spoon",
        scene=_mug_spoon,
        make_checker=_stir,
        checker_line=(
            "the spoon's bowl goes at least one full turn around the mug's axis while inside the "
            "mug (within its inner radius, below the rim); the mug and every other object stay "
            "upright within 3 cm of where they stood"
        ),
        objects=_fixed("mug", "spoon"),
        paper_row="stir the mug with the spoon",
        approximations=(
            "the mug is empty (no liquid to stir; the bowl's turns inside it stand for the stir); "
            "the spoon starts standing in the mug, leaning on its rim, so a top-down gripper can "
            "hold it upright enough to reach below the rim; its handle is a round 8 mm rod"
        ),
    ),
    Task(
        name="draw-star",
        instruction="draw a five-pointed star",
        tags=frozenset({Tag.SPATIAL}),
        scene_name="marker",
        scene=_marker_scene,
        make_checker=_draw_star,
        checker_line=(
            "the marker's ink on the table matches a five-pointed star (mean distance under 8% and "
            "90% of the outline covered, any place, size and rotation), at least 2 cm in radius; "
            "every other object stays upright within 3 cm of where it stood"
        ),
        objects=_fixed("marker"),
        paper_row="draw a five-pointed star",
        approximations=(
            "ink is where the marker's rigid tip touches the table (no pressure, no ink flow)"
        ),
    ),
    Task(
        name="wipe-table-sponge",
        instruction="wipe the table with the sponge",
        tags=frozenset({Tag.SPATIAL}),
        scene_name="sponge-table",
        scene=_sponge_table,
        make_checker=_wipe_table,
        checker_line=(
            "the sponge slides at least 20 cm on the table with its bottom within 8 mm of the top; "
            "every other object stays upright within 3 cm of where it stood"
        ),
        objects=_fixed("sponge"),
        paper_row="wipe the table with the sponge",
        approximations=(
            "wiping is judged by the sponge's path in contact with the table, not by dirt removed; "
            "the sponge is a rigid box"
        ),
    ),
    Task(
        name="draw-circle-gripper",
        instruction="draw a circle with the gripper closed",
        tags=frozenset({Tag.SPATIAL}),
        scene_name="gripper-circle",
        scene=_clear_table,
        make_checker=_gripper_circle,
        checker_line=(
            "the closed finger pads' contacts with the table trace a circle (RMS radial deviation "
            "under 5%, none over 15%, 90% of the way round), at least 2 cm in radius; no object "
            "moves more than 3 cm or falls over"
        ),
        objects=_fixed(),
        paper_row="draw a circle with the gripper closed",
        approximations="ink is where the rigid finger pads touch the table",
    ),
)
