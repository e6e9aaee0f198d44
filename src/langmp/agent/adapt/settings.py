"""LMP-Adapt's switches: how model latency is handled, how often the target is looked at, and
whether the shape is re-generated while the arm moves."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from langmp.errors import InvalidInputError


class LatencyMode(enum.Enum):
    """How a re-generation reply's latency meets the simulated arm.

    The simulator runs faster than the wall clock, so a reply's wall latency alone would look
    shorter to the arm than it is. ``SIMULATED`` releases each reply ``model_latency_s`` of
    simulated time after its request (deterministic; later if the reply itself is later);
    ``REAL_TIME`` paces the simulator to the wall clock, so the arm lives the reply's real
    latency.
    """

    SIMULATED = "simulated"
    REAL_TIME = "real-time"


@dataclass(frozen=True)
class AdaptSettings:
    """``model_latency_s`` None means real time (``LatencyMode.REAL_TIME``). ``tracking_rate_hz``
    is how often (simulated time) perception looks for the target; ``regenerate`` asks the
    generator again while a subtask runs (dynamic obstacles); ``goal_deadband_m`` is the least
    change of the filtered goal that replaces the running motion."""

    model_latency_s: float | None = 1.0
    tracking_rate_hz: float = 20.0
    regenerate: bool = True
    goal_deadband_m: float = 0.003
    wall_s_per_sim_s: float = 1.0
    """Real time only: wall seconds per simulated second (1: the wall clock; more slows the
    simulator further, so a machine slower than real time can still measure tick timing)."""

    def __post_init__(self) -> None:
        latency = self.model_latency_s
        if latency is not None and not (math.isfinite(latency) and latency >= 0):
            raise InvalidInputError(
                f"--model-latency must be >= 0 seconds (or 'real' for real time), got {latency}"
            )
        if not (math.isfinite(self.tracking_rate_hz) and self.tracking_rate_hz >= 20.0):
            raise InvalidInputError(
                f"tracking_rate_hz must be at least 20 Hz, got {self.tracking_rate_hz}"
            )
        if not (math.isfinite(self.wall_s_per_sim_s) and self.wall_s_per_sim_s >= 1.0):
            raise InvalidInputError(f"wall_s_per_sim_s must be >= 1, got {self.wall_s_per_sim_s}")
        if not self.goal_deadband_m >= 0:
            raise InvalidInputError(f"goal_deadband_m must be >= 0, got {self.goal_deadband_m}")

    @property
    def mode(self) -> LatencyMode:
        return LatencyMode.REAL_TIME if self.model_latency_s is None else LatencyMode.SIMULATED

    def describe(self) -> str:
        latency = (
            "real time (simulator paced to the wall clock)"
            if self.model_latency_s is None
            else f"simulated latency {self.model_latency_s:g} s"
        )
        regen = "re-generation on" if self.regenerate else "goal tracking only"
        return f"{latency}; tracking at {self.tracking_rate_hz:g} Hz; {regen}"


def parse_model_latency(text: str) -> float | None:
    """``--model-latency``: seconds of simulated latency, or ``real`` for real-time pacing."""
    cleaned = text.strip().lower()
    if cleaned in ("real", "real-time", "realtime"):
        return None
    try:
        value = float(cleaned)
    except ValueError:
        raise InvalidInputError(
            f"--model-latency {text!r}: give seconds (e.g. 3.0) or 'real'"
        ) from None
    AdaptSettings(model_latency_s=value)
    return value


def default_model_latency(generator_model: str | None) -> float | None:
    """Without ``--model-latency``: 1 s of simulated latency for the rule-based planner,
    ``replay:`` and ``manual:`` (no real latency to live), real time for a live model."""
    if generator_model is None or generator_model.startswith(("replay:", "manual:")):
        return 1.0
    return None
