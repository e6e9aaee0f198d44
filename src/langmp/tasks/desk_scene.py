"""The CALVIN-style desk scene: the desk's parts where the arm reaches them, three blocks
scattered in front of it from the seed.

The desk stands as CALVIN's does, across the table from the robot: the drawer on the right
(opening toward the robot), the sliding door on the left, the LED, the bulb and the
switch on the drawer's housing, the button in front of the drawer. CALVIN's
blocks are red (7 cm long), blue (5 cm) and pink (10 cm), 5 cm square in section.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Final

from langmp.desk_geometry import DRAWER_SIZE_M, PANEL_PROUD_M
from langmp.sim.objects import desk, get_kind
from langmp.sim.scene_spec import ObjectSpec, PlacementRegion, SceneSpec, randomize_poses
from langmp.tasks.table_one.layouts import draw, obj

SCENE_NAME: Final = "calvin-desk"
DESK: Final = "desk"
DRAWER: Final = "drawer"
DOOR: Final = "sliding door"
BUTTON: Final = "button"
SWITCH: Final = "switch"
LED: Final = "led"
BULB: Final = "light bulb"
BLOCKS: Final = ("red block", "blue block", "pink block")

DRAWER_XY_M: Final = (0.655, -0.25)
"""The closed drawer's center (its handle is 5 cm nearer the robot)."""
HOUSING_BEHIND_M: Final = PANEL_PROUD_M + (get_kind(DESK).size_m[0] - DRAWER_SIZE_M[0]) / 2
"""How far the housing's center is behind the closed drawer's: its front is ``PANEL_PROUD_M``
behind the drawer's front panel."""
FIXTURES: Final[tuple[ObjectSpec, ...]] = (
    obj(DESK, xy_m=(DRAWER_XY_M[0] + HOUSING_BEHIND_M, DRAWER_XY_M[1])),
    obj(DRAWER, xy_m=DRAWER_XY_M),
    obj(DOOR, xy_m=(0.62, 0.08)),
    obj(BUTTON, xy_m=(0.3, -0.4)),
    obj(SWITCH, xy_m=(0.62, -0.3)),
    obj(LED, xy_m=(0.76, -0.17)),
    obj(BULB, xy_m=(0.76, -0.32)),
)
"""The desk's parts at their places, each part's joint at 0: drawer closed, door at its right
end, LED and bulb off."""
BLOCK_SPECS: Final[tuple[ObjectSpec, ...]] = (
    obj(BLOCKS[0], "block", label=BLOCKS[0], size_m=(0.07, 0.05, 0.05), rgba=(0.85, 0.1, 0.1, 1.0)),
    obj(BLOCKS[1], "block", label=BLOCKS[1], size_m=(0.05, 0.05, 0.05), rgba=(0.15, 0.3, 0.9, 1.0)),
    obj(BLOCKS[2], "block", label=BLOCKS[2], size_m=(0.1, 0.05, 0.05), rgba=(1.0, 0.45, 0.75, 1.0)),
)
BLOCK_REGION: Final = PlacementRegion(x_range_m=(0.34, 0.57), y_range_m=(-0.02, 0.2))
"""Where the blocks are scattered: in front of the door, clear of the open drawer's path and
the button, with room for the hand's 20 cm width beside them."""
BLOCK_GAP_M: Final = 0.04
"""Free table between blocks, so the hand fits between them."""


def _arrange(template: SceneSpec, seed: int, gap_m: float) -> SceneSpec:
    blocks = replace(template, objects=tuple(o for o in template.objects if o.kind == "block"))
    placed = {o.name: o for o in randomize_poses(blocks, seed, BLOCK_REGION, gap_m).objects}
    return replace(template, objects=tuple(placed.get(o.name, o) for o in template.objects))


def desk_scene(seed: int) -> SceneSpec:
    """The desk with its parts at rest and the blocks drawn from ``seed``."""
    return draw(
        SCENE_NAME, (*FIXTURES, *BLOCK_SPECS), seed, arrange=_arrange, min_gap_m=BLOCK_GAP_M
    )


JOINTS: Final = {
    DRAWER: f"{DRAWER}{desk.DRAWER_SLIDE_SUFFIX}",
    DOOR: f"{DOOR}{desk.DOOR_SLIDE_SUFFIX}",
    BUTTON: f"{BUTTON}{desk.BUTTON_SLIDE_SUFFIX}",
    SWITCH: f"{SWITCH}{desk.SWITCH_SLIDE_SUFFIX}",
}
"""Each articulated part's joint, by the part's name."""
