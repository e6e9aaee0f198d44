"""Exact discretization of the DMP's linear transformation system.

In normalized time ``tt = t / T`` and with the error ``e = xi - g``, every DoF obeys
``e'' = -alpha beta e - alpha e' + alpha beta phi(tt)``, where ``'`` is ``d/dtt`` and ``phi`` is the
forcing in the DoF's own unit. The system is linear and T-free, so with ``phi`` held over each
step (sampled at the step's midpoint) one step is an exact matrix exponential, and a whole
trajectory is affine in (weights, start, start velocity, goal). The response matrices below hold
that affine map for a sample grid; they are computed once per grid and cached.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.linalg import expm

from langmp.arrays import FloatArray
from langmp.dmp.basis import BasisKind, forcing_matrix
from langmp.dmp.config import DMPConfig


def system_matrices(config: DMPConfig) -> tuple[FloatArray, FloatArray]:
    """Continuous-time (A, b) of the state ``[e, de/dtt]`` driven by the forcing ``phi``."""
    ab = config.alpha * config.beta_value
    a = np.array([[0.0, 1.0], [-ab, -config.alpha]])
    b = np.array([0.0, ab])
    return a, b


@lru_cache(maxsize=256)
def step_transition(config: DMPConfig, dtt: float) -> tuple[FloatArray, FloatArray]:
    """Exact one-step (Phi, Gamma) for a phase step ``dtt`` with the forcing held constant."""
    a, b = system_matrices(config)
    augmented = np.zeros((3, 3))
    augmented[:2, :2] = a
    augmented[:2, 2] = b
    exponential = expm(augmented * dtt)
    return exponential[:2, :2], exponential[:2, 2]


@dataclass(frozen=True)
class ResponseMatrices:
    """Affine map from DMP parameters to sampled trajectories, on a fixed grid of ``n`` samples.

    ``position_map`` has ``n_basis + 3`` rows: one per weight, then the initial error ``e_0``,
    the initial ``de/dtt``, and the goal (a row of ones). So for parameters
    ``p = [w, e_0, de_0, g]`` the sampled positions are ``p @ position_map``: one matrix product
    for any batch. ``velocity_map`` is the same for ``de/dtt`` without the goal row. ``forcing``
    (n, n_basis) is the forcing matrix at the sample instants, for accelerations.
    """

    tt: FloatArray = field(repr=False)
    position_map: FloatArray = field(repr=False)
    velocity_map: FloatArray = field(repr=False)
    forcing: FloatArray = field(repr=False)

    @property
    def weight_position(self) -> FloatArray:
        """Unit-weight position responses, shape (n, n_basis)."""
        return self.position_map[:-3].T


@lru_cache(maxsize=64)
def response_matrices(
    config: DMPConfig, kind: BasisKind, n_samples: int, dtt: float
) -> ResponseMatrices:
    """Integrate the unit responses once; every rollout on this grid is then a matrix product."""
    phi, gamma = step_transition(config, dtt)
    tt = np.arange(n_samples, dtype=np.float64) * dtt
    forcing_mid = forcing_matrix(tt[:-1] + 0.5 * dtt, config, kind)
    n_columns = config.n_basis + 2
    state = np.zeros((2, n_columns))
    state[:, config.n_basis :] = np.eye(2)
    history = np.empty((n_samples, 2, n_columns))
    history[0] = state
    drive = np.zeros(n_columns)
    for k in range(n_samples - 1):
        drive[: config.n_basis] = forcing_mid[k]
        state = phi @ state + np.outer(gamma, drive)
        history[k + 1] = state
    position_map = np.vstack((history[:, 0, :].T, np.ones((1, n_samples))))
    velocity_map = np.ascontiguousarray(history[:, 1, :].T)
    matrices = ResponseMatrices(tt, position_map, velocity_map, forcing_matrix(tt, config, kind))
    for array in (tt, position_map, velocity_map, matrices.forcing):
        array.flags.writeable = False
    return matrices
