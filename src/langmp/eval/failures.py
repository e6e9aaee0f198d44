"""Failure modes: each failed episode gets one of the paper's five, by rules over its records.

The evidence (``EpisodeEvidence``) is read from the run folder and the episode's ground truth:
what perception reported at the first look (``scene.json``) against the true poses, the
subtasks the decomposer proposed, each subtask's last attempt (its goal object, where the
motion ended, its contacts) and the checker's verdict and metrics. ``assign_failure`` applies
``RULES`` in order and returns the first that matches, with the reason, so a person can audit
every assignment in ``summary.json``. A run stopped by one of Algorithm 1's bounds (``stopped_by``)
is "other", by the rule that names the bound: only a perception error comes before it, since a
planner misled by perception may go round in circles.
"""

from __future__ import annotations

import enum
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Final

import numpy as np

from langmp.run.evidence import EpisodeEvidence

PERCEPTION_TOLERANCE_M: Final = 0.03
"""A task object seen further than this (horizontally) from its true position is a perception
error: farther than a grasp can absorb (half the 8 cm gripper opening, less a margin)."""
MISS_TOLERANCE_M: Final = 0.05
"""A subtask's motion that ends further than this from its goal object missed its target."""
NOT_COLLISIONS: Final = frozenset({"table", "world"})
"""What an object may touch without it being a collision: what it stands on."""


class FailureMode(enum.Enum):
    """The paper's five failure categories."""

    PERCEPTION = "perception"
    TASK_PLANNING = "task planning"
    DMP_GENERATION = "DMP weight generation"
    EXECUTION = "execution or collision"
    OTHER = "other"


@dataclass(frozen=True)
class FailureAssignment:
    """The mode of a failed episode, the rule that assigned it and what it saw."""

    mode: FailureMode
    rule: str
    reason: str


def _distance_m(a: tuple[float, float], b: tuple[float, float]) -> float:
    return float(np.hypot(a[0] - b[0], a[1] - b[1]))


def _mentions(text: str, word: str) -> bool:
    return re.search(rf"(?<![\w-]){re.escape(word)}(?![\w-])", text) is not None


def _named_objects(e: EpisodeEvidence, text: str, objects: tuple[str, ...]) -> set[str]:
    """The ``objects`` that ``text`` names, by name or by label."""
    return {o for o in objects if _mentions(text, o) or _mentions(text, e.labels.get(o, o))}


def _goal_distance_m(e: EpisodeEvidence, goal: str, xy: tuple[float, float]) -> float | None:
    """From ``xy`` to the nearest object called ``goal`` (by name, else by label)."""
    named = [n for n in e.true_xy_m if n == goal] or [
        n for n in e.true_xy_m if e.labels.get(n) == goal
    ]
    return min((_distance_m(xy, e.true_xy_m[n]) for n in named), default=None)


def bound_rule(e: EpisodeEvidence) -> str | None:
    if e.stopped_by is not None:
        return f"the run hit the bound {e.stopped_by}: {e.error}"
    return None


def perception_rule(e: EpisodeEvidence) -> str | None:
    for name in e.task_objects:
        if name not in e.seen_xy_m:
            return f"the {name} was not in the first scene description"
        if name in e.true_xy_m:
            error_m = _distance_m(e.seen_xy_m[name], e.true_xy_m[name])
            if error_m > PERCEPTION_TOLERANCE_M:
                return (
                    f"the {name} was seen {error_m:.3f} m from its true position "
                    f"(> {PERCEPTION_TOLERANCE_M} m)"
                )
    return None


def planning_rule(e: EpisodeEvidence) -> str | None:
    others = tuple(o for o in e.scene_objects if o not in e.task_objects)
    for subtask in e.subtasks:
        wrong = _named_objects(e, subtask, others)
        if wrong and not _named_objects(e, subtask, e.task_objects):
            return f"subtask {subtask!r} names {', '.join(sorted(wrong))}, not a task object"
    named = set().union(*(_named_objects(e, s, e.task_objects) for s in e.subtasks))
    if e.finished and named != set(e.task_objects):
        missing = sorted(set(e.task_objects) - named)
        return f"the task was declared done with no subtask on {', '.join(missing)}"
    return None


def collision_rule(e: EpisodeEvidence) -> str | None:
    others = {o for o in e.scene_objects if o not in e.task_objects}
    for attempt in e.attempts:
        for a, b in attempt.contacts:
            for hit, by in ((a, b), (b, a)):
                if hit in others and by not in NOT_COLLISIONS:
                    return f"{by} touched the {hit} during {attempt.subtask!r}"
    touched = sorted(
        k.removesuffix("_touches")
        for k, v in e.check_metrics.items()
        if k.endswith("_touches") and v > 0
    )
    if touched:
        return f"the checker saw {', '.join(touched)} touched"
    return None


def generation_rule(e: EpisodeEvidence) -> str | None:
    for attempt in e.attempts:
        if attempt.unsafe:
            return f"the safety check refused every motion for {attempt.subtask!r}"
    for attempt in e.attempts:
        if attempt.end_xy_m is None:
            continue
        miss_m = _goal_distance_m(e, attempt.goal_object, attempt.end_xy_m)
        if miss_m is not None and miss_m > MISS_TOLERANCE_M:
            return (
                f"the motion for {attempt.subtask!r} ended {miss_m:.3f} m from the "
                f"{attempt.goal_object} (> {MISS_TOLERANCE_M} m)"
            )
    return None


def execution_rule(e: EpisodeEvidence) -> str | None:
    if e.finished and e.success is False:
        return f"every motion reached its target, yet the check failed: {e.check}"
    return None


def other_rule(e: EpisodeEvidence) -> str | None:
    if e.error is not None:
        return f"the run stopped on an error: {e.error}"
    if not e.finished:
        return "the run ended before the decomposer said done"
    return f"none of the rules above matched: {e.check}"


@dataclass(frozen=True)
class Rule:
    name: str
    mode: FailureMode
    statement: str
    applies: Callable[[EpisodeEvidence], str | None]


RULES: Final = (
    Rule(
        "perception",
        FailureMode.PERCEPTION,
        f"a task object was missing from the first scene description, or seen more than "
        f"{PERCEPTION_TOLERANCE_M} m from its true position",
        perception_rule,
    ),
    Rule(
        "bound",
        FailureMode.OTHER,
        "the run did not end by itself: it hit one of Algorithm 1's bounds (max_subtasks, "
        "max_attempts_total, max_model_requests, max_exhaustions_per_subtask)",
        bound_rule,
    ),
    Rule(
        "wrong-object-subtask",
        FailureMode.TASK_PLANNING,
        "a subtask names only objects the task is not about, or the task was declared done "
        "before every task object had a subtask",
        planning_rule,
    ),
    Rule(
        "collision",
        FailureMode.EXECUTION,
        "the arm or what it held touched an object the task is not about (contacts in the "
        "attempts' records, or touches the checker saw)",
        collision_rule,
    ),
    Rule(
        "missed-target",
        FailureMode.DMP_GENERATION,
        f"the safety check refused every motion of a subtask, or a subtask's last motion ended "
        f"more than {MISS_TOLERANCE_M} m from its goal object",
        generation_rule,
    ),
    Rule(
        "execution",
        FailureMode.EXECUTION,
        "the run finished, every motion reached its target, and the check still failed "
        "(slipped, dropped, not wiped)",
        execution_rule,
    ),
    Rule(
        "other",
        FailureMode.OTHER,
        "anything else: the run stopped on an error (a provider, a planner that gave up) or "
        "before the decomposer said done",
        other_rule,
    ),
)


def assign_failure(evidence: EpisodeEvidence) -> FailureAssignment | None:
    """The failure mode of a failed episode (None if it succeeded): the first rule that applies."""
    if evidence.success:
        return None
    for rule in RULES:
        reason = rule.applies(evidence)
        if reason is not None:
            return FailureAssignment(rule.mode, rule.name, reason)
    raise AssertionError("the last rule always applies")  # pragma: no cover
