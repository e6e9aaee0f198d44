"""Start-of-contact events from PyBullet's contact points, per entity (object, link, "table").

The same bookkeeping as ``langmp.sim.world.ContactRecorder``: contacts already active when a
recording window begins are background and not reported; each new pair is reported once, with
its start time and the largest normal force seen while it lasted.
"""

from __future__ import annotations

from collections.abc import Mapping

from langmp.robot import ContactEvent

Pair = tuple[str, str]
ContactState = tuple[tuple[Pair, float, float], ...]
"""(pair, start_s, peak_force_n) per active pair; a peak of -1 marks background."""


class ContactLog:
    def __init__(self) -> None:
        self._active: dict[Pair, tuple[float, float]] = {}
        self._events: list[ContactEvent] = []

    def update(self, forces_n: Mapping[Pair, float], time_s: float) -> None:
        """Record one physics step's contacts: the largest normal force per sorted pair."""
        for pair, force in forces_n.items():
            start, peak = self._active.get(pair, (time_s, 0.0))
            self._active[pair] = (start, peak if peak < 0 else max(peak, force))
        for pair in [p for p in self._active if p not in forces_n]:
            start, peak = self._active.pop(pair)
            if peak >= 0:
                self._events.append(ContactEvent(start, pair[0], pair[1], peak))

    def begin(self) -> None:
        self._events.clear()
        self._active = {p: (s, -1.0) for p, (s, _) in self._active.items()}

    def end(self) -> tuple[ContactEvent, ...]:
        """Events since ``begin``, including contacts still active, by start time."""
        events = self._events + [
            ContactEvent(s, p[0], p[1], peak) for p, (s, peak) in self._active.items() if peak >= 0
        ]
        self._events = []
        return tuple(sorted(events, key=lambda e: (e.time_s, e.body_a, e.body_b)))

    def state(self) -> ContactState:
        return tuple((p, s, peak) for p, (s, peak) in sorted(self._active.items()))

    def set_state(self, state: ContactState) -> None:
        self._active = {p: (s, peak) for p, s, peak in state}
        self._events = []
