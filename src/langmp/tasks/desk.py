"""The desk's tasks as CALVIN defines them: an instruction, the symbolic state it needs and the
state it leaves (CALVIN's ``multistep_sequences.tasks``), its category (two tasks of one
category never share a chain) and its oracle (``langmp.checkers.desk``).

The symbolic ``DeskState`` is what the chain draw reasons over; the simulator's checkers alone
decide whether a task succeeded.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Final

import numpy as np

from langmp.checkers.base import TaskChecker
from langmp.checkers.compose import AnyOf
from langmp.checkers.desk import (
    ROTATE_MIN_RAD,
    InDrawer,
    JointMoved,
    LightSwitched,
    Rotated,
    StackedOn,
)
from langmp.checkers.lifted import LiftedChecker
from langmp.checkers.moved import MovedChecker
from langmp.desk_geometry import DRAWER_SIZE_M
from langmp.errors import UnknownNameError
from langmp.tasks.desk_scene import BLOCKS, BULB, DOOR, DRAWER, JOINTS, LED

DRAWER_MOVE_M: Final = 0.12
"""CALVIN's open_drawer / close_drawer: the drawer joint moves 0.12 m."""
DOOR_MOVE_M: Final = 0.15
"""CALVIN's move_slider_left / right: the door moves 0.15 m."""
PUSH_M: Final = 0.1
"""CALVIN's push tasks: the block moves 0.1 m sideways."""
LIFT_M: Final = 0.05
"""CALVIN's lift tasks: the block is 5 cm above where it rested."""
_TRAY_WALL_M: Final = 0.008


class Where(enum.Enum):
    """Where a block is, in CALVIN's symbolic state."""

    TABLE = "table"
    HELD = "grasped"
    DRAWER = "drawer"
    STACKED_TOP = "stacked_top"
    STACKED_BOTTOM = "stacked_bottom"


@dataclass(frozen=True)
class DeskState:
    """CALVIN's symbolic scene state: the drawer, the door, the two lights and each block."""

    drawer_open: bool = False
    door_left: bool = False
    led_on: bool = False
    bulb_on: bool = False
    blocks: tuple[Where, ...] = (Where.TABLE,) * len(BLOCKS)
    """In ``BLOCKS`` order."""

    @property
    def held(self) -> str | None:
        return next((b for b, w in zip(BLOCKS, self.blocks, strict=True) if w is Where.HELD), None)

    def where(self, block: str) -> Where:
        return self.blocks[BLOCKS.index(block)]

    def moved(self, **places: Where) -> DeskState:
        """This state with the blocks named by keyword (spaces as underscores) put elsewhere."""
        wanted = {k.replace("_", " "): v for k, v in places.items()}
        return replace(
            self, blocks=tuple(wanted.get(b, w) for b, w in zip(BLOCKS, self.blocks, strict=True))
        )

    def describe(self) -> str:
        parts = [
            f"drawer {'open' if self.drawer_open else 'closed'}",
            f"door {'left' if self.door_left else 'right'}",
            f"LED {'on' if self.led_on else 'off'}",
            f"bulb {'on' if self.bulb_on else 'off'}",
        ]
        parts += [f"{b}: {w.value}" for b, w in zip(BLOCKS, self.blocks, strict=True)]
        return ", ".join(parts)


class Category(enum.IntEnum):
    """CALVIN's task categories: a chain holds at most one task of each."""

    ROTATE_OR_PUSH = 1
    DOOR = 2
    DRAWER = 3
    LIFT = 4
    PLACE = 7
    LIGHTS = 8
    STACK = 10


@dataclass(frozen=True)
class DeskTask:
    """One CALVIN task on the desk. ``next_state(state)`` is the state the task leaves, or None
    when its preconditions do not hold; ``make_checker()`` builds its oracle, attached at the
    task's start in the chain's running scene."""

    name: str
    """CALVIN's task name (``open_drawer``, ``lift_red_block_table``)."""
    instruction: str
    category: Category
    next_state: Callable[[DeskState], DeskState | None]
    make_checker: Callable[[], TaskChecker]
    checker_line: str


def _free(state: DeskState) -> bool:
    return state.held is None


def _drawer(open_: bool) -> DeskTask:
    def after(state: DeskState) -> DeskState | None:
        ok = _free(state) and state.drawer_open != open_
        return replace(state, drawer_open=open_) if ok else None

    words = "open" if open_ else "close"
    change = DRAWER_MOVE_M if open_ else -DRAWER_MOVE_M
    return DeskTask(
        f"{words}_drawer",
        f"{words} the drawer",
        Category.DRAWER,
        after,
        lambda: JointMoved(DRAWER, JOINTS[DRAWER], change, "opened" if open_ else "closed"),
        f"the drawer's slide moves >= {DRAWER_MOVE_M:.2f} m " + ("out" if open_ else "in"),
    )


def _door(left: bool) -> DeskTask:
    def after(state: DeskState) -> DeskState | None:
        ok = _free(state) and state.door_left != left
        return replace(state, door_left=left) if ok else None

    side = "left" if left else "right"
    change = DOOR_MOVE_M if left else -DOOR_MOVE_M
    return DeskTask(
        f"move_slider_{side}",
        f"slide the door to the {side}",
        Category.DOOR,
        after,
        lambda: JointMoved(DOOR, JOINTS[DOOR], change, f"slid {side}"),
        f"the sliding door moves >= {DOOR_MOVE_M:.2f} m to the {side}",
    )


def _light(light: str, on: bool) -> DeskTask:
    def after(state: DeskState) -> DeskState | None:
        now = state.led_on if light == LED else state.bulb_on
        if not _free(state) or now == on:
            return None
        return replace(state, led_on=on) if light == LED else replace(state, bulb_on=on)

    words = "on" if on else "off"
    short = "led" if light == LED else "lightbulb"
    return DeskTask(
        f"turn_{words}_{short}",
        f"turn {words} the {'LED' if light == LED else 'light bulb'}",
        Category.LIGHTS,
        after,
        lambda: LightSwitched(light, on),
        f"the {light} is {words} at the end and was not at the start",
    )


def _color(block: str) -> str:
    return block.split()[0]


def _lift(block: str) -> DeskTask:
    def after(state: DeskState) -> DeskState | None:
        ok = _free(state) and state.where(block) is Where.TABLE
        return state.moved(**{block.replace(" ", "_"): Where.HELD}) if ok else None

    return DeskTask(
        f"lift_{_color(block)}_block_table",
        f"lift the {block}",
        Category.LIFT,
        after,
        lambda: LiftedChecker(block, min_lift_m=LIFT_M),
        f"the {block} is held >= {LIFT_M * 100:.0f} cm above where it rested",
    )


def _on_table(block: str) -> Callable[[DeskState], DeskState | None]:
    def after(state: DeskState) -> DeskState | None:
        return state if _free(state) and state.where(block) is Where.TABLE else None

    return after


def _push(block: str, left: bool) -> DeskTask:
    side = "left" if left else "right"
    return DeskTask(
        f"push_{_color(block)}_block_{side}",
        f"push the {block} to the {side}",
        Category.ROTATE_OR_PUSH,
        _on_table(block),
        lambda: MovedChecker(block, (0.0, 1.0 if left else -1.0), f"to the {side}", PUSH_M),
        f"the {block} slides >= {PUSH_M * 100:.0f} cm to the {side} and rests",
    )


def _rotate(block: str, left: bool) -> DeskTask:
    side = "left" if left else "right"
    return DeskTask(
        f"rotate_{_color(block)}_block_{side}",
        f"rotate the {block} to the {side}",
        Category.ROTATE_OR_PUSH,
        _on_table(block),
        lambda: Rotated(block, ROTATE_MIN_RAD if left else -ROTATE_MIN_RAD),
        f"the {block} turns >= {np.degrees(ROTATE_MIN_RAD):.0f} degrees "
        + ("counter-clockwise" if left else "clockwise")
        + " seen from above, upright, released",
    )


def _place_in_drawer(state: DeskState) -> DeskState | None:
    held = state.held
    if held is None or not state.drawer_open:
        return None
    return state.moved(**{held.replace(" ", "_"): Where.DRAWER})


def _in_drawer() -> TaskChecker:
    half = (DRAWER_SIZE_M[0] / 2 - _TRAY_WALL_M, DRAWER_SIZE_M[1] / 2 - _TRAY_WALL_M)
    return AnyOf(
        tuple(InDrawer(b, DRAWER, half, DRAWER_SIZE_M[2] + 0.01) for b in BLOCKS),
        "a block in the drawer",
    )


def _stack(state: DeskState) -> DeskState | None:
    held = state.held
    bases = [b for b in BLOCKS if state.where(b) is Where.TABLE]
    if held is None or not bases:
        return None
    return state.moved(**{held.replace(" ", "_"): Where.STACKED_TOP})


def _stacked() -> TaskChecker:
    return AnyOf(
        tuple(StackedOn(top, base) for top in BLOCKS for base in BLOCKS if top != base),
        "a block stacked on another",
    )


DESK_TASKS: Final[tuple[DeskTask, ...]] = (
    *(t for b in BLOCKS for t in (_rotate(b, False), _rotate(b, True))),
    *(t for b in BLOCKS for t in (_push(b, False), _push(b, True))),
    _door(True),
    _door(False),
    _drawer(True),
    _drawer(False),
    *(_lift(b) for b in BLOCKS),
    DeskTask(
        "place_in_drawer",
        "place the block in the drawer",
        Category.PLACE,
        _place_in_drawer,
        _in_drawer,
        "the held block rests in the drawer's tray, released",
    ),
    _light(BULB, True),
    _light(BULB, False),
    _light(LED, True),
    _light(LED, False),
    DeskTask(
        "stack_block",
        "stack the block on another block",
        Category.STACK,
        _stack,
        _stacked,
        "the held block rests on another block, touching it and neither the table nor the robot",
    ),
)
"""CALVIN's tasks that the desk and a top-down 5-DoF gripper support, in CALVIN's order."""

PAPER_TASKS: Final = (
    "open_drawer",
    "move_slider_left",
    "move_slider_right",
    "place_in_drawer",
    "close_drawer",
    "turn_on_led",
    "turn_off_led",
)
"""The paper's set ("open the drawer, slide the door left or right, place the cube in the
drawer, close the drawer, turn the LED on or off"); the rest are CALVIN's other tabletop tasks."""


def get_desk_task(name: str) -> DeskTask:
    for task in DESK_TASKS:
        if task.name == name:
            return task
    raise UnknownNameError(
        f"unknown desk task {name!r}; tasks: {', '.join(t.name for t in DESK_TASKS)}"
    )
