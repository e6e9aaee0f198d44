"""The 11 spatial-reasoning tasks chosen for their need for rotational alignment: the task set
of the paper's "Other Action Representations" experiment (quaternion against Euler), selected
by ``langmp eval --tasks rotational``.

Each is a spatial-reasoning row of Table I whose success depends on how the gripper is turned
at the object, not only where it goes: an elongated or flat object grasped across its narrow
side, a handle, or a push whose contact face must meet the object.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

ROTATIONAL_SELECTION: Final = "rotational"
"""What ``--tasks`` says for this set."""


@dataclass(frozen=True)
class RotationalTask:
    """One task of the set and why it needs rotational alignment."""

    task: str
    reason: str


ROTATIONAL_TASKS: Final = (
    RotationalTask(
        "pick-left-chip-bag", "a flat, wide bag: the fingers must close across its narrow side"
    ),
    RotationalTask(
        "pick-chip-bag-right-of-can", "the same flat bag, among look-alikes, turned at random"
    ),
    RotationalTask("banana-near-pear", "the 18 cm banana is grasped across its long axis"),
    RotationalTask(
        "banana-near-pear-obstacle", "the banana across its long axis, carried past obstacles"
    ),
    RotationalTask("banana-on-plate", "the banana across its long axis, then set on the plate"),
    RotationalTask(
        "banana-plate-obstacle", "the banana across its long axis, the plate behind obstacles"
    ),
    RotationalTask("move-pan-left", "the pan is held by its handle, turned with the pan"),
    RotationalTask(
        "wipe-table-sponge", "the rectangular sponge is grasped across its width, then wiped"
    ),
    RotationalTask(
        "push-bottle-to-orange",
        "the hand's narrow side must face the push direction so its width does not sweep the "
        "bottle off the line to the orange",
    ),
    RotationalTask(
        "push-can-right", "the hand turned to face the push, so the can is driven, not skimmed"
    ),
    RotationalTask(
        "knock-over-left-bottle",
        "the hand must meet the bottle with its closed side, not the gap between open fingers",
    ),
)
"""The set, in Table I's order."""
