"""Start-of-contact events from PyBullet's contact points, per entity (object, link, "table"),
and which of them the watchdog forbids (``ArmContacts``).

The same bookkeeping as ``langmp.sim.world.ContactRecorder``: contacts already active when a
recording window begins are background and not reported; each new pair is reported once, with
its start time and the largest normal force seen while it lasted.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from langmp.pybullet.panda import BASE_LINK, FINGER_LINKS, HAND_LINKS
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


@dataclass(frozen=True, eq=False)
class ArmContacts:
    """Names the entities of PyBullet's contact points (scene objects by name, ``"table"``, the
    URDF's link names) and picks the ones the watchdog forbids: a link (not the base, hand,
    flange or fingers) touching anything, or the hand or flange touching the table."""

    arm: int
    table: int
    links: Mapping[int, str]
    """The arm's link names by link index (-1: the base)."""
    entities: Mapping[int, str]
    """Every other body's entity name by body id (the table and the scene objects)."""
    forbidden_links: frozenset[int]
    """Links that must touch nothing (hand and flange may touch objects, fingers anything)."""
    hand_links: frozenset[int]

    @classmethod
    def of(
        cls, arm: int, table: int, links: Mapping[int, str], entities: Mapping[int, str]
    ) -> ArmContacts:
        forbidden = frozenset(
            j for j, name in links.items() if name not in (BASE_LINK, *HAND_LINKS, *FINGER_LINKS)
        )
        hand = frozenset(j for j, name in links.items() if name in HAND_LINKS)
        return cls(arm, table, links, entities, forbidden, hand)

    def entity_name(self, body: int, link: int) -> str:
        if body == self.arm:
            return self.links[link]
        return self.entities.get(body, f"body {body}")

    def forbidden_contacts(self, points: tuple[tuple, ...]) -> set[Pair]:
        """The (arm part, other entity) pairs among ``points`` that must not touch."""
        pairs = set()
        for point in points:
            for own, other in ((1, 2), (2, 1)):
                body, link, other_body = point[own], point[own + 2], point[other]
                if body != self.arm or other_body == self.arm:
                    continue
                if link in self.forbidden_links or (
                    link in self.hand_links and other_body == self.table
                ):
                    pairs.add((self.links[link], self.entity_name(other_body, point[other + 2])))
        return pairs

    def contact_forces(self, points: tuple[tuple, ...]) -> dict[Pair, float]:
        """The largest normal force (N) among ``points`` per sorted pair of entities."""
        forces: dict[Pair, float] = {}
        for point in points:
            a = self.entity_name(point[1], point[3])
            b = self.entity_name(point[2], point[4])
            if a == b:
                continue
            pair = (a, b) if a < b else (b, a)
            forces[pair] = max(forces.get(pair, 0.0), float(point[9]))
        return forces
