"""The object library: every household object of the paper's tasks, built from MuJoCo primitives.

One module per family of kinds (``groceries``, ``containers``, ``tools``, ``clothes``,
``mechanisms``, the CALVIN-style ``desk``), each built with ``parts``; ``library`` names them
all (``LIBRARY``). This package is the public entry point: the names below are what the world,
the scenes and the tasks use. Each family's module states its modelling choices.
"""

from langmp.sim.objects.clothes import SHIRT_HOOK_RADIUS_M, shirt_stem_x_m
from langmp.sim.objects.containers import (
    BOWL_SEGMENTS,
    TOASTER_SLOT_LENGTH,
    TOASTER_SLOT_WIDTH_M,
)
from langmp.sim.objects.library import LIBRARY, ObjectKind, build_object, get_kind
from langmp.sim.objects.mechanisms import (
    CAP_HINGE_SUFFIX,
    CAP_SLIDE_SUFFIX,
    CAP_UNSCREW_RAD,
    PLUG_DEPTH_M,
    PLUG_HOLD_N,
    PLUG_SLIDE_SUFFIX,
    THREAD_SUFFIX,
)
from langmp.sim.objects.parts import RGBA, Size
from langmp.sim.objects.tools import (
    STIR_SPOON_FLOOR_M,
    TIP_SUFFIX,
    stir_spoon_axis,
    stir_spoon_bowl_m,
)

__all__ = [
    "BOWL_SEGMENTS",
    "CAP_HINGE_SUFFIX",
    "CAP_SLIDE_SUFFIX",
    "CAP_UNSCREW_RAD",
    "LIBRARY",
    "PLUG_DEPTH_M",
    "PLUG_HOLD_N",
    "PLUG_SLIDE_SUFFIX",
    "RGBA",
    "SHIRT_HOOK_RADIUS_M",
    "STIR_SPOON_FLOOR_M",
    "THREAD_SUFFIX",
    "TIP_SUFFIX",
    "TOASTER_SLOT_LENGTH",
    "TOASTER_SLOT_WIDTH_M",
    "ObjectKind",
    "Size",
    "build_object",
    "get_kind",
    "shirt_stem_x_m",
    "stir_spoon_axis",
    "stir_spoon_bowl_m",
]
