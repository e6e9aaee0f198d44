"""Kinds a task uses as a tool: the spoon, the stirring spoon and the marker.

Modelling choices (real reference values; approximation):
- marker: 13 cm, 18 mm, 20 g, standing on its 8 mm felt tip (friction 0.3) under a collar 4 mm
  up, so the tip stays the lowest point when the held marker leans; 6 to 11 cm up, under its
  top, the barrel has a flat-sided grip section (19 mm across, like the faceted barrels many
  markers have), so the pads hold faces at several contact points (a round barrel meets each
  pad at one) and the tip's drag turns it less in the pinch. Contacts of its tip with the table
  are recorded as ink by the world (``SimRobot.ground_truth_traces``), and so is a finger pad
  that comes within 1.5 mm of the table (the safety envelope's TCP floor leaves the closed pads
  about 1 mm up; ``PAD_INK_TOLERANCE_M``), compared with shapes by ``langmp.checkers.shapes``.
- stirring spoon: a 19 cm long-handled (iced-tea) spoon, 30 g, 2.5 cm bowl, its handle an
  8 mm capsule (a real one is a 3 x 10 mm strip); it is built leaning 34 degrees in the mug, as
  a spoon is left standing in a cup, its bowl on the mug's floor and its handle on the rim, so a
  top-down gripper can pinch the handle 5 cm above the rim and stir with the bowl in the mug (a
  spoon lying flat can only be held flat, and a flat spoon's bowl cannot go below a mug's rim).
  Scenes stand it in the mug (``langmp.tasks.table_one.tools``); on its own it would fall over.
"""

from __future__ import annotations

from typing import Final

import mujoco
import numpy as np

from langmp.sim.objects.parts import Parts, Size

TIP_SUFFIX: Final = "/tip"
"""Geoms whose name ends with this leave a trace where they touch the table."""

_G = mujoco.mjtGeom


def build_spoon(p: Parts, s: Size) -> None:
    handle = 0.65 * s[0]
    r = s[2] / 2
    p.add(
        _G.mjGEOM_CAPSULE,
        (r, handle / 2),
        (-s[0] / 2 + handle / 2 + r, 0, r),
        (0.7071, 0, 0.7071, 0),
    )
    bowl = s[0] - handle
    p.add(_G.mjGEOM_ELLIPSOID, (bowl / 2, s[1] / 2, r), (s[0] / 2 - bowl / 2, 0, r))


STIR_SPOON_LEAN_RAD: Final = float(np.radians(34.0))
"""How far from vertical the stirring spoon leans in the mug: its bowl on the floor by one wall,
its handle on the opposite rim (the library mug's cavity is 7 cm wide and 8 cm deep)."""
STIR_SPOON_FLOOR_M: Final = 0.012
"""The stirring spoon's lowest point: on the mug's 1 cm floor, not on the table."""
STIR_SPOON_BOWL_M: Final = 0.019
"""Distance along the spoon from its lowest point to its bowl's centre."""


def stir_spoon_axis() -> np.ndarray:
    """The stirring spoon's long axis in its own frame, bowl to handle."""
    return np.array([np.sin(STIR_SPOON_LEAN_RAD), 0.0, np.cos(STIR_SPOON_LEAN_RAD)])


def stir_spoon_bowl_m() -> np.ndarray:
    """The bowl's centre in the stirring spoon's frame (what a stir moves around the mug)."""
    return np.array([0.0, 0.0, STIR_SPOON_FLOOR_M]) + STIR_SPOON_BOWL_M * stir_spoon_axis()


def build_stirring_spoon(p: Parts, s: Size) -> None:
    length = s[2] / np.cos(STIR_SPOON_LEAN_RAD)
    axis = stir_spoon_axis()
    low = np.array([0.0, 0.0, STIR_SPOON_FLOOR_M])
    lean = (np.cos(STIR_SPOON_LEAN_RAD / 2), 0.0, np.sin(STIR_SPOON_LEAN_RAD / 2), 0.0)
    bowl = stir_spoon_bowl_m()
    p.add(_G.mjGEOM_ELLIPSOID, (0.005, s[1] / 2, 0.02), tuple(bowl), lean, part="bowl")
    handle = low + (0.04 + (length - 0.04) / 2) * axis
    p.add(_G.mjGEOM_CAPSULE, (0.004, (length - 0.04) / 2), tuple(handle), lean, part="handle")


MARKER_TIP_FRICTION: Final = 0.3
"""A felt tip on a table or paper slides easily (about 0.2 to 0.4)."""


MARKER_GRIP_M: Final = (0.06, 0.11)
"""Height span of the marker's flat-sided grip section, where a pinch with the marker's top just
under the palm holds it (a lower pinch lets the descending palm press it into the table)."""


def build_marker(p: Parts, s: Size) -> None:
    r = s[0] / 2
    tip = p.add(_G.mjGEOM_SPHERE, (0.004,), (0, 0, 0.004), rgba=(0.05, 0.05, 0.05, 1), part="tip")
    tip.name = f"{p.name}{TIP_SUFFIX}"
    tip.friction = [MARKER_TIP_FRICTION, *tip.friction[1:]]
    tip.priority = 1
    p.add(_G.mjGEOM_CYLINDER, (r, (s[2] - 0.008) / 2), (0, 0, 0.008 + (s[2] - 0.008) / 2))
    p.add(_G.mjGEOM_CYLINDER, (0.6 * r, 0.002), (0, 0, 0.006))
    low, high = MARKER_GRIP_M
    flat = r + 0.0005
    p.add(_G.mjGEOM_BOX, (flat, flat, (high - low) / 2), (0, 0, (low + high) / 2), part="grip")
