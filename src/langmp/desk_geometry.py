"""The CALVIN-style desk's dimensions, shared by the simulator that builds it
(``langmp.sim.objects.desk``) and the rule-based planner that works it: what a person reads off a
desk's drawings, in meters. Strokes follow CALVIN's desk (``calvin_table_D.urdf`` at its scene's
0.8 scaling); where the tabletop's differ, the docstring says so.
"""

from __future__ import annotations

from typing import Final

DRAWER_STROKE_M: Final = 0.22
"""CALVIN's drawer joint runs 0 to 0.275 m, 0.22 m at the scene's 0.8 scale."""
DOOR_STROKE_M: Final = 0.28
"""CALVIN's sliding door runs 0 to 0.35 m, 0.28 m scaled; joint value 0 is the door at its
right end, positive is to the left (+y)."""
BUTTON_STROKE_M: Final = 0.02
"""CALVIN's button travels 0.025 m, 0.02 m scaled, and triggers past half its stroke."""
SWITCH_STROKE_M: Final = 0.088
"""CALVIN's switch is a lever on a slanted 0.11 m slide (0.088 m scaled), pushed up to light the
bulb; here it is a knob on a level slide along y, pushed left to light it (a top-down gripper
pushes sideways, not up a slant). It is on past half its stroke, as CALVIN's."""
BUTTON_TRIGGER_M: Final = BUTTON_STROKE_M / 2
SWITCH_TRIGGER_M: Final = SWITCH_STROKE_M / 2

HOUSING_TOP_M: Final = 0.095
"""Top of the drawer's housing above the table (the LED, the bulb and the switch are on it)."""
DRAWER_HANDLE_GAP_M: Final = 0.04
"""Gap between the drawer's front and its handle bar: the closed fingers hook in there."""
DRAWER_FRONT_M: Final = 0.13
"""Top of the drawer's front panel above the table, 3.5 cm over the housing."""
DRAWER_HANDLE_Z_M: Final = 0.11
"""Height of the handle bar's center above the table."""
HANDLE_BAR_M: Final = 0.012
"""The drawer handle bar's thickness (x) and height (z); it is 10 cm long (y)."""
PANEL_PROUD_M: Final = 0.009
"""The closed drawer's front panel (8 mm thick, wider than the housing) stands this far out of
the housing's front."""
DRAWER_SIZE_M: Final = (0.18, 0.2, 0.07)
"""The drawer's tray: 18 cm deep, 20 cm wide, 7 cm tall (sized for the tabletop's reach, not
measured from CALVIN's meshes)."""
