"""Collision watch for checkers: who touched an object that nothing may touch ("no collisions").

``TouchWatch`` samples the simulator's active contacts (checker-only ground truth) after every
control tick and remembers each body that touched a watched object, other than what it rests on
(the table). After ``SimRobot.restore`` rewinds the scene, ``forget_after_now`` drops the touches
that happened in the rewound future, as Algorithm 1's reset undoes a refined attempt.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot

RESTING_ON = frozenset({"table", "world"})
"""Entities a watched object may touch: what it stands on."""


@dataclass(frozen=True)
class Touch:
    """``other`` started touching ``watched`` at simulated time ``time_s``."""

    time_s: float
    watched: str
    other: str


@dataclass
class TouchWatch:
    watched: tuple[str, ...]
    every_s: float = 0.002
    touches: list[Touch] = field(default_factory=list)
    _robot: GroundTruthRobot | None = field(default=None, repr=False)
    _seen: set[tuple[str, str, float]] = field(default_factory=set, repr=False)
    _last_contacts: object = field(default=None, repr=False)

    def attach(self, robot: GroundTruthRobot) -> None:
        self._robot = robot
        self.touches.clear()
        self._seen.clear()
        self._last_contacts = None
        if self.watched:
            robot.add_tick_listener(self._sample, self.every_s)

    def _sample(self, robot: GroundTruthRobot) -> None:
        contacts = robot.ground_truth_contacts()
        if contacts is self._last_contacts:
            return  # the robot hands back the same tuple while no contact starts or ends
        self._last_contacts = contacts
        for contact in contacts:
            pair, start_s = (contact.entity_a, contact.entity_b), contact.start_s
            for watched, other in (pair, pair[::-1]):
                if watched in self.watched and other not in RESTING_ON:
                    key = (watched, other, round(start_s, 9))
                    if key not in self._seen:
                        self._seen.add(key)
                        self.touches.append(Touch(start_s, watched, other))

    def forget_after_now(self) -> None:
        """Drop touches that started after the (just restored) simulated time."""
        if self._robot is None:
            return
        now = self._robot.ground_truth_time_s()
        self.touches = [t for t in self.touches if t.time_s <= now]
        self._seen = {k for k in self._seen if k[2] <= now}
        self._last_contacts = None

    def touched_by(self, watched: str) -> tuple[str, ...]:
        """Every entity that touched ``watched``, sorted."""
        return tuple(sorted({t.other for t in self.touches if t.watched == watched}))

    def summary(self, watched: str) -> str | None:
        """ "the bottle was touched by panda_hand, banana", or None if nothing touched it."""
        others = self.touched_by(watched)
        if not others:
            return None
        return f"the {watched} was touched by {', '.join(others)} (no collisions allowed)"
