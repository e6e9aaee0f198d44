"""Built-in scenes: named object sets of the paper's tabletop tasks, randomized from a seed.

``get_scene(name, seed)`` returns a ``SceneSpec`` with every pose drawn from ``seed`` (no
overlaps, reachable, visible); the same name and seed always give the same scene.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

from langmp.errors import UnknownNameError
from langmp.sim.scene_spec import ObjectSpec, SceneSpec, randomize_poses


@dataclass(frozen=True)
class BuiltinScene:
    """A scene template: its objects (poses are re-drawn per seed) and what it is for."""

    name: str
    description: str
    objects: tuple[ObjectSpec, ...]
    min_gap_m: float = 0.04


def _o(name: str, kind: str | None = None, **kwargs: object) -> ObjectSpec:
    return ObjectSpec(name=name, kind=kind or name, **kwargs)  # type: ignore[arg-type]


_SCENES: Final = (
    BuiltinScene(
        "pick-and-place",
        "a red cube to pick and place on the plate",
        (_o("cube", "box"), _o("plate")),
    ),
    BuiltinScene(
        "banana-plate-obstacle",
        "a banana, a plate, and a bottle standing between them as an obstacle",
        (_o("banana"), _o("plate"), _o("bottle")),
    ),
    BuiltinScene("wipe-plate", "a sponge next to a plate", (_o("sponge"), _o("plate"))),
    BuiltinScene(
        "chip-bags-cans",
        "two chip bags and two cans (pick the chip bag on the left, the rightmost can)",
        (
            _o("chip bag 1", "chip bag"),
            _o("chip bag 2", "chip bag", rgba=(0.2, 0.6, 0.9, 1.0)),
            _o("can 1", "can"),
            _o("can 2", "can", rgba=(0.1, 0.5, 0.2, 1.0)),
        ),
    ),
    BuiltinScene(
        "fruits",
        "banana, pear, apple and orange (pick the fruit in the middle, banana near pear)",
        (_o("banana"), _o("pear"), _o("apple"), _o("orange")),
    ),
    BuiltinScene("apple-bowl", "an apple and a bowl", (_o("apple"), _o("bowl"))),
    BuiltinScene("ball-cup", "a ball and a cup to drop it into", (_o("ball"), _o("cup"))),
    BuiltinScene(
        "bottles-orange",
        "two bottles and an orange (knock over the left bottle, push a bottle to the orange)",
        (_o("bottle 1", "bottle"), _o("bottle 2", "bottle"), _o("orange")),
    ),
    BuiltinScene("can-push", "a single can to push or move", (_o("can"),)),
    BuiltinScene("mug-spoon", "a mug and a spoon (stir)", (_o("mug"), _o("spoon"))),
    BuiltinScene("pan", "a pan with a handle", (_o("pan"),)),
    BuiltinScene("toaster-bread", "a toaster and a slice of bread", (_o("toaster"), _o("bread"))),
    BuiltinScene("shirt-hanger", "a rigid shirt and a hanger stand", (_o("shirt"), _o("hanger"))),
    BuiltinScene("charger", "a charger plugged into a socket", (_o("charger"),)),
    BuiltinScene("tissue", "a tissue in its dispenser", (_o("tissue dispenser"), _o("tissue"))),
    BuiltinScene("bottle-cap", "a bottle whose cap turns", (_o("bottle", "capped bottle"),)),
    BuiltinScene("marker", "a marker standing on its tip, for drawing", (_o("marker"),)),
    BuiltinScene("sponge-table", "a sponge to wipe the table with", (_o("sponge"),)),
)
_BY_NAME: Final = {s.name: s for s in _SCENES}


def builtin_scenes() -> tuple[BuiltinScene, ...]:
    """Every built-in scene, in a stable order."""
    return _SCENES


def get_scene(name: str, seed: int = 0) -> SceneSpec:
    """The built-in scene ``name`` with poses drawn from ``seed``."""
    try:
        template = _BY_NAME[name]
    except KeyError:
        raise UnknownNameError(
            f"unknown scene {name!r}; built-in scenes: {', '.join(_BY_NAME)}"
        ) from None
    scene = SceneSpec(objects=template.objects, name=name)
    return randomize_poses(scene, seed, min_gap_m=template.min_gap_m)
