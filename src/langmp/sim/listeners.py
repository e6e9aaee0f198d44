"""The frame and tick listeners of a tabletop robot: who is called, with which camera's image,
every how many control ticks. ``SimRobot`` and ``PyBulletRobot`` keep theirs here and call
``notify`` after every control tick."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from langmp.errors import InvalidInputError
from langmp.ground_truth import TickListener
from langmp.robot import FrameListener


class Listeners:
    """Listeners by rate: ``every_s`` is rounded to whole control ticks of ``dt_s`` (one at
    least)."""

    def __init__(self, dt_s: float) -> None:
        self._dt_s = dt_s
        self._frames: list[tuple[FrameListener, str, int]] = []
        self._ticks: list[tuple[TickListener, int]] = []

    def add_frame(self, listener: FrameListener, camera: str, every_s: float) -> None:
        """Call ``listener`` with ``camera``'s RGB image every ``every_s`` (the robot checks that
        it has the camera)."""
        if not (np.isfinite(every_s) and every_s > 0):
            raise InvalidInputError(f"every_s must be > 0, got {every_s}")
        self._frames.append((listener, camera, max(1, round(every_s / self._dt_s))))

    def remove_frame(self, listener: FrameListener) -> None:
        # ``==``, not ``is``: a bound method is a new object each time it is looked up.
        self._frames = [entry for entry in self._frames if entry[0] != listener]

    def add_tick(self, listener: TickListener, every_s: float) -> None:
        self._ticks.append((listener, max(1, round(every_s / self._dt_s))))

    def remove_tick(self, listener: TickListener) -> None:
        self._ticks = [e for e in self._ticks if e[0] != listener]

    def notify(
        self, tick: int, render_rgb: Callable[[str], NDArray[np.uint8]], robot: object
    ) -> None:
        """After control tick ``tick``: the frame listeners due get ``render_rgb(camera)``, then
        the tick listeners due get ``robot``."""
        for listener, camera, every in self._frames:
            if tick % every == 0:
                listener(render_rgb(camera))
        for tick_listener, every in self._ticks:
            if tick % every == 0:
                tick_listener(robot)
