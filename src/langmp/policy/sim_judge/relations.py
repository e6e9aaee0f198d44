"""What the task's checker asks of each object, so a subtask is judged by the same relation.

A subtask verdict accepts every outcome the task's checker accepts for that step: where the
checker has a part about the subtask's object (the banana near the pear, the sponge wiping the
table, the tissue lifted out), that part's own check, with its relation and tolerance, is the
subtask's goal, not a private tolerance of the judge. ``Demands`` reads the parts once; the
objects that must stay put (and how far they may shift) and those nothing may touch tell the
judge which bystanders and hits to report.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Final

from langmp.checkers.base import TaskChecker
from langmp.checkers.inserted import HangingChecker, InSlotChecker
from langmp.checkers.inside import InsideChecker, OutOfChecker
from langmp.checkers.lifted import LiftedChecker
from langmp.checkers.mechanism import JointReached
from langmp.checkers.moved import KnockedOverChecker, MovedChecker, NearChecker
from langmp.checkers.on_target import ObjectOnTargetChecker
from langmp.checkers.stir import StirChecker
from langmp.checkers.trace import TraceChecker
from langmp.checkers.undisturbed import Undisturbed
from langmp.checkers.wipe import WipeChecker
from langmp.policy.sim_judge.wording import Tolerance
from langmp.policy.subtask import TABLE, Action, Subtask

PLACING: Final = frozenset(
    {Action.PLACE, Action.PUT, Action.MOVE, Action.DROP, Action.INSERT, Action.HANG}
)
"""Subtasks that set an object down (not ``CARRY``, which keeps holding it)."""
PUSHING: Final = frozenset({Action.PUSH, Action.SLIDE, Action.PULL})
_WHERE: Final = (
    NearChecker,
    ObjectOnTargetChecker,
    InsideChecker,
    OutOfChecker,
    InSlotChecker,
    HangingChecker,
    MovedChecker,
)
"""Parts that say where an object must end."""


def parts(checker: TaskChecker | None) -> tuple[TaskChecker, ...]:
    """The checker's leaves (an ``AllOf``'s or ``AnyOf``'s parts, recursively)."""
    if checker is None:
        return ()
    inner = getattr(checker, "parts", None)
    if inner is None:
        return (checker,)
    return tuple(leaf for part in inner for leaf in parts(part))


def _relata(part: TaskChecker) -> frozenset[str]:
    """The objects (or ``TABLE``) a part relates its subject to."""
    if isinstance(part, NearChecker):
        return frozenset(part.place.objects) if part.place.objects else frozenset({TABLE})
    if isinstance(part, ObjectOnTargetChecker):
        return frozenset({part.target})
    if isinstance(part, InsideChecker | InSlotChecker):
        return frozenset({part.container})
    if isinstance(part, OutOfChecker):
        return frozenset({part.container, TABLE})
    if isinstance(part, HangingChecker):
        return frozenset({part.support})
    return frozenset()


def covers(part: TaskChecker, subtask: Subtask, obj: str | None, target: str | None) -> bool:
    """Whether ``part`` checks what ``subtask`` should achieve; ``obj`` and ``target`` are the
    subtask's objects by simulator name (``target`` ``TABLE`` for the table)."""
    action = subtask.action
    if isinstance(part, _WHERE):
        if action not in PLACING | PUSHING or part.obj != obj:
            return False
        relata = _relata(part)
        return target is None or not relata or target in relata
    if isinstance(part, LiftedChecker):
        return action in {Action.PICK, Action.LIFT, Action.PULL} and part.obj == obj
    if isinstance(part, JointReached):
        # a turn is ROTATE's business, a slide (a plug, a cap held off) PULL's and LIFT's
        turning = part.unit == "rad"
        verbs = {Action.OPEN, Action.ROTATE} if turning else {Action.OPEN, Action.PULL, Action.LIFT}
        return action in verbs and part.obj == obj
    if isinstance(part, KnockedOverChecker):
        return action in {Action.KNOCK_OVER, *PUSHING} and part.obj == obj
    if isinstance(part, WipeChecker):
        return action is Action.WIPE and obj in (part.tool, part.surface)
    if isinstance(part, StirChecker):
        return action is Action.STIR and obj in (part.tool, part.container)
    if isinstance(part, TraceChecker):
        return action is Action.DRAW
    return False


@dataclass(frozen=True)
class Demands:
    """What a task's checker demands, by simulator name: the parts about goals, the objects
    that must stay put (each with the shift it may take) and those nothing may touch."""

    goals: tuple[TaskChecker, ...]
    must_stay_m: Mapping[str, float]
    must_not_touch: frozenset[str]
    checked: bool
    """Whether a checker is there at all (without one, every hit and push is reported)."""

    @classmethod
    def of(cls, checker: TaskChecker | None) -> Demands:
        leaves = parts(checker)
        stay: dict[str, float] = {}
        untouchable: set[str] = set()
        for leaf in leaves:
            shift = getattr(leaf, "max_shift_m", getattr(leaf, "max_obstacle_shift_m", None))
            for name in getattr(leaf, "must_stay", ()):
                stay[name] = min(stay.get(name, float("inf")), float(shift or 0.0))
            untouchable |= set(getattr(leaf, "must_not_touch", ()))
        goals = tuple(leaf for leaf in leaves if not isinstance(leaf, Undisturbed))
        return cls(goals, stay, frozenset(untouchable), checker is not None)


def tolerance(part: TaskChecker, names: Mapping[str, str]) -> Tolerance:
    """What ``part`` allows, for wording its problems."""
    if isinstance(part, NearChecker):
        return Tolerance(near_m=part.max_distance_m if part.place.objects else None)
    if isinstance(part, LiftedChecker):
        return Tolerance(min_lift_m=part.min_lift_m)
    if isinstance(part, ObjectOnTargetChecker):
        return Tolerance(rests=f"on the {names.get(part.target, part.target)}")
    if isinstance(part, InsideChecker | InSlotChecker):
        return Tolerance(rests=f"in the {names.get(part.container, part.container)}")
    if isinstance(part, HangingChecker):
        return Tolerance(rests=f"hanging on the {names.get(part.support, part.support)}")
    return Tolerance()
