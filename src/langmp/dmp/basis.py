"""Phase and basis functions of the forcing term, as pure functions of normalized time.

Normalized time ``tt = t / T`` runs from 0 to 1 over the shaped part of the motion. Two kinds of
basis exist: the paper's normalized Gaussians for x, y, z and yaw, and unit steps for the
gripper, whose command should switch at one instant rather than bend smoothly.
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np

from langmp.arrays import FloatArray
from langmp.dmp.config import DMPConfig


class BasisKind(StrEnum):
    GAUSSIAN = "gaussian"
    """Normalized Gaussians gated by the phase; the DoF converges to its goal."""
    STEP = "step"
    """Unit steps, not gated; the DoF settles at start + sum of the weights (the gripper)."""


def basis_centers(config: DMPConfig) -> FloatArray:
    """Centers ``c_i`` uniform on [0, 1], inclusive, in normalized time."""
    return np.linspace(0.0, 1.0, config.n_basis)


def gated_phase(tt: FloatArray, gamma: float) -> FloatArray:
    """The paper's phase ``exp(-gamma tt^3)``, shifted and rescaled to reach exactly 0 at tt = 1.

    The paper clamps ``tt`` at 1, so its ``z(T) = exp(-gamma)`` never vanishes and the forcing
    keeps pushing the trajectory off the goal forever. Subtracting ``exp(-gamma)`` and dividing by
    ``1 - exp(-gamma)`` keeps z(0) = 1 and the shape of the decay, and switches the forcing
    off for good at ``t = T``; from then on the spring converges to g exactly.
    """
    floor = np.exp(-gamma)
    clamped = np.clip(tt, 0.0, 1.0)
    return (np.exp(-gamma * clamped**3) - floor) / (1.0 - floor)


def gaussian_activations(tt: FloatArray, config: DMPConfig) -> FloatArray:
    """Unnormalized Gaussian activations ``psi_i(tt)``, shape (len(tt), n_basis)."""
    clamped = np.clip(np.asarray(tt, dtype=np.float64), 0.0, 1.0)
    return np.exp(-config.h * (clamped[:, None] - basis_centers(config)[None, :]) ** 2)


def step_activations(tt: FloatArray, config: DMPConfig) -> FloatArray:
    """Unit steps ``H(tt - c_i)``, shape (len(tt), n_basis); step i switches on at ``c_i``."""
    return (np.asarray(tt, dtype=np.float64)[:, None] >= basis_centers(config)[None, :]).astype(
        np.float64
    )


def forcing_matrix(tt: FloatArray, config: DMPConfig, kind: BasisKind) -> FloatArray:
    """Map from weights to the forcing term, in units of the DoF, shape (len(tt), n_basis).

    The forcing ``f`` of the ODE equals ``alpha * beta`` times this matrix applied to the weights,
    so a weight is measured in the DoF's own unit (meters, radians, closure): it displaces the
    spring's virtual goal by that much while its basis is active.
    """
    tt = np.asarray(tt, dtype=np.float64)
    if kind is BasisKind.STEP:
        return step_activations(tt, config)
    psi = gaussian_activations(tt, config)
    return gated_phase(tt, config.gamma)[:, None] * psi / psi.sum(axis=1, keepdims=True)
