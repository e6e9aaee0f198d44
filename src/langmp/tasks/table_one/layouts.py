"""Drawing a task's scene from a seed, and reading from it what an instruction's words mean.

``draw`` scatters (or arranges) the objects and redraws, from seeds derived from the task's
seed, until the layout makes the instruction unambiguous: "the chip bag on the left" needs the
two chip bags clearly apart from left to right. The referent functions read the drawn
``SceneSpec`` (true start poses; the checker's business, never the policy's). Left is +y, the
robot's left, as in ``langmp.policy.rule_based.grammar``.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Final

import numpy as np

from langmp.errors import InvalidInputError
from langmp.sim.builtin_scenes import ObstacleBetween
from langmp.sim.scene_spec import ObjectSpec, PlacementRegion, SceneSpec, randomize_poses

MIN_GAP_M: Final = 0.04
"""Free table between footprints, so a gripper fits between neighbours."""
DISTINCT_Y_M: Final = 0.08
"""Two objects are clearly left and right of each other when their centers are this far apart
in y (about an object's width): a person would not hesitate which is the left one."""
TRIES: Final = 400

Accept = Callable[[SceneSpec], bool]
Arrange = Callable[[SceneSpec, int, float], SceneSpec]


def obj(name: str, kind: str | None = None, **fields: object) -> ObjectSpec:
    """A scene object; ``kind`` defaults to the name."""
    return ObjectSpec(name=name, kind=kind or name, **fields)  # type: ignore[arg-type]


def scatter(region: PlacementRegion | None = None) -> Arrange:
    """Uniform poses in ``region`` (the reachable, visible table by default)."""
    return lambda scene, seed, gap: randomize_poses(scene, seed, region, min_gap_m=gap)


def between(moved: str, target: str, obstacle: str) -> Arrange:
    """``obstacle`` on the way from ``moved`` to ``target`` (the "obstacles included" rows)."""
    return ObstacleBetween(moved, target, obstacle)


def draw(
    name: str,
    objects: Sequence[ObjectSpec],
    seed: int,
    *,
    arrange: Arrange | None = None,
    accept: Accept | None = None,
    min_gap_m: float = MIN_GAP_M,
) -> SceneSpec:
    """The scene ``name`` for ``seed``: the first arrangement, from seeds derived from ``seed``,
    that ``accept`` takes. The same name and seed always give the same scene."""
    arrange = arrange or scatter()
    template = SceneSpec(tuple(objects), name)
    for attempt in range(TRIES):
        derived = int(np.random.SeedSequence((seed, attempt)).generate_state(1)[0])
        scene = arrange(template, derived, min_gap_m)
        if accept is None or accept(scene):
            return scene
    raise InvalidInputError(
        f"scene {name!r}: no acceptable layout for seed {seed} in {TRIES} draws"
    )


def xy(scene: SceneSpec, name: str) -> np.ndarray:
    return np.asarray(next(o.xy_m for o in scene.objects if o.name == name), dtype=np.float64)


def of_kind(scene: SceneSpec, kinds: Sequence[str]) -> tuple[str, ...]:
    """Names of the objects whose kind is one of ``kinds``, in scene order."""
    return tuple(o.name for o in scene.objects if o.kind in kinds)


def by_y(scene: SceneSpec, names: Sequence[str]) -> tuple[str, ...]:
    """``names`` from the robot's left (+y) to its right."""
    return tuple(sorted(names, key=lambda n: -float(xy(scene, n)[1])))


def distinct_in_y(scene: SceneSpec, names: Sequence[str], gap_m: float = DISTINCT_Y_M) -> bool:
    ys = sorted(float(xy(scene, n)[1]) for n in names)
    return all(b - a >= gap_m for a, b in itertools.pairwise(ys))


def right_of(scene: SceneSpec, names: Sequence[str], anchor: str) -> tuple[str, ...]:
    """Those of ``names`` to the right of ``anchor`` (smaller y), nearest first."""
    origin = xy(scene, anchor)
    right = [n for n in names if xy(scene, n)[1] < origin[1]]
    return tuple(sorted(right, key=lambda n: float(np.linalg.norm(xy(scene, n) - origin))))


def nearest_gap_m(scene: SceneSpec, name: str) -> float:
    """Center distance from ``name`` to its nearest neighbour."""
    here = xy(scene, name)
    return min(
        float(np.linalg.norm(xy(scene, o.name) - here)) for o in scene.objects if o.name != name
    )


def with_yaw(scene: SceneSpec, name: str, yaw_rad: float) -> SceneSpec:
    return replace(
        scene,
        objects=tuple(replace(o, yaw_rad=yaw_rad) if o.name == name else o for o in scene.objects),
    )
