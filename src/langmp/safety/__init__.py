"""The safety envelope: checked before anything moves; refuse with a report, or clamp on request.

Pure functions of a ``CartesianTrajectory`` and a ``SafetyEnvelope`` (``envelope``), usable by
any robot. A ``Violation`` (``limits``) names the sample, its time, the ``Limit`` and by how
much it is exceeded; ``check`` finds them, ``report`` sums them up and ``advice`` words them for
a generator; ``clamp`` fits a refused trajectory into the envelope. The tracked path between
samples is in ``path``, the rates the positions imply in ``rates``.
"""

from langmp.safety.check import check_trajectory
from langmp.safety.clamp import admit_trajectory, clamp_trajectory, clip_to_workspace
from langmp.safety.envelope import (
    ArmReach,
    SafetyEnvelope,
    wrist_centers,
    wrist_reach_m,
    yaw_from_azimuth_rad,
)
from langmp.safety.limits import Limit, Violation
from langmp.safety.path import hermite_critical_poses
from langmp.safety.report import EnvelopeViolationError, SafetyReport

__all__ = [
    "ArmReach",
    "EnvelopeViolationError",
    "Limit",
    "SafetyEnvelope",
    "SafetyReport",
    "Violation",
    "admit_trajectory",
    "check_trajectory",
    "clamp_trajectory",
    "clip_to_workspace",
    "hermite_critical_poses",
    "wrist_centers",
    "wrist_reach_m",
    "yaw_from_azimuth_rad",
]
