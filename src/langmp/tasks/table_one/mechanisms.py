"""Table I's mechanism rows: a part of an object that has to be worked loose, not just picked:
the charger's plug pulled out of its socket, the tissue pulled up out of its dispenser's slot,
the bottle cap turned off its thread and lifted.

The socket, the dispenser and the bottle are fixed to the table (a real one is held by the wall
or the other hand); each scene adds distractors that must stay where they stood. The checkers
read the mechanism's joint (plug slide, cap hinge and slide) or the tissue's height from the
simulator's ground truth. What the simulation simplifies (a plug on a slide held by friction, a
rigid tissue in a slot, a thread that is a lock released after a full turn) and why is each
task's ``approximations``.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Final

from langmp.checkers.base import TaskChecker
from langmp.checkers.compose import AllOf
from langmp.checkers.lifted import LiftedChecker
from langmp.checkers.mechanism import JointReached
from langmp.checkers.undisturbed import Undisturbed
from langmp.sim.objects import (
    CAP_HINGE_SUFFIX,
    CAP_SLIDE_SUFFIX,
    CAP_UNSCREW_RAD,
    PLUG_DEPTH_M,
    PLUG_HOLD_N,
    PLUG_SLIDE_SUFFIX,
    get_kind,
)
from langmp.sim.scene_spec import SceneSpec, randomize_poses
from langmp.tasks.table_one.layouts import draw, obj
from langmp.tasks.task import Tag, Task

CHARGER: Final = "charger"
DISPENSER: Final = "tissue dispenser"
TISSUE: Final = "tissue"
BOTTLE: Final = "bottle"
TISSUE_CLEAR_M: Final = 0.01
"""How far the tissue's bottom edge must be above the dispenser's top to be out of the slot."""
TISSUE_OUT_M: Final = get_kind(DISPENSER).size_m[2] + TISSUE_CLEAR_M
"""The tissue stands on the table inside the dispenser: lifted by its height plus the
clearance, it is out."""
CAP_OFF_M: Final = 0.02
"""How far above its seat a turned cap must be held to be off the bottle (a cap is 16 mm tall,
its thread engages about 1 cm)."""


def _others(scene: SceneSpec, *names: str) -> tuple[str, ...]:
    return tuple(o.name for o in scene.objects if o.name not in names)


# -- unplug the charger --------------------------------------------------------------------------


def _charger_scene(seed: int) -> SceneSpec:
    return draw(
        "charger-socket", (obj(CHARGER), obj("can"), obj("cube", "box")), seed, min_gap_m=0.06
    )


def _unplugged(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (
            JointReached(
                CHARGER, f"{CHARGER}{PLUG_SLIDE_SUFFIX}", PLUG_DEPTH_M, "pulled out of its socket"
            ),
            Undisturbed(must_stay=_others(scene, CHARGER)),
        ),
        "unplug the charger",
    )


# -- take out the tissue from the dispenser ------------------------------------------------------


def _in_the_slot(template: SceneSpec, seed: int, gap_m: float) -> SceneSpec:
    """Everything but the tissue scattered; the tissue standing in the dispenser's slot."""
    without = replace(template, objects=tuple(o for o in template.objects if o.name != TISSUE))
    placed = {o.name: o for o in randomize_poses(without, seed, min_gap_m=gap_m).objects}
    box = placed[DISPENSER]
    placed[TISSUE] = replace(
        next(o for o in template.objects if o.name == TISSUE), xy_m=box.xy_m, yaw_rad=box.yaw_rad
    )
    return replace(template, objects=tuple(placed[o.name] for o in template.objects))


def _tissue_scene(seed: int) -> SceneSpec:
    return draw(
        "tissue-dispenser",
        (obj(DISPENSER), obj(TISSUE), obj("cup"), obj("apple")),
        seed,
        arrange=_in_the_slot,
        min_gap_m=0.06,
    )


def _taken_out(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (
            LiftedChecker(TISSUE, min_lift_m=TISSUE_OUT_M),
            Undisturbed(must_stay=_others(scene, TISSUE, DISPENSER)),
        ),
        "take out the tissue from the dispenser",
    )


# -- open the bottle cap -------------------------------------------------------------------------


def _bottle_scene(seed: int) -> SceneSpec:
    return draw(
        "capped-bottle",
        (obj(BOTTLE, "capped bottle"), obj("can"), obj("apple")),
        seed,
        min_gap_m=0.06,
    )


def _cap_off(scene: SceneSpec) -> TaskChecker:
    return AllOf(
        (
            JointReached(
                BOTTLE,
                f"{BOTTLE}{CAP_HINGE_SUFFIX}",
                CAP_UNSCREW_RAD,
                "unscrewed (its cap turned a full turn)",
                "rad",
            ),
            JointReached(
                BOTTLE, f"{BOTTLE}{CAP_SLIDE_SUFFIX}", CAP_OFF_M, "uncapped (its cap held off)"
            ),
            Undisturbed(must_stay=_others(scene, BOTTLE)),
        ),
        "open the bottle cap",
    )


_SEMANTIC = frozenset({Tag.SEMANTIC})

TASKS: tuple[Task, ...] = (
    Task(
        "unplug-charger",
        "unplug the charger",
        _SEMANTIC,
        "charger-socket",
        _charger_scene,
        _unplugged,
        f"the charger's plug ends at least {PLUG_DEPTH_M * 100:.1f} cm up its slide, out of the "
        "socket (held, or let go: it stays where it is left); the can and the cube stay upright "
        "within 3 cm",
        lambda s: (CHARGER,),
        paper_row="unplug the charger",
        approximations=(
            "The socket is fixed to the table and the plug comes out upwards on a vertical "
            f"slide, held by {PLUG_HOLD_N:.0f} N of dry friction along the whole slide (a real "
            "plug's pins grip only while in, and a pulled plug comes free): a plug pulled "
            f"{PLUG_DEPTH_M * 100:.1f} cm up counts as unplugged. Its weight is compensated, so "
            "it stays where it is let go instead of being laid down beside the socket, which a "
            "slide with no free end cannot do (MuJoCo's soft dry friction alone lets it creep "
            "back down)."
        ),
    ),
    Task(
        "take-out-tissue",
        "take out the tissue from the dispenser",
        _SEMANTIC,
        "tissue-dispenser",
        _tissue_scene,
        _taken_out,
        f"the tissue is held at least {TISSUE_OUT_M * 100:.0f} cm above where it stood, its "
        f"bottom edge {TISSUE_CLEAR_M * 100:.0f} cm over the dispenser's top, out of the slot; "
        "the cup and the apple stay upright within 3 cm",
        lambda s: (TISSUE, DISPENSER),
        paper_row="take out the tissue from the dispenser",
        approximations=(
            "The tissue is one rigid sheet standing in the dispenser's 2 cm slot (the dispenser "
            "is fixed and has no floor; the table is its floor), held only by its weight and "
            "the slot's edges: it leaves only upwards, by the dispenser's height. A real tissue "
            "is cloth, folded into the next one, which tugs back as it is pulled."
        ),
    ),
    Task(
        "open-bottle-cap",
        "open the bottle cap",
        _SEMANTIC,
        "capped-bottle",
        _bottle_scene,
        _cap_off,
        f"the bottle's cap has turned at least {CAP_UNSCREW_RAD:.2f} rad (a full turn) "
        f"counter-clockwise and is held at least {CAP_OFF_M * 100:.0f} cm above its seat at the "
        "end; the can and the apple stay upright within 3 cm",
        lambda s: (BOTTLE,),
        paper_row="open the bottle cap",
        approximations=(
            "The bottle is fixed to the table (the other hand holds a real one). The thread is "
            "a lock on the cap's rise that lets go once the cap has turned a full turn "
            "counter-clockwise (it cannot be turned tighter than closed), without the 3 mm rise "
            "per turn of a real thread: coupling rise to turn in the simulator made the lock "
            "as soft as the cap's tiny inertia, and a pull lifted the cap unturned. A cap let "
            "go falls back onto the neck (it turns and rises on the bottle's axis only), so "
            "the cap must be held off at the end."
        ),
    ),
)
