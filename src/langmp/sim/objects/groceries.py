"""Kinds bought at a shop: the chip bag, the can, the bottle and the fruit.

Modelling choices (real reference values; approximation):
- chip bag: 16 x 11 x 4.5 cm, 50 g; a lens-shaped pillow wider than the 8 cm opening, with its
  fin seal standing 12 mm up along the length: the gripper pinches the seal (rigid, 2 mm).
- can: 330 ml, 66 mm x 115 mm, 350 g full (15 g empty), centre of mass at mid height; bottle:
  500 ml PET, 65 mm x 200 mm, 520 g full. Dry friction on the table 0.35 (``CAN_FRICTION``,
  ``BOTTLE_FRICTION``), which also applies against the pads (priority 1).
- the banana is an arc of capsules; fruits are slightly flattened ellipsoids on a small flat
  disc so they rest without rolling.
"""

from __future__ import annotations

import itertools
from typing import Final

import mujoco
import numpy as np

from langmp.sim.objects.parts import Parts, Size

_G = mujoco.mjtGeom


CHIP_BAG_FIN_M: Final = 0.012
"""Height of the chip bag's fin seal above its puffed body: the part a gripper pinches."""


def build_chip_bag(p: Parts, s: Size) -> None:
    """A pillow bag (lens-shaped body) with the fin seal standing up along its length."""
    body_h = s[2] - CHIP_BAG_FIN_M
    p.add(_G.mjGEOM_BOX, (0.45 * s[0], 0.45 * s[1], body_h / 4), (0, 0, body_h / 4))
    p.add(_G.mjGEOM_ELLIPSOID, (s[0] / 2, s[1] / 2, body_h / 2), (0, 0, body_h / 2))
    fin_h = CHIP_BAG_FIN_M + 0.004
    p.add(_G.mjGEOM_BOX, (0.42 * s[0], 0.001, fin_h / 2), (0, 0, s[2] - fin_h / 2), part="fin")


def build_bottle_body(p: Parts, s: Size) -> float:
    """Bottle without cap; returns the height of the neck top."""
    body_h, neck_h = 0.72 * s[2], 0.2 * s[2]
    p.add(_G.mjGEOM_CYLINDER, (s[0] / 2, body_h / 2), (0, 0, body_h / 2))
    p.add(_G.mjGEOM_CYLINDER, (0.21 * s[0], neck_h / 2), (0, 0, body_h + neck_h / 2))
    return body_h + neck_h


def build_bottle(p: Parts, s: Size) -> None:
    top = build_bottle_body(p, s)
    cap_h = s[2] - top
    p.add(_G.mjGEOM_CYLINDER, (0.23 * s[0], cap_h / 2), (0, 0, top + cap_h / 2), (1, 0, 0, 0))


CAN_FRICTION: Final = 0.35
"""Aluminium on a wooden or laminate table top, dry (0.3 to 0.45)."""
BOTTLE_FRICTION: Final = 0.35
"""PET on a wooden or laminate table top, dry (0.3 to 0.4)."""


def _flat_base(p: Parts, radius_m: float) -> None:
    """A small flat disc under a round fruit so it rests without rolling (as a real one does)."""
    p.add(_G.mjGEOM_CYLINDER, (radius_m, 0.002), (0, 0, 0.002))


def build_ellipsoid(p: Parts, s: Size) -> None:
    _flat_base(p, 0.3 * s[0])
    p.add(_G.mjGEOM_ELLIPSOID, (s[0] / 2, s[1] / 2, s[2] / 2), (0, 0, s[2] / 2), round_=True)


def build_apple(p: Parts, s: Size) -> None:
    _flat_base(p, 0.3 * s[0])
    p.add(_G.mjGEOM_ELLIPSOID, (s[0] / 2, s[1] / 2, 0.45 * s[2]), (0, 0, 0.45 * s[2]), round_=True)
    p.add(_G.mjGEOM_CAPSULE, (0.004, 0.04 * s[2]), (0, 0, 0.93 * s[2]), rgba=(0.35, 0.2, 0.1, 1))


def build_pear(p: Parts, s: Size) -> None:
    r = s[0] / 2
    _flat_base(p, 0.6 * r)
    p.add(_G.mjGEOM_ELLIPSOID, (r, r, 0.9 * r), (0, 0, 0.9 * r), round_=True)
    top = 0.65 * r
    p.add(_G.mjGEOM_SPHERE, (top,), (0, 0, s[2] - top), round_=True)


def build_banana(p: Parts, s: Size) -> None:
    radius = s[2] / 2
    n = 4
    angles = np.linspace(-0.6, 0.6, n + 1)
    arc_r = (s[0] / 2 - radius) / np.sin(0.6)
    pts = [
        (arc_r * np.sin(a), arc_r * (np.cos(a) - np.cos(0.6)) - s[1] / 2 + radius) for a in angles
    ]
    for a, b in itertools.pairwise(pts):
        geom = p.add(_G.mjGEOM_CAPSULE, (radius, 0.01))
        geom.fromto = [a[0], a[1], radius, b[0], b[1], radius]
        p.geoms[-1] = (geom, np.pi * radius**2 * float(np.hypot(b[0] - a[0], b[1] - a[1])))
