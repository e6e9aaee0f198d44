"""The builder's toolkit every object kind is made with: ``Parts`` collects one object's geoms
(so its mass is spread by volume), and the kinds that are a single primitive (box, cylinder,
sphere).

A builder adds geoms to a body whose origin is the centre of the object's footprint on the table,
z up, scaled to the kind's size (length along x, width along y, height) in metres.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Final

import mujoco
import numpy as np

Size = tuple[float, float, float]
RGBA = tuple[float, float, float, float]

OBJECT_CONTYPE: Final = 1
OBJECT_CONAFFINITY: Final = 3
"""Objects collide with each other, the table (1) and the robot (2)."""

_G = mujoco.mjtGeom


@dataclass
class Parts:
    """Collects the geoms of one object so the object's mass can be spread by volume."""

    body: mujoco.MjsBody
    name: str
    rgba: RGBA
    geoms: list[tuple[mujoco.MjsGeom, float]]
    spec: mujoco.MjSpec | None = None
    """The model being built, for kinds that add constraints (the bottle cap's thread)."""

    def add(
        self,
        kind: int,
        size: tuple[float, ...],
        pos: tuple[float, float, float] = (0.0, 0.0, 0.0),
        quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
        rgba: RGBA | None = None,
        part: str | None = None,
        round_: bool = False,
    ) -> mujoco.MjsGeom:
        geom = self.body.add_geom(
            type=kind,
            size=[*size, *([0.0] * (3 - len(size)))],
            pos=list(pos),
            quat=list(quat),
            rgba=list(rgba or self.rgba),
            contype=OBJECT_CONTYPE,
            conaffinity=OBJECT_CONAFFINITY,
        )
        if part is not None:
            geom.name = f"{self.name}/{part}"
        if round_:
            geom.condim = 6
            geom.friction = [1.0, 0.005, 0.001]
        self.geoms.append((geom, _volume(kind, size)))
        return geom

    def ring(
        self,
        radius_m: float,
        thickness_m: float,
        z0_m: float,
        height_m: float,
        n: int = 14,
        tilt_rad: float = 0.0,
        center: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        """A wall of ``n`` boxes around a circle; ``tilt_rad`` leans them outward (bowls)."""
        seg_half = radius_m * np.tan(np.pi / n) + thickness_m / 2
        for k in range(n):
            phi = 2 * np.pi * k / n
            r_mid = radius_m + thickness_m / 2 + np.sin(tilt_rad) * height_m / 2
            pos = (
                center[0] + r_mid * np.cos(phi),
                center[1] + r_mid * np.sin(phi),
                z0_m + np.cos(tilt_rad) * height_m / 2,
            )
            qz = np.array([np.cos(phi / 2), 0.0, 0.0, np.sin(phi / 2)])
            qt = np.array([np.cos(tilt_rad / 2), 0.0, np.sin(tilt_rad / 2), 0.0])
            quat = np.empty(4)
            mujoco.mju_mulQuat(quat, qz, qt)
            self.add(
                _G.mjGEOM_BOX,
                (thickness_m / 2, seg_half, height_m / 2),
                pos,
                tuple(quat),  # type: ignore[arg-type]
            )

    def distribute_mass(self, mass_kg: float) -> None:
        total = sum(v for _, v in self.geoms) or 1.0
        for geom, volume in self.geoms:
            geom.mass = mass_kg * volume / total


def _volume(kind: int, size: tuple[float, ...]) -> float:
    if kind == _G.mjGEOM_BOX:
        return 8 * size[0] * size[1] * size[2]
    if kind == _G.mjGEOM_SPHERE:
        return 4 / 3 * np.pi * size[0] ** 3
    if kind == _G.mjGEOM_CYLINDER:
        return 2 * np.pi * size[0] ** 2 * size[1]
    if kind == _G.mjGEOM_CAPSULE:
        return np.pi * size[0] ** 2 * 2 * size[1] + 4 / 3 * np.pi * size[0] ** 3
    if kind == _G.mjGEOM_ELLIPSOID:
        return 4 / 3 * np.pi * size[0] * size[1] * size[2]
    return 1e-6


Builder = Callable[[Parts, Size], None]


def build_box(p: Parts, s: Size) -> None:
    p.add(_G.mjGEOM_BOX, (s[0] / 2, s[1] / 2, s[2] / 2), (0, 0, s[2] / 2))


def build_cylinder(p: Parts, s: Size) -> None:
    p.add(_G.mjGEOM_CYLINDER, (s[0] / 2, s[2] / 2), (0, 0, s[2] / 2))


def build_sphere(p: Parts, s: Size) -> None:
    p.add(_G.mjGEOM_SPHERE, (s[0] / 2,), (0, 0, s[0] / 2), round_=True)
