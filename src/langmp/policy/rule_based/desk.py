"""The rule-based planner on the CALVIN-style desk: its instructions as subtasks, and where on
the perceived desk parts its paths go.

The desk's instructions name what changes ("turn on the LED"), not what the hand does (press
the button); ``desk_subtasks`` maps them to subtasks on the parts perception sees. The geometry
is ``langmp.desk_geometry`` (a handle's gap, a part's stroke), read as a person reads a desk's
drawings, never the simulator's state: positions come from the perceived boxes.
"""

from __future__ import annotations

import re
from typing import Final

import numpy as np

from langmp import desk_geometry as desk
from langmp.arrays import FloatArray
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.subtask import Action, Direction, Subtask

DRAWER: Final = "drawer"
DOOR: Final = "sliding door"
BUTTON: Final = "button"
SWITCH: Final = "switch"
HOUSING: Final = "desk"

DRAWER_PULL_M: Final = 0.17
"""How far an OPEN pulls the drawer's handle (CALVIN counts 12 cm; the rest is for the arm's
lag and the hook's play)."""
DRAWER_OVERPUSH_M: Final = 0.02
"""How far past its closed place a CLOSE pushes the handle: into the slide's stop."""
BLOCK_PUSH_M: Final = 0.16
"""How far a push plans to move a block: CALVIN counts 10 cm; a block pushed by the palm slides
about 2 cm less than planned."""
PUSH_TRAVEL_M: Final = {
    DOOR: 0.2,
    SWITCH: 0.075,
    **{f"{color} block": BLOCK_PUSH_M for color in ("red", "blue", "pink")},
}
"""How far a push moves each sliding part, by label: past CALVIN's 15 cm for the door, past
half its 8.8 cm stroke for the switch (to about 7 cm, short of its stop)."""
PRESS_BELOW_TOP_M: Final = desk.BUTTON_STROKE_M * 0.85
"""How deep a press takes the fingertips below the button's top: past its trigger (half the
stroke), short of its end."""
ROTATE_TURN_RAD: Final = float(np.radians(70))
"""How far a ROTATE turns the held block (CALVIN counts 60 degrees; the rest is for the turn
the block keeps back in the pinch)."""

_TURN: Final = re.compile(r"\bturn (on|off) the (led|light bulb|lightbulb|light|bulb)\b")
_DOOR: Final = re.compile(r"\b(?:slide|move|push) the (?:sliding )?door (?:to the )?(left|right)\b")
_ROTATE: Final = re.compile(r"\b(?:rotate|turn) the (\w+ block) (?:to the )?(left|right)\b")
_PLACE: Final = re.compile(r"\b(?:place|put) the (?:(\w+) )?block in(?:to)? the drawer\b")
_STACK: Final = re.compile(r"\bstack the (?:(\w+) )?block on (?:another block|the (\w+ block))\b")
_DRAWER: Final = re.compile(r"^(open|close) the drawer$")


def is_desk(scene: SceneState) -> bool:
    """Whether ``scene`` is the desk (perception sees its drawer and housing)."""
    return DRAWER in scene.names and HOUSING in scene.names


def is_block(obj: SceneObject) -> bool:
    return obj.label.endswith(" block")


def _held(scene: SceneState, color: str | None) -> str:
    held = scene.held_object
    if held is not None and (color is None or held.startswith(color)):
        return held
    if color is not None and f"{color} block" in scene.names:
        return f"{color} block"
    raise PlanningError("the instruction is about the held block, and the gripper holds none")


def _grasped(scene: SceneState, block: str) -> list[Subtask]:
    if scene.held_object == block:
        return []
    return [Subtask(Action.GRASP, block, reason=f"grasp the {block} from above")]


def desk_subtasks(task: str, scene: SceneState) -> tuple[Subtask, ...] | None:
    """The subtasks of a desk instruction, or None when ``task`` is not one (the grammar then
    reads it: lifting and pushing blocks are ordinary tabletop instructions)."""
    text = " ".join(task.lower().replace(",", " ").split()).removesuffix(".")
    if (m := _DRAWER.search(text)) is not None:
        action = Action.OPEN if m.group(1) == "open" else Action.CLOSE
        return (Subtask(action, DRAWER, reason=f"{m.group(1)} the drawer by its handle"),)
    if (m := _DOOR.search(text)) is not None:
        side = Direction[m.group(1).upper()]
        return (Subtask(Action.PUSH, DOOR, reason=f"push the door {m.group(1)}", qualifier=side),)
    if (m := _TURN.search(text)) is not None:
        on = m.group(1) == "on"
        if m.group(2) == "led":
            return (Subtask(Action.PRESS, BUTTON, reason="the button toggles the LED"),)
        side = Direction.LEFT if on else Direction.RIGHT
        words = "the switch lights the bulb when pushed left"
        return (Subtask(Action.PUSH, SWITCH, reason=words, qualifier=side),)
    if (m := _ROTATE.search(text)) is not None:
        block = m.group(1)
        side = Direction[m.group(2).upper()]
        words = f"grasp the {block} and turn it {m.group(2)}"
        return (Subtask(Action.ROTATE, block, reason=words, qualifier=side),)
    if (m := _PLACE.search(text)) is not None:
        block = _held(scene, m.group(1))
        return (
            *_grasped(scene, block),
            Subtask(Action.PLACE, block, DRAWER, reason=f"drop the {block} into the drawer"),
        )
    if (m := _STACK.search(text)) is not None:
        block = _held(scene, m.group(1))
        base = m.group(2) or _nearest_block(scene, block)
        return (
            *_grasped(scene, block),
            Subtask(Action.PLACE, block, base, reason=f"set the {block} on the {base}"),
        )
    return None


def _nearest_block(scene: SceneState, block: str) -> str:
    """The block resting on the table (on nothing else) nearest the held one: the base."""
    here = scene.get(block).position_m[:2]
    others = [
        o
        for o in scene.objects
        if o.label.endswith("block") and o.name != block and o.support is None
    ]
    if not others:
        raise PlanningError(f"there is no other block on the table to stack the {block} on")
    return min(others, key=lambda o: float(np.linalg.norm(o.position_m[:2] - here))).name


def half_extent_x_m(obj: SceneObject) -> float:
    """Half of ``obj``'s perceived box along the base frame's x."""
    yaw = obj.yaw_rad or 0.0
    return float(abs(np.cos(yaw)) * obj.extent_m[0] / 2 + abs(np.sin(yaw)) * obj.extent_m[1] / 2)


def handle_front_x_m(drawer_part: SceneObject) -> float:
    """The drawer's handle is the front (robot side, least x) of what perception sees of it."""
    return float(drawer_part.position_m[0]) - half_extent_x_m(drawer_part)


def hook_xy_m(drawer_part: SceneObject) -> FloatArray:
    """Where the closed fingers go down to hook the handle: mid gap between bar and front."""
    x = handle_front_x_m(drawer_part) + desk.HANDLE_BAR_M + desk.DRAWER_HANDLE_GAP_M / 2
    return np.array([x, float(drawer_part.position_m[1])])


def closed_handle_front_x_m(housing: SceneObject) -> float:
    """Where the handle's front is when the drawer is shut: the housing's front, less the
    handle's reach out of the front panel."""
    front = float(housing.position_m[0]) - half_extent_x_m(housing)
    return front - desk.PANEL_PROUD_M - desk.DRAWER_HANDLE_GAP_M - desk.HANDLE_BAR_M


def drop_xy_m(drawer_part: SceneObject) -> FloatArray:
    """Where a block is let go over the open drawer: 6 cm inside its front panel."""
    x = handle_front_x_m(drawer_part) + desk.HANDLE_BAR_M + desk.DRAWER_HANDLE_GAP_M + 0.06
    return np.array([x, float(drawer_part.position_m[1])])
