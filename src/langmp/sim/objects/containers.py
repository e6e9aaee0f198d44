"""Kinds that hold or carry what is put in or on them: cup, mug, bowl, plate, pan, toaster and
tissue dispenser. They are assembled from wall parts so their cavity is really open and holds
what falls in.

Modelling choices (real reference values; approximation):
- bowl: 16 cm, 6 cm tall, 300 g (ceramic); a flared wall under a 2 cm upright rim band, 6 mm
  thick, pinched with one finger inside and one outside; it hangs tilted from a one-point pinch.
  Its floor (like the cup's) is a 1 cm disc (``CONTAINER_FLOOR_M``); an object a scene starts
  inside it (the apple in the bowl) stands on that floor.
- cup: 8 cm across, 10 cm tall, 5 mm wall (a large paper or plastic cup), 150 g; fixed to the
  table (approximation: a light cup hit on the rim by a dropped ball would tip or slide).
- pan: 20 cm pan with a 16 cm, 2.4 cm wide handle, 600 g; lifted by the handle, it tilts.
- toaster: slots 4 cm wide for a 2.5 cm slice: 7.5 mm clearance a side, so the slice must be
  turned to within about 9 degrees of the slot to drop in.
- tissue dispenser: fixed and floorless (9 cm tall); the tissue is a rigid 10 x 14 cm sheet that
  stands in its 2 cm slot and leaves it only upwards (a real one is cloth, tugged back by the
  next).
"""

from __future__ import annotations

from typing import Final

import mujoco
import numpy as np

from langmp.sim.objects.parts import Parts, Size

_G = mujoco.mjtGeom


CONTAINER_FLOOR_M: Final = 0.01
"""Thickness of the cup's and the bowl's floor disc."""


def build_cup(p: Parts, s: Size) -> None:
    wall = 0.005
    p.add(_G.mjGEOM_CYLINDER, (s[0] / 2, CONTAINER_FLOOR_M / 2), (0, 0, CONTAINER_FLOOR_M / 2))
    p.ring(s[0] / 2 - wall, wall, 0.0, s[2], n=14)


def build_mug(p: Parts, s: Size) -> None:
    d = min(s[0], s[1])
    wall = 0.005
    cx = -(s[0] - d) / 2
    p.add(_G.mjGEOM_CYLINDER, (d / 2, 0.005), (cx, 0, 0.005))
    p.ring(d / 2 - wall, wall, 0.0, s[2], n=14, center=(cx, 0.0))
    handle_len = s[0] - d
    p.add(
        _G.mjGEOM_BOX,
        (handle_len / 2, 0.006, 0.3 * s[2]),
        (cx + d / 2 + handle_len / 2, 0, 0.5 * s[2]),
        part="handle",
    )


BOWL_RIM_M: Final = 0.02
"""Height of the bowl's upright rim band, which the fingers pinch (one inside, one outside)."""
BOWL_WALL_M: Final = 0.006
BOWL_SEGMENTS: Final = 16
"""Wall segments around the bowl; a grasp centred on one (azimuth 2 pi k / 16) meets a flat face."""


def build_bowl(p: Parts, s: Size) -> None:
    bottom_r = 0.28 * s[0]
    wall = BOWL_WALL_M
    p.add(
        _G.mjGEOM_CYLINDER,
        (bottom_r + 0.01, CONTAINER_FLOOR_M / 2),
        (0, 0, CONTAINER_FLOOR_M / 2),
    )
    flare_h = s[2] - BOWL_RIM_M
    tilt = float(np.arctan2(s[0] / 2 - bottom_r - wall, flare_h))
    length = float(np.hypot(s[0] / 2 - bottom_r - wall, flare_h))
    p.ring(bottom_r, wall, 0.0, length, n=BOWL_SEGMENTS, tilt_rad=tilt)
    p.ring(s[0] / 2 - wall, wall, flare_h, BOWL_RIM_M, n=BOWL_SEGMENTS)


def build_plate(p: Parts, s: Size) -> None:
    p.add(_G.mjGEOM_CYLINDER, (s[0] / 2, s[2] / 2), (0, 0, s[2] / 2))


def build_pan(p: Parts, s: Size) -> None:
    d = s[1]
    cx = -(s[0] - d) / 2
    p.add(_G.mjGEOM_CYLINDER, (d / 2, 0.004), (cx, 0, 0.004))
    p.ring(d / 2 - 0.005, 0.005, 0.0, s[2], n=16, center=(cx, 0.0))
    handle_len = s[0] - d
    p.add(
        _G.mjGEOM_BOX,
        (handle_len / 2, 0.012, 0.008),
        (cx + d / 2 + handle_len / 2, 0, s[2] * 0.8),
        rgba=(0.15, 0.15, 0.15, 1),
        part="handle",
    )


TOASTER_SLOT_WIDTH_M: Final = 0.04
"""Width of the toaster's slot (across the toaster's y): 7.5 mm either side of a 2.5 cm slice."""
TOASTER_SLOT_LENGTH: Final = 0.7
"""Length of the slot along the toaster's x, as a fraction of the toaster's length."""
TOASTER_SLOT_DEPTH: Final = 0.75
"""Depth of the slot, as a fraction of the toaster's height."""


def build_toaster(p: Parts, s: Size) -> None:
    slot_w, slot_l = TOASTER_SLOT_WIDTH_M, TOASTER_SLOT_LENGTH * s[0]
    depth = TOASTER_SLOT_DEPTH * s[2]
    base_h = s[2] - depth
    p.add(_G.mjGEOM_BOX, (s[0] / 2, s[1] / 2, base_h / 2), (0, 0, base_h / 2))
    side_w = (s[1] - slot_w) / 2
    for sign in (-1, 1):
        p.add(
            _G.mjGEOM_BOX,
            (s[0] / 2, side_w / 2, depth / 2),
            (0, sign * (slot_w / 2 + side_w / 2), base_h + depth / 2),
        )
        end_l = (s[0] - slot_l) / 2
        p.add(
            _G.mjGEOM_BOX,
            (end_l / 2, slot_w / 2, depth / 2),
            (sign * (slot_l / 2 + end_l / 2), 0, base_h + depth / 2),
        )


TISSUE_SLOT_M: Final = 0.02
"""Width of the dispenser's slot, which the tissue stands in and can only leave upwards."""


def build_tissue_box(p: Parts, s: Size) -> None:
    """Four walls and a top with a slot along x; no floor (the table is its floor), so a tissue
    standing on the table at its centre is in the slot."""
    wall = 0.008
    for sign in (-1, 1):
        p.add(
            _G.mjGEOM_BOX,
            (s[0] / 2, wall / 2, s[2] / 2),
            (0, sign * (s[1] / 2 - wall / 2), s[2] / 2),
        )
        p.add(
            _G.mjGEOM_BOX,
            (wall / 2, s[1] / 2, s[2] / 2),
            (sign * (s[0] / 2 - wall / 2), 0, s[2] / 2),
        )
        half = (s[1] - TISSUE_SLOT_M) / 4
        p.add(
            _G.mjGEOM_BOX,
            (s[0] / 2, half, wall / 2),
            (0, sign * (TISSUE_SLOT_M / 2 + half), s[2] - wall / 2),
        )
