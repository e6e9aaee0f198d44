"""What the rule-based planner understands of a judge's feedback r: a few phrases, no more.

``interpret_feedback`` reads every refinement given on the current subtask (oldest first) and
sums the corrections of the phrases it recognizes. It is a rule-based planner, not a language
model: anything else is "not understood", and each such round falls back to the generic retry
(grasp a little lower, clear obstacles a little higher). What it understood is reported in the
plan's reason, so a run shows which words had an effect.

Phrases (case-insensitive; "left" is +y, "right" -y, "forward"/"away" +x, "back"/"closer" -x,
the robot's own directions as in the instruction grammar):

- height: "too high", "not low enough", "go/grasp/place lower" -> the working height (grasp,
  release, contact) ``HEIGHT_STEP_M`` lower; "too low", "not high enough", "higher", "hit/touched
  the table" -> that much higher;
- overshoot: "too far (to the) left", "too much to the left", "missed (it) to the left", "on the
  left of it" -> the release/contact point ``SHIFT_STEP_M`` to the right (and so on for the
  other directions);
- request: "more to the left", "further left", "move/shift/place/put it (a bit) (to the) left"
  -> ``SHIFT_STEP_M`` to the left;
- "by N cm" / "N mm" in the same sentence replaces the default step;
- collisions: "collided with / hit / bumped (into) / knocked (over) / touched / ran into the X"
  -> ``CLEARANCE_STEP_M`` more clearance over everything on the route (the table: higher).

Lateral shifts move where the planner releases, wipes or draws; the DMP goal itself stays
anchored at the object (g = p + [0, 0, dz]), so a grasp, which ends at its goal, cannot shift.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray

from langmp.policy.rule_based.grammar.lexicon import DIRECTIONS, SURFACES
from langmp.policy.subtask import Direction

HEIGHT_STEP_M: Final = 0.008
SHIFT_STEP_M: Final = 0.02
CLEARANCE_STEP_M: Final = 0.04
MAX_SHIFT_M: Final = 0.10
"""Largest stated correction honored (a typo like "by 2 m" must not throw the arm)."""

_DIRECTIONS: Final = {**DIRECTIONS, "closer": Direction.BACK}
_DIR = r"(left|right|forwards?|away|backwards?|back|closer)"


_OVERSHOOT = (
    re.compile(rf"\btoo (?:far |much )?(?:to (?:the )?|towards? (?:the )?)?{_DIR}\b"),
    re.compile(rf"\bmissed(?: (?:it|the [a-z]+))? (?:to|on|towards) the {_DIR}\b"),
    re.compile(rf"\b(?:landed |ended up |is |was )?(?:on|to) the {_DIR} of (?:it|the target)\b"),
)
_REQUEST = (
    re.compile(rf"\b(?:more|further|farther) (?:to (?:the )?|towards? (?:the )?)?{_DIR}\b"),
    re.compile(
        rf"\b(?:move|shift|go|place|put|drop|release)(?: it| them)?"
        rf"(?: a (?:bit|little)| slightly| some)?(?: more)? (?:to (?:the )?|towards? (?:the )?)?"
        rf"{_DIR}\b"
    ),
)
_DOWN = re.compile(
    r"\b(?:too high|not low enough|too far up|(?:go|grasp|grab|place|put|release|reach|move)"
    r"(?: it)?(?: a (?:bit|little)| slightly)? (?:lower|down|deeper))\b"
)
_UP = re.compile(
    r"\b(?:too low|not high enough|too deep|(?:go|grasp|grab|place|put|release|lift|move)"
    r"(?: it)?(?: a (?:bit|little)| slightly)? (?:higher|up))\b"
)
_COLLISION = re.compile(
    r"\b(?:collided with|collision with|crashed into|ran into|bumped(?: into)?|knocked(?: over)?"
    r"|hit|touched|struck)(?: the| a| an)? ([a-z][a-z ]*?)(?=$|[,.;!?]| and | but | while | when "
    r"| so | on | with )"
)
_AMOUNT = re.compile(r"\bby (?:about |roughly )?(\d+(?:\.\d+)?) ?(cm|mm|m)\b")
_UNIT_M: Final = {"cm": 0.01, "mm": 0.001, "m": 1.0}


@dataclass(frozen=True)
class Correction:
    """The planner's changes for the next attempt, summed over the feedback so far.

    ``dz_m`` moves the working height (grasp, release or contact) up; ``shift_xy_m`` moves the
    release/contact point in the base frame; ``clearance_m`` is added above everything on the
    route; ``generic_rounds`` counts feedback it did not understand (each one a generic retry);
    ``understood`` lists "phrase -> effect" for the plan's reason.
    """

    dz_m: float = 0.0
    shift_xy_m: tuple[float, float] = (0.0, 0.0)
    clearance_m: float = 0.0
    generic_rounds: int = 0
    understood: tuple[str, ...] = ()

    @property
    def shift(self) -> NDArray[np.float64]:
        return np.asarray(self.shift_xy_m, dtype=np.float64)

    def note(self) -> str:
        parts = list(self.understood)
        if self.generic_rounds:
            parts.append(f"{self.generic_rounds} feedback not understood -> generic retry")
        return "; ".join(parts)


def _amount(sentence: str, default_m: float) -> float:
    found = _AMOUNT.search(sentence)
    if found is None:
        return default_m
    return min(MAX_SHIFT_M, float(found.group(1)) * _UNIT_M[found.group(2)])


def _sentences(text: str) -> list[str]:
    return [s.strip() for s in re.split(r"[.;!?\n]+", text.lower()) if s.strip()]


def _interpret_one(text: str) -> tuple[float, NDArray[np.float64], float, list[str]]:
    dz, shift, clearance, understood = 0.0, np.zeros(2), 0.0, []
    for sentence in _sentences(text):
        rest = sentence
        for pattern in _OVERSHOOT:
            for found in pattern.finditer(rest):
                step = _amount(sentence, SHIFT_STEP_M)
                shift -= _DIRECTIONS[found.group(1)].unit_xy * step
                understood.append(f"{found.group(0)!r} -> {step * 100:.0f} cm the other way")
            rest = pattern.sub(" ", rest)
        for pattern in _REQUEST:
            for found in pattern.finditer(rest):
                step = _amount(sentence, SHIFT_STEP_M)
                shift += _DIRECTIONS[found.group(1)].unit_xy * step
                understood.append(f"{found.group(0)!r} -> {step * 100:.0f} cm {found.group(1)}")
            rest = pattern.sub(" ", rest)
        for found in _COLLISION.finditer(rest):
            what = found.group(1).strip()
            if set(what.split()) & SURFACES:
                step = _amount(sentence, HEIGHT_STEP_M)
                dz += step
                understood.append(f"{found.group(0)!r} -> {step * 1000:.0f} mm higher")
            else:
                clearance += CLEARANCE_STEP_M
                understood.append(
                    f"{found.group(0)!r} -> {CLEARANCE_STEP_M * 100:.0f} cm more clearance"
                )
        rest = _COLLISION.sub(" ", rest)
        for pattern, sign, word in ((_DOWN, -1.0, "lower"), (_UP, 1.0, "higher")):
            for found in pattern.finditer(rest):
                step = _amount(sentence, HEIGHT_STEP_M)
                dz += sign * step
                understood.append(f"{found.group(0)!r} -> {step * 1000:.0f} mm {word}")
    return dz, shift, clearance, understood


def interpret_feedback(feedback: Sequence[str]) -> Correction:
    """The summed correction of every refinement in ``feedback`` (oldest first)."""
    dz, shift, clearance, generic = 0.0, np.zeros(2), 0.0, 0
    understood: list[str] = []
    for text in feedback:
        one_dz, one_shift, one_clearance, phrases = _interpret_one(text)
        if not phrases:
            generic += 1
            continue
        dz += one_dz
        shift += one_shift
        clearance += one_clearance
        understood.extend(phrases)
    norm = float(np.linalg.norm(shift))
    if norm > MAX_SHIFT_M:
        shift *= MAX_SHIFT_M / norm
    return Correction(
        dz_m=dz,
        shift_xy_m=(float(shift[0]), float(shift[1])),
        clearance_m=clearance,
        generic_rounds=generic,
        understood=tuple(understood),
    )


NO_CORRECTION: Final = Correction()
"""A first attempt: nothing to correct."""
