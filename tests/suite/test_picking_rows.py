"""The picking rows' checkers pass the expert's pick of the object the words mean, and fail the
plausible wrong picks: the look-alike, and the right object barely lifted."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest
from experts import across_yaw, episode, height_m, pick, xy

from langmp.checkers.base import ProblemKind
from langmp.sim import SimRobot
from langmp.sim.scene_spec import SceneSpec
from langmp.tasks.suite import get_task

BAG_FIN_Z_M = 0.043
"""The chip bag's fin seal, which the fingers pinch (``langmp.sim.objects``)."""


def _grasp_z(scene: SceneSpec, name: str) -> float:
    kind = next(o.kind for o in scene.objects if o.name == name)
    if kind == "chip bag":
        return BAG_FIN_Z_M
    return max(0.015, min(0.5 * height_m(scene, name), 0.05))


def _pick_named(name_of: str | None = None, lift_to_m: float = 0.22):
    """A motion picking the task's referent (or the object ``name_of`` picks in the scene)."""

    def motion(robot: SimRobot, scene: SceneSpec, task: str) -> None:
        name = name_of or get_task(task).objects(scene)[0]
        pick(robot, xy(robot, name), _grasp_z(scene, name), across_yaw(robot, name), lift_to_m)

    return motion


def _look_alike(task: str, scene: SceneSpec) -> str:
    chosen = get_task(task).objects(scene)[0]
    kind = next(o.kind for o in scene.objects if o.name == chosen)
    fruits = ("banana", "apple", "orange", "pear")
    same = [
        o.name
        for o in scene.objects
        if o.name != chosen and (o.kind == kind or (kind in fruits and o.kind in fruits))
    ]
    return same[0]


TASKS = (
    "pick-left-chip-bag",
    "pick-rightmost-can",
    "pick-middle-fruit",
    "pick-chip-bag-right-of-can",
)


@pytest.mark.parametrize("task", TASKS)
def test_the_expert_pick_passes_and_the_look_alike_or_a_nudge_fails(task: str) -> None:
    seed = 1
    result = episode(task, seed, lambda r, s: _pick_named()(r, s, task))
    assert result.success, result.details

    def wrong(robot: SimRobot, scene: SceneSpec) -> None:
        name = _look_alike(task, scene)
        pick(robot, xy(robot, name), _grasp_z(scene, name), across_yaw(robot, name))

    result = episode(task, seed, wrong)
    assert not result.success
    kinds = {p.kind for p in result.problems}
    assert {ProblemKind.NOT_LIFTED, ProblemKind.WRONG_OBJECT_LIFTED} <= kinds, result.details

    def nudge(robot: SimRobot, scene: SceneSpec) -> None:
        name = get_task(task).objects(scene)[0]
        z = _grasp_z(scene, name)
        pick(robot, xy(robot, name), z, across_yaw(robot, name), lift_to_m=z + 0.02)

    result = episode(task, seed, nudge)
    assert not result.success and ProblemKind.NOT_LIFTED in {p.kind for p in result.problems}
    assert np.isfinite(result.metrics["lift_m"])
