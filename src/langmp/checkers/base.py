"""The task checker protocol: attach to a simulated robot before a run, check after it.

``CheckResult.problems`` says what failed as data (``CheckProblem``), for a consumer that words
it its own way: the simulator judge turns it into what a person watching would say.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot


class ProblemKind(StrEnum):
    """What a checker found wrong."""

    OFF_TARGET = "off target"
    """``obj`` rests away from ``other`` (the target); ``offset_xy_m`` from its center."""
    NOT_RESTING = "not resting"
    """``obj`` is ``amount_m`` above the table: held or lying on something."""
    TOUCHED = "touched"
    """``obj`` was touched by each of ``others`` (scene objects or robot links)."""
    KNOCKED_OVER = "knocked over"
    MOVED = "moved"
    """``obj`` was pushed ``offset_xy_m`` from where it stood."""
    TOO_LITTLE_WIPING = "too little wiping"
    """``obj`` (the tool) slid only ``amount_m`` over ``other`` (the surface)."""
    NOT_LIFTED = "not lifted"
    """``obj`` is only ``amount_m`` above the table, not held up."""
    WRONG_OBJECT_LIFTED = "wrong object lifted"
    """``obj`` is held up, though the task is about another object."""
    SHORT_MOVE = "short move"
    """``obj`` moved only ``amount_m`` the way it should (``offset_xy_m``: how it did move)."""
    STILL_STANDING = "still standing"
    """``obj`` should have been knocked over and still stands."""
    NOT_DONE = "not done"
    """``obj``'s mechanism (a plug, a cap, a tissue) is ``amount_m`` (or rad) short of done;
    ``progress`` says how far it got."""
    WRONG_SHAPE = "wrong shape"
    """The trace (ink of ``obj``) does not match the shape ``other``."""
    TOO_LITTLE_STIRRING = "too little stirring"
    """``obj`` (the tool) went only ``amount_m`` (turns) around inside ``other``."""


@dataclass(frozen=True)
class Progress:
    """How far a mechanism got: ``reached`` of the ``needed`` amount, in ``unit`` ("m" for a
    slide, "rad" for a turn), toward being ``done`` ("pulled out of its socket")."""

    done: str
    reached: float
    needed: float
    unit: str = "m"


@dataclass(frozen=True)
class CheckProblem:
    """One reason a check failed, by the simulator's object names; lengths in meters, (x, y) in
    the robot base frame. ``other`` is a scene object or, for a place that is no object, its
    words ("the center of the table", "the others")."""

    kind: ProblemKind
    obj: str
    other: str | None = None
    others: tuple[str, ...] = ()
    amount_m: float | None = None
    offset_xy_m: tuple[float, float] | None = None
    progress: Progress | None = None


@dataclass(frozen=True)
class CheckResult:
    """Whether the task succeeded, a sentence saying why, the numbers behind it, and (when it
    failed) each problem as data."""

    success: bool
    details: str
    metrics: dict[str, float] = field(default_factory=dict)
    problems: tuple[CheckProblem, ...] = ()

    @classmethod
    def of(
        cls, problems: list[tuple[str, CheckProblem]], metrics: dict[str, float], success: str
    ) -> CheckResult:
        """Failed with every (sentence, problem) found, or succeeded saying ``success``."""
        if problems:
            return cls(
                False, "; ".join(t for t, _ in problems), metrics, tuple(p for _, p in problems)
            )
        return cls(True, success, metrics)


class TaskChecker(Protocol):
    @property
    def name(self) -> str: ...

    def attach(self, robot: GroundTruthRobot) -> None:
        """Start observing (for checks that need the whole run, such as wiping)."""
        ...

    def check(self, robot: GroundTruthRobot) -> CheckResult: ...
