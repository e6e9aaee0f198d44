"""The object library: every household object of the paper's tasks, built from MuJoCo primitives.

Each kind is a builder that adds geoms (and, for articulated kinds, child bodies) to a body whose
origin is the centre of the object's footprint on the table, z up. Sizes are the axis-aligned
bounding box (length along the object's x, width along y, height) in metres; builders scale their
parts to it. Containers (cup, mug, bowl, pan, toaster slot, tissue box) are assembled from wall
parts so their cavity is really open and holds what falls in.

Modelling choices (real reference values; approximation):
- chip bag: 16 x 11 x 4.5 cm, 50 g; a lens-shaped pillow wider than the 8 cm opening, with its
  fin seal standing 12 mm up along the length: the gripper pinches the seal (rigid, 2 mm).
- bowl: 16 cm, 6 cm tall, 300 g (ceramic); a flared wall under a 2 cm upright rim band, 6 mm
  thick, pinched with one finger inside and one outside; it hangs tilted from a one-point pinch.
  Its floor (like the cup's) is a 1 cm disc (``CONTAINER_FLOOR_M``); an object a scene starts
  inside it (the apple in the bowl) stands on that floor.
- cup: 8 cm across, 10 cm tall, 5 mm wall (a large paper or plastic cup), 150 g; fixed to the
  table (approximation: a light cup hit on the rim by a dropped ball would tip or slide).
- pan: 20 cm pan with a 16 cm, 2.4 cm wide handle, 600 g; lifted by the handle, it tilts.
- can: 330 ml, 66 mm x 115 mm, 350 g full (15 g empty), centre of mass at mid height; bottle:
  500 ml PET, 65 mm x 200 mm, 520 g full. Dry friction on the table 0.35 (``CAN_FRICTION``,
  ``BOTTLE_FRICTION``), which also applies against the pads (priority 1).
- capped bottle: fixed to the table (the other hand holds it); the 30 mm cap turns on a hinge
  (not tighter than closed) and rises on a slide that the thread, an equality on the slide,
  holds down until the cap has turned one full turn counter-clockwise (the world then lets it
  go). A real thread also raises the cap 3 mm per turn; coupling rise to turn made the lock as
  soft as the cap's tiny inertia, so the rise is left out.
- toaster: slots 4 cm wide for a 2.5 cm slice: 7.5 mm clearance a side, so the slice must be
  turned to within about 9 degrees of the slot to drop in.
- shirt: 150 g, a rigid 1 cm slab (no cloth: it neither folds nor drapes) 22 x 24 cm, on a
  rigid clothes hanger whose hook (a 4 mm band, 3.2 cm across, open below, as a wire hook is)
  stands on its collar edge with a 2 cm block on the crown for the fingers to pinch from above;
  lowered over a bar and let go, it swings down and hangs from the hook.
- hanger: a fixed clothes rail, two posts 35 cm tall and a 1.6 cm bar 30 cm long between them
  (a real rail's bar is 1.6 to 2.5 cm), tall enough that the hung shirt clears the table.
- towel is a rigid thin slab (no cloth); the banana is an arc of capsules; fruits
  are slightly flattened ellipsoids on a small flat disc so they rest without rolling; the
  charger is a round plug on a vertical slide joint in a fixed round socket, 2.5 cm deep
  (unplugged once lifted by that), held by 3 N of dry friction along the whole slide, its
  weight compensated (a real plug comes free once its pins are out; this one stays where it is
  let go); the tissue is a rigid 10 x 14 cm sheet that stands in the 2 cm slot of a fixed,
  floorless dispenser (9 cm tall) and leaves it only upwards (a real one is cloth, tugged back
  by the next).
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
  Scenes stand it in the mug (``langmp.eval.table_one.tools``); on its own it would fall over.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Final

import mujoco
import numpy as np

from langmp.desk_geometry import DRAWER_SIZE_M
from langmp.errors import UnknownNameError
from langmp.sim import desk

Size = tuple[float, float, float]
RGBA = tuple[float, float, float, float]

OBJECT_CONTYPE: Final = 1
OBJECT_CONAFFINITY: Final = 3
"""Objects collide with each other, the table (1) and the robot (2)."""
TIP_SUFFIX: Final = "/tip"
"""Geoms whose name ends with this leave a trace where they touch the table."""

_G = mujoco.mjtGeom


@dataclass
class _Parts:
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


Builder = Callable[[_Parts, Size], None]


def _box(p: _Parts, s: Size) -> None:
    p.add(_G.mjGEOM_BOX, (s[0] / 2, s[1] / 2, s[2] / 2), (0, 0, s[2] / 2))


CHIP_BAG_FIN_M: Final = 0.012
"""Height of the chip bag's fin seal above its puffed body: the part a gripper pinches."""


def _chip_bag(p: _Parts, s: Size) -> None:
    """A pillow bag (lens-shaped body) with the fin seal standing up along its length."""
    body_h = s[2] - CHIP_BAG_FIN_M
    p.add(_G.mjGEOM_BOX, (0.45 * s[0], 0.45 * s[1], body_h / 4), (0, 0, body_h / 4))
    p.add(_G.mjGEOM_ELLIPSOID, (s[0] / 2, s[1] / 2, body_h / 2), (0, 0, body_h / 2))
    fin_h = CHIP_BAG_FIN_M + 0.004
    p.add(_G.mjGEOM_BOX, (0.42 * s[0], 0.001, fin_h / 2), (0, 0, s[2] - fin_h / 2), part="fin")


def _cylinder(p: _Parts, s: Size) -> None:
    p.add(_G.mjGEOM_CYLINDER, (s[0] / 2, s[2] / 2), (0, 0, s[2] / 2))


def _bottle_body(p: _Parts, s: Size) -> float:
    """Bottle without cap; returns the height of the neck top."""
    body_h, neck_h = 0.72 * s[2], 0.2 * s[2]
    p.add(_G.mjGEOM_CYLINDER, (s[0] / 2, body_h / 2), (0, 0, body_h / 2))
    p.add(_G.mjGEOM_CYLINDER, (0.21 * s[0], neck_h / 2), (0, 0, body_h + neck_h / 2))
    return body_h + neck_h


def _bottle(p: _Parts, s: Size) -> None:
    top = _bottle_body(p, s)
    cap_h = s[2] - top
    p.add(_G.mjGEOM_CYLINDER, (0.23 * s[0], cap_h / 2), (0, 0, top + cap_h / 2), (1, 0, 0, 0))


CAP_RADIUS_M: Final = 0.015
"""A 30 mm PET bottle cap (28 mm PCO neck)."""
CAP_UNSCREW_RAD: Final = 2 * np.pi
"""Turn (counter-clockwise seen from above, +yaw) after which the thread lets the cap go."""
THREAD_SUFFIX: Final = "/thread"
"""Equality constraints named so hold a cap down on its bottle until it has turned free."""
CAP_HINGE_SUFFIX: Final = "/cap_hinge"
CAP_SLIDE_SUFFIX: Final = "/cap_slide"


def _capped_bottle(p: _Parts, s: Size) -> None:
    """The cap turns on a hinge (down to 0: it cannot be screwed tighter) and rises on a slide
    that the thread (an equality on the slide alone) holds at 0 until the world releases it.

    The equality leaves the hinge out: coupling the two (rise = pitch x turn) makes the
    constraint as soft as the cap's tiny rotational inertia, and a pull lifts the cap unturned.
    """
    top = _bottle_body(p, s)
    cap_h = s[2] - top
    cap = p.body.add_body(name=f"{p.name}/cap", pos=[0, 0, top])
    cap.add_joint(
        name=f"{p.name}{CAP_HINGE_SUFFIX}",
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=[0, 0, 1],
        range=[0.0, 1.0e3],
        frictionloss=0.05,
        damping=0.002,
    )
    cap.add_joint(
        name=f"{p.name}{CAP_SLIDE_SUFFIX}",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 0, 1],
        range=[0.0, 0.3],
        damping=0.01,
    )
    geom = cap.add_geom(
        name=f"{p.name}/cap",
        type=_G.mjGEOM_CYLINDER,
        size=[CAP_RADIUS_M, cap_h / 2, 0],
        pos=[0, 0, cap_h / 2],
        rgba=[0.9, 0.9, 0.9, 1.0],
        contype=OBJECT_CONTYPE,
        conaffinity=OBJECT_CONAFFINITY,
        mass=0.003,
    )
    geom.condim = 4
    if p.spec is not None:
        thread = p.spec.add_equality(
            type=mujoco.mjtEq.mjEQ_JOINT,
            name=f"{p.name}{THREAD_SUFFIX}",
            name1=f"{p.name}{CAP_SLIDE_SUFFIX}",
        )
        thread.data = np.zeros(len(thread.data))
        thread.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]


def _flat_base(p: _Parts, radius_m: float) -> None:
    """A small flat disc under a round fruit so it rests without rolling (as a real one does)."""
    p.add(_G.mjGEOM_CYLINDER, (radius_m, 0.002), (0, 0, 0.002))


def _ellipsoid(p: _Parts, s: Size) -> None:
    _flat_base(p, 0.3 * s[0])
    p.add(_G.mjGEOM_ELLIPSOID, (s[0] / 2, s[1] / 2, s[2] / 2), (0, 0, s[2] / 2), round_=True)


def _sphere(p: _Parts, s: Size) -> None:
    p.add(_G.mjGEOM_SPHERE, (s[0] / 2,), (0, 0, s[0] / 2), round_=True)


def _apple(p: _Parts, s: Size) -> None:
    _flat_base(p, 0.3 * s[0])
    p.add(_G.mjGEOM_ELLIPSOID, (s[0] / 2, s[1] / 2, 0.45 * s[2]), (0, 0, 0.45 * s[2]), round_=True)
    p.add(_G.mjGEOM_CAPSULE, (0.004, 0.04 * s[2]), (0, 0, 0.93 * s[2]), rgba=(0.35, 0.2, 0.1, 1))


def _pear(p: _Parts, s: Size) -> None:
    r = s[0] / 2
    _flat_base(p, 0.6 * r)
    p.add(_G.mjGEOM_ELLIPSOID, (r, r, 0.9 * r), (0, 0, 0.9 * r), round_=True)
    top = 0.65 * r
    p.add(_G.mjGEOM_SPHERE, (top,), (0, 0, s[2] - top), round_=True)


def _banana(p: _Parts, s: Size) -> None:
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


CONTAINER_FLOOR_M: Final = 0.01
"""Thickness of the cup's and the bowl's floor disc."""


def _cup(p: _Parts, s: Size) -> None:
    wall = 0.005
    p.add(_G.mjGEOM_CYLINDER, (s[0] / 2, CONTAINER_FLOOR_M / 2), (0, 0, CONTAINER_FLOOR_M / 2))
    p.ring(s[0] / 2 - wall, wall, 0.0, s[2], n=14)


def _mug(p: _Parts, s: Size) -> None:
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


def _bowl(p: _Parts, s: Size) -> None:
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


def _plate(p: _Parts, s: Size) -> None:
    p.add(_G.mjGEOM_CYLINDER, (s[0] / 2, s[2] / 2), (0, 0, s[2] / 2))


def _pan(p: _Parts, s: Size) -> None:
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


def _spoon(p: _Parts, s: Size) -> None:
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


def _stirring_spoon(p: _Parts, s: Size) -> None:
    length = s[2] / np.cos(STIR_SPOON_LEAN_RAD)
    axis = stir_spoon_axis()
    low = np.array([0.0, 0.0, STIR_SPOON_FLOOR_M])
    lean = (np.cos(STIR_SPOON_LEAN_RAD / 2), 0.0, np.sin(STIR_SPOON_LEAN_RAD / 2), 0.0)
    bowl = stir_spoon_bowl_m()
    p.add(_G.mjGEOM_ELLIPSOID, (0.005, s[1] / 2, 0.02), tuple(bowl), lean, part="bowl")
    handle = low + (0.04 + (length - 0.04) / 2) * axis
    p.add(_G.mjGEOM_CAPSULE, (0.004, (length - 0.04) / 2), tuple(handle), lean, part="handle")


TOASTER_SLOT_WIDTH_M: Final = 0.04
"""Width of the toaster's slot (across the toaster's y): 7.5 mm either side of a 2.5 cm slice."""
TOASTER_SLOT_LENGTH: Final = 0.7
"""Length of the slot along the toaster's x, as a fraction of the toaster's length."""
TOASTER_SLOT_DEPTH: Final = 0.75
"""Depth of the slot, as a fraction of the toaster's height."""


def _toaster(p: _Parts, s: Size) -> None:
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


def _shirt(p: _Parts, s: Size) -> None:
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


def _clothes_rail(p: _Parts, s: Size) -> None:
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


PLUG_DEPTH_M: Final = 0.025
"""How deep the plug sits in its socket: lifted by this much, it is unplugged."""
PLUG_HOLD_N: Final = 3.0
"""Dry friction on the plug's slide: a phone charger comes out of a socket with a few newtons."""
PLUG_SLIDE_SUFFIX: Final = "/plug_slide"
_SOCKET_BASE_M: Final = 0.005


def _socket_with_charger(p: _Parts, s: Size) -> None:
    """A round socket recess ``PLUG_DEPTH_M`` deep (a European wall socket's), and the charger's
    round plug in it on a vertical slide whose friction (``PLUG_HOLD_N``) must be overcome to
    pull it. The plug's weight is compensated: MuJoCo's dry friction is a soft constraint that
    lets a weight creep down, and a plug pulled out and let go must stay out (a real one is laid
    down beside the socket, which a slide cannot do)."""
    hole_r, wall = 0.015, 0.008
    rim = _SOCKET_BASE_M + PLUG_DEPTH_M
    p.add(_G.mjGEOM_CYLINDER, (s[0] / 2, _SOCKET_BASE_M / 2), (0, 0, _SOCKET_BASE_M / 2))
    p.ring(hole_r, wall, 0.0, rim, n=12)
    plug = p.body.add_body(name=f"{p.name}/plug", pos=[0, 0, _SOCKET_BASE_M], gravcomp=1.0)
    plug.add_joint(
        name=f"{p.name}{PLUG_SLIDE_SUFFIX}",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 0, 1],
        range=[0.0, 0.2],
        frictionloss=PLUG_HOLD_N,
        damping=2.0,
    )
    plug_h = s[2] - _SOCKET_BASE_M
    plug.add_geom(
        name=f"{p.name}/plug",
        type=_G.mjGEOM_CYLINDER,
        size=[hole_r - 0.001, plug_h / 2, 0],
        pos=[0, 0, plug_h / 2],
        rgba=[0.95, 0.95, 0.95, 1],
        contype=OBJECT_CONTYPE,
        conaffinity=OBJECT_CONAFFINITY,
        mass=0.05,
    )


TISSUE_SLOT_M: Final = 0.02
"""Width of the dispenser's slot, which the tissue stands in and can only leave upwards."""


def _tissue_box(p: _Parts, s: Size) -> None:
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


MARKER_TIP_FRICTION: Final = 0.3
"""A felt tip on a table or paper slides easily (about 0.2 to 0.4)."""


MARKER_GRIP_M: Final = (0.06, 0.11)
"""Height span of the marker's flat-sided grip section, where a pinch with the marker's top just
under the palm holds it (a lower pinch lets the descending palm press it into the table)."""


def _marker(p: _Parts, s: Size) -> None:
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


CAN_FRICTION: Final = 0.35
"""Aluminium on a wooden or laminate table top, dry (0.3 to 0.45)."""
BOTTLE_FRICTION: Final = 0.35
"""PET on a wooden or laminate table top, dry (0.3 to 0.4)."""


_WOOD: Final = (0.55, 0.4, 0.28, 1.0)
_WOOD_LIGHT: Final = (0.72, 0.58, 0.42, 1.0)


@dataclass(frozen=True)
class ObjectKind:
    """A library entry: how to build one kind and its defaults."""

    name: str
    builder: Builder
    size_m: Size
    rgba: RGBA
    mass_kg: float
    fixed: bool = False
    """Fixed kinds (socket, hanger stand, tissue dispenser) are welded to the table."""
    container: bool = False
    round: bool = False
    """Round kinds have no defined yaw."""
    friction: float | None = None
    """Sliding friction of the kind's surface; it wins over the table's and the pads' (priority 1).
    None keeps MuJoCo's default (1.0, the table's 0.8 or the pads' 1.5, whichever is larger)."""
    floor_m: float = 0.0
    """Top of a container's floor above the table: an object that starts in it stands there."""
    leans_on: str | None = None
    """The kind this one is built leaning in (the stirring spoon in a mug); alone it falls."""


LIBRARY: Final[dict[str, ObjectKind]] = {
    k.name: k
    for k in (
        ObjectKind("box", _box, (0.05, 0.05, 0.05), (0.85, 0.2, 0.2, 1), 0.1),
        ObjectKind("cube", _box, (0.05, 0.05, 0.05), (0.2, 0.4, 0.85, 1), 0.1),
        ObjectKind("chip bag", _chip_bag, (0.16, 0.11, 0.045), (0.95, 0.75, 0.1, 1), 0.05),
        ObjectKind(
            "can",
            _cylinder,
            (0.066, 0.066, 0.115),
            (0.8, 0.1, 0.1, 1),
            0.35,
            round=True,
            friction=CAN_FRICTION,
        ),
        ObjectKind(
            "bottle",
            _bottle,
            (0.065, 0.065, 0.2),
            (0.3, 0.7, 0.9, 1),
            0.52,
            round=True,
            friction=BOTTLE_FRICTION,
        ),
        ObjectKind("sponge", _box, (0.09, 0.06, 0.03), (0.95, 0.9, 0.2, 1), 0.03),
        ObjectKind("towel", _box, (0.24, 0.15, 0.008), (0.4, 0.6, 0.9, 1), 0.1),
        ObjectKind("ball", _sphere, (0.04, 0.04, 0.04), (0.9, 0.3, 0.6, 1), 0.03, round=True),
        ObjectKind(
            "cup",
            _cup,
            (0.08, 0.08, 0.1),
            (0.95, 0.95, 0.9, 1),
            0.15,
            fixed=True,
            container=True,
            round=True,
            floor_m=CONTAINER_FLOOR_M,
        ),
        ObjectKind("apple", _apple, (0.075, 0.075, 0.075), (0.8, 0.1, 0.1, 1), 0.15, round=True),
        ObjectKind("banana", _banana, (0.18, 0.06, 0.035), (0.95, 0.85, 0.2, 1), 0.12),
        ObjectKind("pear", _pear, (0.07, 0.07, 0.1), (0.6, 0.8, 0.2, 1), 0.15, round=True),
        ObjectKind(
            "orange", _ellipsoid, (0.075, 0.075, 0.07), (1.0, 0.55, 0.0, 1), 0.15, round=True
        ),
        ObjectKind(
            "bowl",
            _bowl,
            (0.16, 0.16, 0.06),
            (0.85, 0.85, 0.95, 1),
            0.3,
            container=True,
            round=True,
            floor_m=CONTAINER_FLOOR_M,
        ),
        ObjectKind("plate", _plate, (0.22, 0.22, 0.015), (0.97, 0.97, 0.97, 1), 0.3, round=True),
        ObjectKind("mug", _mug, (0.11, 0.08, 0.09), (0.2, 0.5, 0.3, 1), 0.25, container=True),
        ObjectKind("spoon", _spoon, (0.15, 0.035, 0.012), (0.75, 0.75, 0.78, 1), 0.03),
        ObjectKind(
            "stirring spoon",
            _stirring_spoon,
            (0.11, 0.025, 0.157),
            (0.75, 0.75, 0.78, 1),
            0.03,
            leans_on="mug",
        ),
        ObjectKind("pan", _pan, (0.36, 0.2, 0.045), (0.25, 0.25, 0.27, 1), 0.6, container=True),
        ObjectKind(
            "toaster", _toaster, (0.22, 0.14, 0.16), (0.7, 0.7, 0.72, 1), 1.5, container=True
        ),
        ObjectKind("bread", _box, (0.09, 0.025, 0.08), (0.85, 0.65, 0.35, 1), 0.05),
        ObjectKind("shirt", _shirt, (0.22, 0.24, 0.08), (0.2, 0.3, 0.7, 1), 0.15),
        ObjectKind(
            "hanger", _clothes_rail, (0.08, 0.32, 0.35), (0.5, 0.35, 0.2, 1), 1.0, fixed=True
        ),
        ObjectKind(
            "charger",
            _socket_with_charger,
            (0.05, 0.05, 0.08),
            (0.9, 0.9, 0.85, 1),
            0.3,
            fixed=True,
            round=True,
        ),
        ObjectKind(
            "tissue dispenser", _tissue_box, (0.24, 0.12, 0.09), (0.6, 0.4, 0.7, 1), 0.5, True, True
        ),
        ObjectKind("tissue", _box, (0.1, 0.006, 0.14), (1.0, 1.0, 1.0, 1), 0.005),
        ObjectKind(
            "capped bottle",
            _capped_bottle,
            (0.065, 0.065, 0.2),
            (0.3, 0.8, 0.5, 1),
            0.52,
            fixed=True,
            round=True,
        ),
        ObjectKind("marker", _marker, (0.018, 0.018, 0.13), (0.1, 0.1, 0.6, 1), 0.02, round=True),
        # the CALVIN-style desk (langmp.sim.desk)
        ObjectKind("block", _box, (0.05, 0.05, 0.05), (0.85, 0.1, 0.1, 1), 0.1),
        ObjectKind(
            "desk", desk.build_desk, (0.21, 0.23, desk.HOUSING_TOP_M), _WOOD, 2.0, fixed=True
        ),
        ObjectKind("drawer", desk.build_drawer, DRAWER_SIZE_M, _WOOD_LIGHT, 0.4, fixed=True),
        ObjectKind(
            "sliding door", desk.build_sliding_door, (0.015, 0.12, 0.1), _WOOD_LIGHT, 0.3, True
        ),
        ObjectKind("button", desk.build_button, (0.05, 0.05, 0.04), (0.3, 0.3, 0.32, 1), 0.1, True),
        ObjectKind(
            "switch",
            desk.build_switch,
            (0.03, 0.03, desk.HOUSING_TOP_M + 0.03),
            (0.2, 0.2, 0.8, 1),
            0.05,
            True,
        ),
        ObjectKind(
            "led",
            desk.build_led,
            (0.03, 0.03, desk.HOUSING_TOP_M + 0.008),
            desk.LED_OFF_RGBA,
            0.01,
            True,
        ),
        ObjectKind(
            "light bulb",
            desk.build_light_bulb,
            (0.05, 0.05, desk.HOUSING_TOP_M + 0.07),
            desk.BULB_OFF_RGBA,
            0.05,
            fixed=True,
            round=True,
        ),
    )
}
"""Every kind by name; ``kind`` in a scene spec must be one of these keys."""


def get_kind(name: str) -> ObjectKind:
    """Look a kind up, or fail with the list of kinds that exist."""
    try:
        return LIBRARY[name]
    except KeyError:
        raise UnknownNameError(
            f"unknown object kind {name!r}; known kinds: {', '.join(sorted(LIBRARY))}"
        ) from None


def build_object(
    body: mujoco.MjsBody,
    name: str,
    kind: ObjectKind,
    size: Size,
    rgba: RGBA,
    mass_kg: float,
    spec: mujoco.MjSpec | None = None,
) -> None:
    """Add the geoms of ``kind`` scaled to ``size`` to ``body`` and spread ``mass_kg`` over them.

    ``spec`` (the model ``body`` belongs to) lets a kind add its constraints (the cap's thread).
    """
    parts = _Parts(body=body, name=name, rgba=rgba, geoms=[], spec=spec)
    kind.builder(parts, size)
    parts.distribute_mass(mass_kg)
    if kind.friction is not None:
        for geom, _ in parts.geoms:
            geom.friction = [kind.friction, *geom.friction[1:]]
            geom.priority = 1
