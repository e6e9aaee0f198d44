"""The object library: every kind by name (``LIBRARY``), with its size, colour, mass and flags,
and ``build_object``, which builds one kind into a scene's body.

The box-shaped kinds are rigid boxes: the towel is a thin slab (no cloth), and so are the sponge,
the bread and the tissue.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import mujoco

from langmp.desk_geometry import DRAWER_SIZE_M, HOUSING_TOP_M
from langmp.errors import UnknownNameError
from langmp.sim.objects.clothes import build_clothes_rail, build_shirt
from langmp.sim.objects.containers import (
    CONTAINER_FLOOR_M,
    build_bowl,
    build_cup,
    build_mug,
    build_pan,
    build_plate,
    build_tissue_box,
    build_toaster,
)
from langmp.sim.objects.desk import (
    BULB_OFF_RGBA,
    LED_OFF_RGBA,
    build_button,
    build_desk,
    build_drawer,
    build_led,
    build_light_bulb,
    build_sliding_door,
    build_switch,
)
from langmp.sim.objects.groceries import (
    BOTTLE_FRICTION,
    CAN_FRICTION,
    build_apple,
    build_banana,
    build_bottle,
    build_chip_bag,
    build_ellipsoid,
    build_pear,
)
from langmp.sim.objects.mechanisms import build_capped_bottle, build_socket_with_charger
from langmp.sim.objects.parts import (
    RGBA,
    Builder,
    Parts,
    Size,
    build_box,
    build_cylinder,
    build_sphere,
)
from langmp.sim.objects.tools import build_marker, build_spoon, build_stirring_spoon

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
        ObjectKind("box", build_box, (0.05, 0.05, 0.05), (0.85, 0.2, 0.2, 1), 0.1),
        ObjectKind("cube", build_box, (0.05, 0.05, 0.05), (0.2, 0.4, 0.85, 1), 0.1),
        ObjectKind("chip bag", build_chip_bag, (0.16, 0.11, 0.045), (0.95, 0.75, 0.1, 1), 0.05),
        ObjectKind(
            "can",
            build_cylinder,
            (0.066, 0.066, 0.115),
            (0.8, 0.1, 0.1, 1),
            0.35,
            round=True,
            friction=CAN_FRICTION,
        ),
        ObjectKind(
            "bottle",
            build_bottle,
            (0.065, 0.065, 0.2),
            (0.3, 0.7, 0.9, 1),
            0.52,
            round=True,
            friction=BOTTLE_FRICTION,
        ),
        ObjectKind("sponge", build_box, (0.09, 0.06, 0.03), (0.95, 0.9, 0.2, 1), 0.03),
        ObjectKind("towel", build_box, (0.24, 0.15, 0.008), (0.4, 0.6, 0.9, 1), 0.1),
        ObjectKind("ball", build_sphere, (0.04, 0.04, 0.04), (0.9, 0.3, 0.6, 1), 0.03, round=True),
        ObjectKind(
            "cup",
            build_cup,
            (0.08, 0.08, 0.1),
            (0.95, 0.95, 0.9, 1),
            0.15,
            fixed=True,
            container=True,
            round=True,
            floor_m=CONTAINER_FLOOR_M,
        ),
        ObjectKind(
            "apple", build_apple, (0.075, 0.075, 0.075), (0.8, 0.1, 0.1, 1), 0.15, round=True
        ),
        ObjectKind("banana", build_banana, (0.18, 0.06, 0.035), (0.95, 0.85, 0.2, 1), 0.12),
        ObjectKind("pear", build_pear, (0.07, 0.07, 0.1), (0.6, 0.8, 0.2, 1), 0.15, round=True),
        ObjectKind(
            "orange", build_ellipsoid, (0.075, 0.075, 0.07), (1.0, 0.55, 0.0, 1), 0.15, round=True
        ),
        ObjectKind(
            "bowl",
            build_bowl,
            (0.16, 0.16, 0.06),
            (0.85, 0.85, 0.95, 1),
            0.3,
            container=True,
            round=True,
            floor_m=CONTAINER_FLOOR_M,
        ),
        ObjectKind(
            "plate", build_plate, (0.22, 0.22, 0.015), (0.97, 0.97, 0.97, 1), 0.3, round=True
        ),
        ObjectKind("mug", build_mug, (0.11, 0.08, 0.09), (0.2, 0.5, 0.3, 1), 0.25, container=True),
        ObjectKind("spoon", build_spoon, (0.15, 0.035, 0.012), (0.75, 0.75, 0.78, 1), 0.03),
        ObjectKind(
            "stirring spoon",
            build_stirring_spoon,
            (0.11, 0.025, 0.157),
            (0.75, 0.75, 0.78, 1),
            0.03,
            leans_on="mug",
        ),
        ObjectKind(
            "pan", build_pan, (0.36, 0.2, 0.045), (0.25, 0.25, 0.27, 1), 0.6, container=True
        ),
        ObjectKind(
            "toaster", build_toaster, (0.22, 0.14, 0.16), (0.7, 0.7, 0.72, 1), 1.5, container=True
        ),
        ObjectKind("bread", build_box, (0.09, 0.025, 0.08), (0.85, 0.65, 0.35, 1), 0.05),
        ObjectKind("shirt", build_shirt, (0.22, 0.24, 0.08), (0.2, 0.3, 0.7, 1), 0.15),
        ObjectKind(
            "hanger", build_clothes_rail, (0.08, 0.32, 0.35), (0.5, 0.35, 0.2, 1), 1.0, fixed=True
        ),
        ObjectKind(
            "charger",
            build_socket_with_charger,
            (0.05, 0.05, 0.08),
            (0.9, 0.9, 0.85, 1),
            0.3,
            fixed=True,
            round=True,
        ),
        ObjectKind(
            "tissue dispenser",
            build_tissue_box,
            (0.24, 0.12, 0.09),
            (0.6, 0.4, 0.7, 1),
            0.5,
            True,
            True,
        ),
        ObjectKind("tissue", build_box, (0.1, 0.006, 0.14), (1.0, 1.0, 1.0, 1), 0.005),
        ObjectKind(
            "capped bottle",
            build_capped_bottle,
            (0.065, 0.065, 0.2),
            (0.3, 0.8, 0.5, 1),
            0.52,
            fixed=True,
            round=True,
        ),
        ObjectKind(
            "marker", build_marker, (0.018, 0.018, 0.13), (0.1, 0.1, 0.6, 1), 0.02, round=True
        ),
        # the CALVIN-style desk (langmp.sim.objects.desk)
        ObjectKind("block", build_box, (0.05, 0.05, 0.05), (0.85, 0.1, 0.1, 1), 0.1),
        ObjectKind("desk", build_desk, (0.21, 0.23, HOUSING_TOP_M), _WOOD, 2.0, fixed=True),
        ObjectKind("drawer", build_drawer, DRAWER_SIZE_M, _WOOD_LIGHT, 0.4, fixed=True),
        ObjectKind("sliding door", build_sliding_door, (0.015, 0.12, 0.1), _WOOD_LIGHT, 0.3, True),
        ObjectKind("button", build_button, (0.05, 0.05, 0.04), (0.3, 0.3, 0.32, 1), 0.1, True),
        ObjectKind(
            "switch",
            build_switch,
            (0.03, 0.03, HOUSING_TOP_M + 0.03),
            (0.2, 0.2, 0.8, 1),
            0.05,
            True,
        ),
        ObjectKind(
            "led",
            build_led,
            (0.03, 0.03, HOUSING_TOP_M + 0.008),
            LED_OFF_RGBA,
            0.01,
            True,
        ),
        ObjectKind(
            "light bulb",
            build_light_bulb,
            (0.05, 0.05, HOUSING_TOP_M + 0.07),
            BULB_OFF_RGBA,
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
    parts = Parts(body=body, name=name, rgba=rgba, geoms=[], spec=spec)
    kind.builder(parts, size)
    parts.distribute_mass(mass_kg)
    if kind.friction is not None:
        for geom, _ in parts.geoms:
            geom.friction = [kind.friction, *geom.friction[1:]]
            geom.priority = 1
