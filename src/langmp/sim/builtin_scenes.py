"""Built-in scenes: named object sets of the paper's tabletop tasks, randomized from a seed.

``get_scene(name, seed)`` returns a ``SceneSpec`` with every pose drawn from ``seed`` (no
overlaps, reachable, visible); the same name and seed always give the same scene. Most scenes
scatter their objects uniformly; a scene whose task needs an arrangement (an obstacle standing
between the object and its destination) has its own placement, still drawn from the seed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Final

import numpy as np

from langmp.errors import InvalidInputError, UnknownNameError
from langmp.sim.objects import get_kind
from langmp.sim.scene_spec import (
    ObjectSpec,
    PlacementRegion,
    SceneSpec,
    footprint_corners,
    overlapping_pairs,
    randomize_poses,
)

Placement = Callable[[SceneSpec, int, float], SceneSpec]
"""(scene, seed, min_gap_m) -> the scene with every pose drawn from the seed."""


@dataclass(frozen=True)
class BuiltinScene:
    """A scene template: its objects (poses are re-drawn per seed) and what it is for."""

    name: str
    description: str
    objects: tuple[ObjectSpec, ...]
    min_gap_m: float = 0.04
    placement: Placement | None = None
    """How poses are drawn; None scatters them uniformly (``randomize_poses``)."""


def _o(name: str, kind: str | None = None, **kwargs: object) -> ObjectSpec:
    return ObjectSpec(name=name, kind=kind or name, **kwargs)  # type: ignore[arg-type]


def _half_extent_along(size_m: tuple[float, float, float], yaw_rad: float, angle: float) -> float:
    """Half the footprint rectangle's extent along the direction ``angle`` (rad)."""
    relative = angle - yaw_rad
    return abs(size_m[0] / 2 * math.cos(relative)) + abs(size_m[1] / 2 * math.sin(relative))


def _yaw(spec: ObjectSpec, angle: float, rng: np.random.Generator) -> float:
    """A round object's yaw cannot be seen: square its footprint with the segment; else random."""
    if get_kind(spec.kind).round:
        return angle + float(rng.integers(4)) * math.pi / 2
    return float(rng.uniform(-math.pi, math.pi))


@dataclass(frozen=True)
class ObstacleBetween:
    """Places ``obstacle`` on the segment from ``moved`` to ``target``, drawn from the seed.

    The segment runs mostly sideways (within ``max_tilt_rad`` of the y axis, either way), so the
    front camera sees all three side by side rather than one behind another. The obstacle's
    center lies on the segment, up to ``lateral_m`` off it, with a random gap of up to
    ``slack_m`` beyond ``min_gap_m`` on each side; the moved object lies roughly along the
    segment, and round objects (whose yaw cannot be seen) are squared with it. The obstacle's
    y is drawn from ``obstacle_y_m`` (the three span most of the table's width). Any other
    object of the scene is scattered around them. Draws are rejected until nothing overlaps and
    every footprint is inside ``region`` (reachable and in view).
    """

    moved: str
    target: str
    obstacle: str
    max_tilt_rad: float = math.radians(30)
    lateral_m: float = 0.02
    slack_m: float = 0.03
    obstacle_y_m: tuple[float, float] = (-0.12, 0.12)
    region: PlacementRegion = field(default_factory=PlacementRegion)
    tries: int = 5000

    def __call__(self, scene: SceneSpec, seed: int, min_gap_m: float) -> SceneSpec:
        rng = np.random.default_rng(seed)
        specs = {o.name: o for o in scene.objects}
        missing = [n for n in (self.moved, self.target, self.obstacle) if n not in specs]
        if missing:
            raise InvalidInputError(
                f"scene {scene.name!r} has no {missing}; its objects are {sorted(specs)}"
            )
        for _ in range(self.tries):
            side = math.pi / 2 if rng.random() < 0.5 else -math.pi / 2
            angle = side + float(rng.uniform(-self.max_tilt_rad, self.max_tilt_rad))
            direction = np.array([math.cos(angle), math.sin(angle)])
            normal = np.array([-direction[1], direction[0]])
            yaws = {n: _yaw(specs[n], angle, rng) for n in (self.moved, self.target, self.obstacle)}
            # the moved object lies along the segment, so a gripper closing across it (the hand
            # is long across the fingers) does not reach toward the obstacle beside it
            yaws[self.moved] = (
                angle + math.pi * float(rng.integers(2)) + float(rng.uniform(-0.5, 0.5))
            )
            extent = {n: _half_extent_along(specs[n].resolved_size_m, yaws[n], angle) for n in yaws}
            # apart along the segment by the footprints' extents there plus the gap and a bit
            # (turned footprints grow a little more than gap / 2; the overlap test below decides)
            gap = min_gap_m * 1.2
            back = extent[self.moved] + extent[self.obstacle] + gap
            ahead = extent[self.target] + extent[self.obstacle] + gap
            back += float(rng.uniform(0.005, self.slack_m))
            ahead += float(rng.uniform(0.005, self.slack_m))
            on_segment = np.array(
                [rng.uniform(*self.region.x_range_m), rng.uniform(*self.obstacle_y_m)],
                dtype=np.float64,
            )
            obstacle_xy = on_segment + normal * float(rng.uniform(-self.lateral_m, self.lateral_m))
            xy = {
                self.moved: on_segment - direction * back,
                self.target: on_segment + direction * ahead,
                self.obstacle: obstacle_xy,
            }
            placed = [
                replace(specs[n], xy_m=(float(xy[n][0]), float(xy[n][1])), yaw_rad=yaws[n])
                for n in (self.moved, self.target, self.obstacle)
            ]
            if not all(
                self.region.contains(c)
                for o in placed
                for c in footprint_corners(np.array(o.xy_m), o.resolved_size_m, o.yaw_rad)
            ):
                continue
            trio = SceneSpec(tuple(placed), scene.name)
            if overlapping_pairs(trio, margin_m=min_gap_m):
                continue
            chosen = {o.name: o for o in placed}
            if len(chosen) < len(scene.objects):  # the rest scattered around the three
                return randomize_poses(
                    replace(scene, objects=tuple(chosen.get(o.name, o) for o in scene.objects)),
                    int(rng.integers(2**31)),
                    self.region,
                    min_gap_m,
                    keep=tuple(chosen),
                )
            return replace(scene, objects=tuple(chosen[o.name] for o in scene.objects))
        raise InvalidInputError(
            f"could not place {self.obstacle!r} between {self.moved!r} and {self.target!r} in "
            f"{self.tries} tries; use a larger region or a smaller min_gap_m"
        )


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
        placement=ObstacleBetween("banana", "plate", "bottle"),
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
    if template.placement is not None:
        return template.placement(scene, seed, template.min_gap_m)
    return randomize_poses(scene, seed, min_gap_m=template.min_gap_m)
