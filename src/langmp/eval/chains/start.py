"""Putting the desk in a chain's drawn start state before its first task: the drawer, the door
and the switch at their places for "open", "left" and "on", and the LED on or off."""

from __future__ import annotations

from typing import Final

from langmp.sim.robot import SimRobot
from langmp.tasks.desk import DeskState
from langmp.tasks.desk_scene import DOOR, DRAWER, JOINTS, SWITCH

OPEN_DRAWER_M: Final = 0.16
"""A drawer that starts open is 16 cm out (CALVIN's open drawer is past its 12 cm task)."""
LEFT_DOOR_M: Final = 0.2
"""A door that starts left is 20 cm left of its right end."""
SWITCH_ON_M: Final = 0.07
"""A switch that starts on is 7 cm along its 8.8 cm stroke."""


def start_joints_m(state: DeskState) -> dict[str, float]:
    """Each desk slide's value for ``state``."""
    return {
        JOINTS[DRAWER]: OPEN_DRAWER_M if state.drawer_open else 0.0,
        JOINTS[DOOR]: LEFT_DOOR_M if state.door_left else 0.0,
        JOINTS[SWITCH]: SWITCH_ON_M if state.bulb_on else 0.0,
    }


def put_in_state(robot: SimRobot, state: DeskState) -> None:
    """Set ``robot``'s desk to ``state`` (the blocks stay where the scene put them)."""
    robot.world.set_parts(start_joints_m(state), led_on=state.led_on)
