"""LMP-Adapt (the paper's "Reactive Adaptation"): motions that follow a moving target and are
re-shaped while they run. ``langmp.agent.adapt.agent.AdaptiveLMPAgent`` runs Algorithm 1 with
them; this package's root holds only its settings and records, so that light modules (the
policy spec) can name them."""

from langmp.agent.adapt.records import AdaptSummary, MotionAdaptation
from langmp.agent.adapt.settings import AdaptSettings, LatencyMode, parse_model_latency

__all__ = [
    "AdaptSettings",
    "AdaptSummary",
    "LatencyMode",
    "MotionAdaptation",
    "parse_model_latency",
]
