"""Closed-loop DMP integration, one control tick at a time.

The state (phase, position, velocity) belongs to the caller, so the goal can move and the weights
can be swapped between any two steps (moving targets, LMP-Adapt): the next step starts from the
measured position and velocity, which therefore never jump.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from langmp.arrays import FloatArray
from langmp.dmp.basis import BasisKind, forcing_matrix
from langmp.dmp.config import DMPConfig
from langmp.dmp.discretize import step_transition
from langmp.errors import InvalidInputError


@dataclass(frozen=True)
class DMPState:
    """Where a running DMP is: normalized time ``tt``, position (D,), velocity (D,) per second."""

    tt: float
    position: FloatArray = field(repr=False)
    velocity: FloatArray = field(repr=False)


def step(
    state: DMPState,
    weights: ArrayLike,
    goal: ArrayLike,
    duration_s: float,
    dt_s: float,
    config: DMPConfig = DMPConfig(),
    kind: BasisKind = BasisKind.GAUSSIAN,
) -> DMPState:
    """Advance every DoF by ``dt_s`` with the exact one-step map and the midpoint forcing.

    Identical, step for step, to ``rollout`` on the same grid when nothing changes in between.
    """
    w = np.asarray(weights, dtype=np.float64)
    g = np.asarray(goal, dtype=np.float64)
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(g))):
        raise InvalidInputError("weights and goal must be finite")
    if duration_s <= 0 or dt_s <= 0:
        raise InvalidInputError(f"duration_s and dt_s must be > 0, got {duration_s}, {dt_s}")
    dtt = dt_s / duration_s
    phi, gamma = step_transition(config, dtt)
    forcing = w @ forcing_matrix(np.array([state.tt + 0.5 * dtt]), config, kind)[0]
    error = state.position - g
    error_rate = state.velocity * duration_s
    next_error = phi[0, 0] * error + phi[0, 1] * error_rate + gamma[0] * forcing
    next_rate = phi[1, 0] * error + phi[1, 1] * error_rate + gamma[1] * forcing
    return DMPState(state.tt + dtt, next_error + g, next_rate / duration_s)
