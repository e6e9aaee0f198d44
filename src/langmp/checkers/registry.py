"""The checker and a default instruction for each built-in scene that has one."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from langmp.checkers.base import TaskChecker
from langmp.checkers.on_target import ObjectOnTargetChecker
from langmp.checkers.wipe import WipeChecker


@dataclass(frozen=True)
class SceneTask:
    scene: str
    instruction: str
    make_checker: Callable[[], TaskChecker]


SCENE_TASKS: dict[str, SceneTask] = {
    "pick-and-place": SceneTask(
        "pick-and-place",
        "put the cube on the plate",
        lambda: ObjectOnTargetChecker("cube", "plate", target_radius_m=0.09),
    ),
    "banana-plate-obstacle": SceneTask(
        "banana-plate-obstacle",
        "put the banana on the plate",
        lambda: ObjectOnTargetChecker(
            "banana",
            "plate",
            target_radius_m=0.09,
            must_stay=("bottle",),
            must_not_touch=("bottle",),
        ),
    ),
    "wipe-plate": SceneTask(
        "wipe-plate",
        "wipe the plate with the sponge",
        lambda: WipeChecker("sponge", "plate", surface_top_m=0.015, surface_radius_m=0.11),
    ),
}


def checker_for_scene(name: str) -> TaskChecker | None:
    """A fresh checker for the built-in scene ``name``, or None if it has none."""
    task = SCENE_TASKS.get(name)
    return task.make_checker() if task is not None else None


def default_task(name: str) -> str | None:
    task = SCENE_TASKS.get(name)
    return task.instruction if task is not None else None
