"""Kinds for hanging clothes: the shirt on its clothes hanger and the clothes rail.

Modelling choices (real reference values; approximation):
- shirt: 150 g, a rigid 1 cm slab (no cloth: it neither folds nor drapes) 22 x 24 cm, on a
  rigid clothes hanger whose hook (a 4 mm band, 3.2 cm across, open below, as a wire hook is)
  stands on its collar edge with a 2 cm block on the crown for the fingers to pinch from above;
  lowered over a bar and let go, it swings down and hangs from the hook.
- hanger: a fixed clothes rail, two posts 35 cm tall and a 1.6 cm bar 30 cm long between them
  (a real rail's bar is 1.6 to 2.5 cm), tall enough that the hung shirt clears the table.
"""

from __future__ import annotations

import itertools
from typing import Final

import mujoco
import numpy as np

from langmp.sim.objects.parts import Parts, Size

_G = mujoco.mjtGeom


SHIRT_THICKNESS_M: Final = 0.01
SHIRT_HOOK_RADIUS_M: Final = 0.016
"""Radius of the shirt's hanger hook (to the middle of its 4 mm band): 1 cm clearance over a
1.6 cm bar."""
SHIRT_HOOK_PLATE_M: Final = 0.004
"""Thickness of the hook's band and of its stem."""
SHIRT_KNOB_M: Final = 0.02
"""Height of the block on the hook's crown (1.6 cm across the shirt's y) that the fingers pinch,
from above, with their tips still above the bar inside the hook."""
SHIRT_HOOK_ARC_RAD: Final = (np.pi, -np.pi / 3)
"""The hook's arc in the shirt's x-z plane, from the stem's top over the top to below its
center on the far (+x) side: open below, so it is lowered over a bar and stays on it when the
shirt swings down."""


def shirt_stem_x_m(s: Size) -> float:
    """Where along the shirt's x the hook's stem stands (the collar, the +x edge of the body)."""
    return s[0] / 2 - 2 * SHIRT_HOOK_RADIUS_M - SHIRT_HOOK_PLATE_M


def build_shirt(p: Parts, s: Size) -> None:
    """A rigid shirt on a clothes hanger: the body lies flat, the hook stands on its collar."""
    t = SHIRT_THICKNESS_M / 2
    stem_x = shirt_stem_x_m(s)
    body_l = stem_x + s[0] / 2
    p.add(_G.mjGEOM_BOX, (body_l / 2, 0.3 * s[1], t), (stem_x - body_l / 2, 0, t))
    p.add(
        _G.mjGEOM_BOX, (0.25 * body_l, s[1] / 2, t), (stem_x - 0.25 * body_l, 0, t), part="sleeves"
    )
    r, half_band = SHIRT_HOOK_RADIUS_M, SHIRT_HOOK_PLATE_M / 2
    center = (stem_x + r, s[2] - SHIRT_KNOB_M - r - half_band)
    stem_h = center[1] - 2 * t
    p.add(
        _G.mjGEOM_BOX, (half_band, 0.01, stem_h / 2), (stem_x, 0, 2 * t + stem_h / 2), part="stem"
    )
    angles = np.linspace(*SHIRT_HOOK_ARC_RAD, 7)
    for a, b in itertools.pairwise(angles):
        mid = (a + b) / 2
        half_len = r * abs(b - a) / 2 + half_band
        pos = (center[0] + r * np.cos(mid), 0.0, center[1] + r * np.sin(mid))
        turn = -(mid + np.pi / 2)  # the band's length along the tangent, about the shirt's y
        quat = (float(np.cos(turn / 2)), 0.0, float(np.sin(turn / 2)), 0.0)
        p.add(_G.mjGEOM_BOX, (half_len, 0.01, half_band), pos, quat)
    knob = (0.01, 0.008, SHIRT_KNOB_M / 2)
    p.add(_G.mjGEOM_BOX, knob, (center[0], 0, s[2] - SHIRT_KNOB_M / 2), part="knob")


def build_clothes_rail(p: Parts, s: Size) -> None:
    """Two posts on a base plate and the bar between them, along the rail's y."""
    bar_r = 0.008
    p.add(_G.mjGEOM_BOX, (s[0] / 2, s[1] / 2, 0.005), (0, 0, 0.005))
    for sign in (-1, 1):
        p.add(_G.mjGEOM_CYLINDER, (0.01, s[2] / 2), (0, sign * (s[1] / 2 - 0.01), s[2] / 2))
    p.add(
        _G.mjGEOM_CAPSULE,
        (bar_r, s[1] / 2 - 0.01),
        (0, 0, s[2] - bar_r),
        (0.7071, 0.7071, 0, 0),
        part="bar",
    )
