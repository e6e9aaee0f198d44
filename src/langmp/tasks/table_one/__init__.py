"""The 31 tasks of the paper's Table I ("Tasks and Performances"), in its row order.

Each group module holds the rows of one kind of manipulation and their ``TASKS``; this package
puts them in the paper's order (``ROWS``) and refuses a row that is missing or twice there.
"""

from __future__ import annotations

from typing import Final

from langmp.tasks.table_one import containers, grasping, mechanisms, moving, picking, pushing, tools
from langmp.tasks.task import Task

ROWS: Final = (
    "pick the chip bag on the left of the table",
    "pick the rightmost can",
    "pick the fruit in the middle",
    "pick the chip bag which is to the right of the can",
    "move the fruit which is on the right towards the bottle",
    "move the banana near the pear",
    "move the banana near the pear (obstacles included)",
    "move the can to the center of the table",
    "move the lonely object to the others",
    "place the apple in the bowl",
    "place the apple in the bowl (obstacles included)",
    "pick the apple from the bowl and place it on the table",
    "wipe the plate",
    "drop the ball into the cup",
    "drop the ball into the cup (obstacles included)",
    "insert the bread into the toaster",
    "pick up the bowl",
    "hang the shirt",
    "put the banana on the plate",
    "put the banana on the plate (obstacles included)",
    "knock over the left bottle",
    "push the bottle to the orange",
    "push the can towards the right",
    "stir the mug with the spoon",
    "draw a five-pointed star",
    "move the pan to the left",
    "wipe the table with the sponge",
    "draw a circle with the gripper closed",
    "unplug the charger",
    "take out the tissue from the dispenser",
    "open the bottle cap",
)
"""Table I's rows as the paper words them; an obstacle row is its task plus "(obstacles
included)", with the same instruction."""


def _in_row_order(groups: tuple[tuple[Task, ...], ...]) -> tuple[Task, ...]:
    by_row: dict[str, Task] = {}
    for task in (t for group in groups for t in group):
        if task.paper_row not in ROWS:
            raise ValueError(f"task {task.name!r}: {task.paper_row!r} is not a row of Table I")
        if task.paper_row in by_row:
            raise ValueError(f"Table I row {task.paper_row!r} is defined twice")
        by_row[task.paper_row] = task
    missing = [row for row in ROWS if row not in by_row]
    if missing:
        raise ValueError(f"Table I rows without a task: {missing}")
    return tuple(by_row[row] for row in ROWS)


TABLE_ONE: Final = _in_row_order(
    (
        picking.TASKS,
        moving.TASKS,
        containers.TASKS,
        grasping.TASKS,
        pushing.TASKS,
        tools.TASKS,
        mechanisms.TASKS,
    )
)

__all__ = ["ROWS", "TABLE_ONE"]
