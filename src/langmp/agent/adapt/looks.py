"""LMP-Adapt's real-time looks in a process of their own, so the control loop never waits for one.

A render and perception hold Python's global lock for most of their 30-40 ms, so on a thread
they would still stall the 500 Hz loop. ``ProcessLooks`` captures what the camera sees on the
control thread (``langmp.robot.CapturingRobot``: a copy of the state, about 0.1 ms), and one
spawned process renders and perceives it, merged with the last look, while the arm moves on.
The process is started with the agent and warmed with a first look (its imports and its copy of
the world take a second or two), and shut down with the run.
"""

from __future__ import annotations

import multiprocessing
import pickle
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from langmp.agent.adapt.requests import Pending
from langmp.agent.config import AgentConfig
from langmp.agent.perceived import perceive_observation
from langmp.errors import LangmpError
from langmp.perception.pipeline import PerceptionConfig
from langmp.perception.scene import SceneState
from langmp.perception.tracker import without_vanished
from langmp.robot import CapturingRobot, Observation


class LooksUnavailableError(LangmpError):
    """The look process cannot take looks (it died, or the detector cannot be sent to it)."""


@dataclass(frozen=True)
class Look:
    """One look: the scene merged with the last one, the objects seen gone from it, the camera
    image and the robot's clock (s) when it was captured."""

    scene: SceneState
    gone: tuple[str, ...]
    image: NDArray[np.uint8] = field(repr=False)
    time_s: float


def take_look(
    captured: Callable[[], Observation], config: AgentConfig, last: SceneState | None
) -> Look:
    """Render ``captured`` and perceive it (in the look process)."""
    perceived = perceive_observation(captured(), config, config.perception, last)
    frame = perceived.observation.frames[config.camera]
    scene, gone = without_vanished(perceived.scene, frame)
    return Look(scene, gone, perceived.image, perceived.observation.time_s)


class ProcessLooks:
    """Looks through ``config.camera`` of ``robot``, each rendered and perceived by one spawned
    process; ``close`` ends it."""

    def __init__(
        self, robot: CapturingRobot, config: AgentConfig, perception: PerceptionConfig
    ) -> None:
        self.robot = robot
        self.config = replace(config, perception=perception)
        try:
            pickle.dumps(self.config)
        except Exception as error:  # a detector holding a client or a lock
            raise LooksUnavailableError(
                f"the detector cannot be sent to a look process ({error}); looks stay inline"
            ) from None
        try:
            self._pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
            self._pool.submit(take_look, self._capture(), self.config, None)  # warm it up
        except (OSError, RuntimeError, AssertionError) as error:  # no process can start here
            raise LooksUnavailableError(
                f"no look process could start ({error}); looks stay inline"
            ) from None

    def _capture(self) -> Callable[[], Observation]:
        return self.robot.capture_observation((self.config.camera,))

    def start(self, last: SceneState | None, now_s: float) -> Pending[Look]:
        """Capture now (on the calling thread) and have the process take the look."""
        try:
            future = self._pool.submit(take_look, self._capture(), self.config, last)
        except (BrokenProcessPool, RuntimeError) as error:
            raise LooksUnavailableError(f"the look process is gone ({error})") from None
        pending: Pending[Look] = Pending(now_s, None)

        def done(finished: Future[Look]) -> None:
            error = finished.exception()
            if error is None:
                pending._finish(finished.result(), None)
            else:
                pending._finish(None, LooksUnavailableError(f"a look failed: {error}"))

        future.add_done_callback(done)
        return pending

    def close(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
