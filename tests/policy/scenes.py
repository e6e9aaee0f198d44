"""Scenes built by hand as perception would report them (no simulator needed)."""

from __future__ import annotations

import numpy as np

from langmp.perception.scene import SceneObject, SceneState
from langmp.robot import EndEffectorState

HOME = (0.307, 0.0, 0.487, 0.0, 0.0)


def obj(
    name: str,
    xy: tuple[float, float],
    size: tuple[float, float, float],
    yaw: float | None = 0.0,
    label: str | None = None,
) -> SceneObject:
    return SceneObject(
        name=name,
        label=label or name.rsplit(" ", 1)[0] if name[-1].isdigit() else (label or name),
        position_m=np.array([xy[0], xy[1], size[2] / 2]),
        top_height_m=size[2],
        extent_m=np.array(size),
        yaw_rad=yaw,
        n_pixels=400,
    )


def scene(
    *objects: SceneObject, pose: tuple[float, ...] = HOME, held: str | None = None
) -> SceneState:
    ee = EndEffectorState(np.array(pose, dtype=float), np.zeros(5), 0.08 * (1 - pose[4]), pose[4])
    return SceneState(objects=tuple(objects), end_effector=ee, held_object=held)


def banana_scene() -> SceneState:
    return scene(
        obj("banana", (0.55, 0.20), (0.17, 0.05, 0.035), 0.3),
        obj("bottle", (0.55, 0.0), (0.065, 0.065, 0.20), None),
        obj("plate", (0.55, -0.20), (0.22, 0.22, 0.015), None),
    )


def fruit_scene() -> SceneState:
    return scene(
        obj("apple", (0.45, 0.25), (0.075, 0.075, 0.075), None),
        obj("banana", (0.50, 0.05), (0.17, 0.05, 0.035), 0.1),
        obj("pear", (0.62, -0.08), (0.07, 0.07, 0.1), None),
        obj("orange", (0.40, -0.25), (0.07, 0.07, 0.07), None),
        obj("plate", (0.70, 0.20), (0.22, 0.22, 0.015), None),
        obj("can 1", (0.45, -0.05), (0.066, 0.066, 0.12), None, label="can"),
        obj("can 2", (0.35, -0.12), (0.066, 0.066, 0.12), None, label="can"),
    )
