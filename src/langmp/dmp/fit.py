"""Least-squares DMP weights that reproduce a desired path (imitation).

The rollout is affine in the weights, so the fit is a linear least-squares problem on the same
response matrices the rollout uses; bounds are respected with a bounded solver when needed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import lsq_linear

from langmp.arrays import FloatArray
from langmp.dmp.basis import BasisKind
from langmp.dmp.config import DMPConfig
from langmp.dmp.discretize import response_matrices
from langmp.errors import InvalidInputError


@dataclass(frozen=True)
class FitResult:
    """Fitted weights (D, n_basis) and the residual per DoF in the DoF's unit."""

    weights: FloatArray = field(repr=False)
    start: FloatArray = field(repr=False)
    goal: FloatArray = field(repr=False)
    residual_rms: FloatArray = field(repr=False)
    residual_max: FloatArray = field(repr=False)


def fit_weights(
    path: ArrayLike,
    config: DMPConfig = DMPConfig(),
    *,
    weight_bound: ArrayLike = np.inf,
    regularization: float = 1e-6,
) -> FitResult:
    """Fit weights so the DMP follows ``path`` (n, D), sampled uniformly over ``[0, T]``.

    The start and goal are the path's first and last samples; the fit needs no T because the
    dynamics are time-free in normalized time. ``regularization`` is a ridge term on the weights
    (in squared DoF units) that keeps redundant bases small.
    """
    y = np.asarray(path, dtype=np.float64)
    if y.ndim != 2 or y.shape[0] < config.n_basis:
        raise InvalidInputError(
            f"path must have shape (n, D) with n >= n_basis = {config.n_basis}, got {y.shape}"
        )
    if not np.all(np.isfinite(y)):
        raise InvalidInputError("path contains NaN or inf")
    n, n_dofs = y.shape
    start, goal = y[0], y[-1]
    matrices = response_matrices(config, BasisKind.GAUSSIAN, n, 1.0 / (n - 1))
    design = matrices.weight_position
    free = matrices.position_map[-3]
    bounds = np.broadcast_to(np.asarray(weight_bound, dtype=np.float64), (n_dofs,))
    ridge = np.sqrt(regularization) * np.eye(config.n_basis)
    stacked = np.vstack((design, ridge))
    weights = np.empty((n_dofs, config.n_basis))
    for dof in range(n_dofs):
        target = y[:, dof] - goal[dof] - (start[dof] - goal[dof]) * free
        rhs = np.concatenate((target, np.zeros(config.n_basis)))
        solution = np.linalg.lstsq(stacked, rhs, rcond=None)[0]
        if np.any(np.abs(solution) > bounds[dof]):
            solution = lsq_linear(stacked, rhs, bounds=(-bounds[dof], bounds[dof])).x
        weights[dof] = solution
    fitted = weights @ design.T + goal[:, None] + (start - goal)[:, None] * free[None, :]
    residual = y - fitted.T
    return FitResult(
        weights=weights,
        start=start,
        goal=goal,
        residual_rms=np.sqrt(np.mean(residual**2, axis=0)),
        residual_max=np.max(np.abs(residual), axis=0),
    )
