"""What a generator can change so a refused motion passes, in plain words, per violated limit.

The goal offsets (dz, dyaw), the weights of a named DoF early, midway or late in the motion, or
the duration; one sentence per topic, for its worst violation. Limits a plan cannot change (where
the motion starts) are left out.
"""

from __future__ import annotations

from collections.abc import Iterable
from enum import Enum, auto
from typing import Final, assert_never

import numpy as np

from langmp.safety.limits import Limit, Violation

_SCALES_AS_SQUARE_ROOT: Final = frozenset(
    {
        Limit.ACCEL,
        Limit.YAW_ACCEL,
        Limit.ACCEL_BETWEEN,
        Limit.YAW_ACCEL_BETWEEN,
        Limit.ANGULAR_ACCEL_BETWEEN,
        Limit.VELOCITY_MISMATCH,
        Limit.YAW_RATE_MISMATCH,
    }
)
"""Limits a slower motion meets by the square root of its ratio to the bound: acceleration
scales with 1/T^2, a velocity mismatch with 1/T against a bound growing with T."""


class _Topic(Enum):
    """What one sentence of advice is about; the worst violation per topic gets it."""

    LOW = auto()
    HIGH = auto()
    X = auto()
    Y = auto()
    REACH = auto()
    WRIST = auto()
    TILT = auto()
    TURN = auto()
    GRIPPER = auto()
    SPEED = auto()


def safety_advice(worst: Iterable[Violation], span_s: tuple[float, float]) -> str:
    """The advice for the worst violation per limit (``SafetyReport.worst``) of a trajectory
    spanning ``span_s`` (first, last time), worst first."""
    advice: dict[_Topic, str] = {}
    for v in sorted(worst, key=_ratio, reverse=True):
        found = _advice(v, _phase(v.time_s, span_s))
        if found is not None:
            advice.setdefault(*found)
    if not advice:
        return "The robot could not start this motion where it is now; send it again."
    return "The motion was refused by the safety envelope. " + " ".join(advice.values())


def _phase(time_s: float, span_s: tuple[float, float]) -> tuple[str, float]:
    start, end = span_s
    fraction = (time_s - start) / (end - start) if end > start else 1.0
    word = "early" if fraction < 1 / 3 else "midway" if fraction < 2 / 3 else "late"
    return word, fraction


def _ratio(v: Violation) -> float:
    return abs(v.value / v.bound) if v.bound else v.excess


def _advice(v: Violation, phase: tuple[str, float]) -> tuple[_Topic, str] | None:
    """(topic, one sentence) for one violated limit, or None for limits the plan cannot
    change."""
    word, fraction = phase
    when = f"{word} in the motion (about {fraction:.0%} of the way)"
    at_goal = fraction > 0.9
    cm = max(1, int(np.ceil(v.excess * 100)))
    match v.limit:
        case Limit.START_OFFSET | Limit.START_YAW_OFFSET | Limit.START_ORIENTATION_OFFSET:
            return None
        case Limit.HEIGHT_ABOVE_TABLE:
            if at_goal:
                return (
                    _Topic.LOW,
                    f"The goal is {cm} cm too low: increase dz by at least {cm / 100:.2f} m.",
                )
            return _Topic.LOW, (
                f"The hand dips {cm} cm too low {when}: make the z weights there less negative "
                "(or larger), or increase dz."
            )
        case Limit.Z_MAX:
            return (
                _Topic.HIGH,
                f"The hand rises {cm} cm too high {when}: smaller z weights there, or a lower dz.",
            )
        case Limit.X_MIN | Limit.X_MAX:
            return _Topic.X, _leaves_workspace("x", cm, when)
        case Limit.Y_MIN | Limit.Y_MAX:
            return _Topic.Y, _leaves_workspace("y", cm, when)
        case Limit.REACH | Limit.WRIST_REACH:
            return _Topic.REACH, (
                f"The hand goes {cm} cm beyond the arm's reach {when}: smaller x and y weights "
                "that push away from the robot base; a lower dz helps far from the base."
            )
        case Limit.WRIST_YAW:
            return _Topic.WRIST, (
                f"The wrist would turn {v.excess:.1f} rad past its joint limit {when}: use "
                "smaller yaw weights (they turn the wrist on top of the goal's yaw), or a dyaw "
                "that turns less far from the gripper's yaw now."
            )
        case Limit.TILT:
            return _Topic.TILT, (
                f"The tool tilts {v.excess:.2f} rad past {v.bound:.2f} rad from pointing straight "
                f"down {when}: smaller rx and ry weights there, or a goal rotation closer to "
                "straight down."
            )
        case Limit.ANGULAR_SPEED_BETWEEN | Limit.ANGULAR_ACCEL_BETWEEN:
            return _Topic.TURN, (
                f"The tool rotates too fast {when}: increase duration_s about "
                f"{_slower_by(v):.1f} times, or smaller rx, ry, rz weights."
            )
        case Limit.GRIPPER:
            return (
                _Topic.GRIPPER,
                "The gripper weights add up beyond fully open or closed: smaller steps.",
            )
        case (
            Limit.YAW_RATE
            | Limit.YAW_ACCEL
            | Limit.YAW_RATE_BETWEEN
            | Limit.YAW_ACCEL_BETWEEN
            | Limit.YAW_RATE_MISMATCH
        ):
            return _Topic.TURN, (
                f"The wrist turns too fast {when}: increase duration_s about "
                f"{_slower_by(v):.1f} times, or smaller yaw weights and dyaw."
            )
        case (
            Limit.SPEED
            | Limit.ACCEL
            | Limit.SPEED_BETWEEN
            | Limit.ACCEL_BETWEEN
            | Limit.VELOCITY_MISMATCH
        ):
            return _Topic.SPEED, (
                f"The hand moves too fast {when}: increase duration_s about "
                f"{_slower_by(v):.1f} times, or smaller x, y and z weights."
            )
    assert_never(v.limit)


def _leaves_workspace(dof: str, cm: int, when: str) -> str:
    return f"The hand leaves the workspace in {dof} by {cm} cm {when}: smaller {dof} weights."


def _slower_by(v: Violation) -> float:
    """How much longer the motion must take (``_SCALES_AS_SQUARE_ROOT``)."""
    ratio = v.value / v.bound if v.bound > 0 else 2.0
    root = v.limit in _SCALES_AS_SQUARE_ROOT
    return float(np.ceil(10 * max(1.1, np.sqrt(ratio) if root else ratio)) / 10)
