"""Model requests and looks that never block the control loop, and the clock that releases their
replies.

Each runs on its own daemon thread (one that never returns holds nothing up, not even the
interpreter's exit). ``Pending.released`` says whether the control loop may use the reply now:
with simulated latency, once ``latency_s`` of simulated time has passed since the request and
the reply exists; in real time, as soon as it exists. ``WallPacer`` keeps simulated time from
running ahead of the wall clock (real-time mode) and counts the ticks that fell behind it or
stalled.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Generic, TypeVar

T = TypeVar("T")


@dataclass
class Pending(Generic[T]):
    """One request in flight: sent at ``sent_s`` (simulated), released at ``sent_s +
    latency_s`` at the earliest (``latency_s`` None: when the reply arrives)."""

    sent_s: float
    latency_s: float | None
    _done: threading.Event = field(default_factory=threading.Event, repr=False)
    _reply: T | None = field(default=None, repr=False)
    _error: BaseException | None = field(default=None, repr=False)
    arrived_wall_s: float | None = None

    @property
    def arrived(self) -> bool:
        return self._done.is_set()

    def wait(self, timeout_s: float) -> bool:
        """Block until the reply arrives (never on the control loop); False on timeout."""
        return self._done.wait(timeout_s)

    def released(self, now_s: float) -> bool:
        if not self._done.is_set():
            return False
        return self.latency_s is None or now_s >= self.sent_s + self.latency_s - 1e-9

    def result(self) -> T:
        """The reply (re-raises the request's error); only once ``arrived``."""
        if self._error is not None:
            raise self._error
        assert self._reply is not None
        return self._reply

    def _finish(self, reply: T | None, error: BaseException | None) -> None:
        self._reply, self._error = reply, error
        self.arrived_wall_s = time.monotonic()
        self._done.set()


def submit(call: Callable[[], T], sent_s: float, latency_s: float | None) -> Pending[T]:
    """Run ``call`` on a daemon thread; the returned ``Pending`` holds its reply."""
    pending: Pending[T] = Pending(sent_s, latency_s)

    threading.Thread(
        target=_run, args=(call, pending), name="lmp-adapt-request", daemon=True
    ).start()
    return pending


def _run(call: Callable[[], T], pending: Pending[T]) -> None:
    try:
        reply = call()
    except BaseException as error:  # handed to the control loop, which records it
        pending._finish(None, error)
    else:
        pending._finish(reply, None)


class WallPacer:
    """Holds simulated time to the wall clock: ``tick(sim_s)`` sleeps until the wall clock has
    reached it (times ``scale`` wall seconds per simulated second).

    Three counts: ``late_ticks`` ran more than one control period behind that clock, for any
    reason (a slow machine, perception's renders); ``stalled_ticks`` took longer than one period
    of their own, not counting the ``sensing_s`` spent taking a camera frame; and
    ``perception_late_ticks`` spent more than a period on the control thread in perception (a
    look taken inline; a captured look costs a copy of the state). A control loop that waited
    for a model would stall; one that never waits does not.
    """

    def __init__(self, sim_start_s: float, period_s: float, scale: float = 1.0) -> None:
        self.sim_start_s = sim_start_s
        self.period_s = period_s * scale
        self.scale = scale
        self.wall_start_s = time.monotonic()
        self._last_s = self.wall_start_s
        self.late_ticks = 0
        self.stalled_ticks = 0
        self.perception_late_ticks = 0
        self.ticks = 0
        self.worst_lag_s = 0.0
        self.worst_tick_s = 0.0

    def tick(self, sim_s: float, sensing_s: float = 0.0) -> None:
        self.ticks += 1
        now = time.monotonic()
        own = now - self._last_s - sensing_s
        self.worst_tick_s = max(self.worst_tick_s, own)
        if own > self.period_s:
            self.stalled_ticks += 1
        if sensing_s > self.period_s:
            self.perception_late_ticks += 1
        due = self.wall_start_s + (sim_s - self.sim_start_s) * self.scale
        lag = now - due
        self.worst_lag_s = max(self.worst_lag_s, lag)
        if lag > self.period_s:
            self.late_ticks += 1
        elif lag < 0:
            time.sleep(-lag)
        self._last_s = time.monotonic()
