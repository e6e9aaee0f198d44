"""How the simulator judge says what it saw: as a person would, in words and whole centimeters.

"the box landed 12 cm left of the plate's center", never coordinates or the simulator's names;
``problem_finding`` words the checker's problems the same way. A ``Finding`` is one such
sentence with its topic, so the checker and the judge never say one thing twice.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Final

import numpy as np

from langmp.arrays import FloatArray
from langmp.checkers.base import CheckProblem, ProblemKind, Progress
from langmp.policy.subtask import Direction

MIN_MOVE_M: Final = 0.02
"""Less than this is "did not move" for a push, and unnoticed for a bystander."""
_SIDE_WORDS: Final = {
    Direction.LEFT: "left of",
    Direction.RIGHT: "right of",
    Direction.FORWARD: "farther from the robot than",
    Direction.BACK: "nearer the robot than",
}
DIRECTION_WORDS: Final = {
    Direction.LEFT: "left",
    Direction.RIGHT: "right",
    Direction.FORWARD: "forward",
    Direction.BACK: "back",
}


def cm(length_m: float) -> int:
    """A length as a person would say it: whole centimeters, at least 1."""
    return max(1, round(abs(length_m) * 100))


def offset_words(offset_xy_m: FloatArray) -> str:
    """ "12 cm left of and 3 cm nearer the robot than": the offset's components a person would
    notice (2 cm or more, or the larger one), in the robot's directions."""
    x, y = float(offset_xy_m[0]), float(offset_xy_m[1])
    parts = [
        (abs(y), Direction.LEFT if y > 0 else Direction.RIGHT),
        (abs(x), Direction.FORWARD if x > 0 else Direction.BACK),
    ]
    parts.sort(key=lambda part: -part[0])
    shown = [p for i, p in enumerate(parts) if i == 0 or p[0] >= MIN_MOVE_M]
    words = [f"{cm(size)} cm {_SIDE_WORDS[side]}" for size, side in shown]
    if len(words) == 1:
        return words[0]
    first, second = words
    return f"{first.removesuffix(' than').removesuffix(' of')} and {second}"


def corrections(offset_xy_m: FloatArray, verb: str) -> list[str]:
    """Sentences the other way, one per noticeable component ("Release it further right by
    12 cm.")."""
    sentences = []
    x, y = float(offset_xy_m[0]), float(offset_xy_m[1])
    for size, side in ((y, Direction.RIGHT), (x, Direction.BACK)):
        if abs(size) >= MIN_MOVE_M:
            toward = side if size > 0 else Direction(tuple(-v for v in side.value))
            sentences.append(f"{verb} further {DIRECTION_WORDS[toward]} by {cm(size)} cm.")
    return sentences


def direction_of(offset_xy_m: FloatArray) -> Direction:
    x, y = float(offset_xy_m[0]), float(offset_xy_m[1])
    if abs(y) >= abs(x):
        return Direction.LEFT if y > 0 else Direction.RIGHT
    return Direction.FORWARD if x > 0 else Direction.BACK


@dataclass(frozen=True)
class Finding:
    """One observation; ``topic`` keeps the checker and the judge from saying one thing twice,
    ``kind`` is the checker's word for the same fault (None: none of the checker's)."""

    topic: tuple[str, str]
    text: str
    kind: ProblemKind | None = None


@dataclass(frozen=True)
class Tolerance:
    """What the checker's part behind a problem allows: the center within ``near_m`` of the
    place (None: the place's center itself, as on a plate), lifted ``min_lift_m``, resting
    where ``rests`` says ("in the bowl", "on the plate"; None: on the table)."""

    near_m: float | None = None
    min_lift_m: float | None = None
    rests: str | None = None


def problem_finding(
    problem: CheckProblem, names: Mapping[str, str], tolerance: Tolerance | None = None
) -> Finding:
    """The checker's ``problem`` in the judge's words, its objects called by ``names``."""
    found = _problem_finding(problem, names, tolerance or Tolerance())
    return Finding(found.topic, found.text, problem.kind)


def _problem_finding(problem: CheckProblem, names: Mapping[str, str], tol: Tolerance) -> Finding:
    said = names.get(problem.obj, "object")
    # a place that is no scene object keeps its words ("the center of the table")
    other = names.get(problem.other or "", problem.other or "target")
    spot = f"the {other}'s center" if problem.other in names else other
    kind = problem.kind
    goal = ("goal", problem.obj)
    if kind is ProblemKind.OFF_TARGET and problem.offset_xy_m is not None:
        offset = np.asarray(problem.offset_xy_m)
        landed = f"The {said} landed {offset_words(offset)} {spot}."
        distance = float(np.linalg.norm(offset))
        if tol.near_m is not None and tol.near_m >= MIN_MOVE_M:
            # near, not on: the way to go is closer, never onto the place's center
            there = f"the {other}" if problem.other in names else other
            closer = max(distance - tol.near_m, 0.01)
            return Finding(
                goal,
                f"The {said} landed {cm(distance)} cm from {spot}; it must end within "
                f"{cm(tol.near_m)} cm of it. Set it down about {cm(closer)} cm closer to {there}.",
            )
        return Finding(goal, " ".join([landed, *corrections(offset, "Release it")]))
    if kind is ProblemKind.NOT_LIFTED:
        up = problem.amount_m or 0.0
        if up < 0.01:
            text = f"The {said} is not held up; it is still where it rested."
        else:
            text = f"The {said} is only {cm(up)} cm above where it rested"
            need = tol.min_lift_m
            text += f"; it must come at least {cm(need)} cm up." if need else "."
        return Finding(goal, text)
    if kind is ProblemKind.WRONG_OBJECT_LIFTED:
        return Finding(goal, f"The {said} is not the one the instruction asks for.")
    if kind is ProblemKind.SHORT_MOVE:
        moved = np.asarray(problem.offset_xy_m or (0.0, 0.0))
        if float(np.linalg.norm(moved)) < MIN_MOVE_M:
            return Finding(goal, f"The {said} hardly moved.")
        return Finding(
            goal,
            f"The {said} moved about {cm(float(np.linalg.norm(moved)))} cm "
            f"{DIRECTION_WORDS[direction_of(moved)]}, not far enough the way it should go.",
        )
    if kind is ProblemKind.STILL_STANDING:
        return Finding(goal, f"The {said} is still standing.")
    if kind is ProblemKind.NOT_DONE:
        return Finding(goal, _not_done(said, problem.progress))
    if kind is ProblemKind.WRONG_SHAPE:
        return Finding(goal, f"What was drawn does not look like a {other}.")
    if kind is ProblemKind.TOO_LITTLE_STIRRING:
        return Finding(goal, f"The {said} did not go around inside the {other} enough.")
    if kind is ProblemKind.NOT_RESTING:
        if problem.others:
            return Finding(goal, f"The {said} is still held by the gripper; release it.")
        if problem.other is not None:
            return Finding(goal, f"The {said} is not resting on the table beside the {other}.")
        if tol.rests is not None:
            return Finding(goal, f"The {said} is not resting {tol.rests}.")
        return Finding(
            goal, f"The {said} is not resting on the table: it is held up or lies on something."
        )
    if kind is ProblemKind.TOO_LITTLE_WIPING:
        slid = problem.amount_m or 0.0
        return Finding(
            ("goal", problem.other or problem.obj),
            f"The {said} slid only {cm(slid)} cm over the {other}; wipe a longer path.",
        )
    if kind is ProblemKind.TOUCHED:
        hitters = [names.get(o) for o in problem.others]
        who = next((f"the {h}" for h in hitters if h is not None), "the arm")
        return Finding(("hit", problem.obj), f"{who.capitalize()} hit the {said}.")
    if kind is ProblemKind.KNOCKED_OVER:
        return Finding(("moved", problem.obj), f"The {said} was knocked over.")
    offset = np.asarray(problem.offset_xy_m or (0.0, 0.0))
    return Finding(
        ("moved", problem.obj),
        f"The {said} was pushed {cm(float(np.linalg.norm(offset)))} cm "
        f"{DIRECTION_WORDS[direction_of(offset)]}.",
    )


def _not_done(said: str, progress: Progress | None) -> str:
    """How far a mechanism got, as a person watching it would say: degrees of a turn, centimeters
    of a slide."""
    if progress is None:
        return f"The {said} is not done yet: it has not come free."
    if progress.unit == "rad":
        reached = f"{max(np.degrees(progress.reached), 0.0):.0f}"
        amount = f"{reached} of the {np.degrees(progress.needed):.0f} degrees it needs"
        how = "it has turned"
    else:
        reached = f"{max(progress.reached * 100, 0.0):.1f}"
        amount = f"{reached} of the {progress.needed * 100:.1f} cm it needs"
        how = "it has moved"
    return f"The {said} is not {progress.done} yet: {how} {amount}."


def unique(findings: list[Finding]) -> list[Finding]:
    """Each topic once: its first finding."""
    seen: set[tuple[str, str]] = set()
    kept = []
    for finding in findings:
        if finding.topic not in seen:
            seen.add(finding.topic)
            kept.append(finding)
    return kept
