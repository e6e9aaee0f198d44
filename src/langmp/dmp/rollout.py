"""Open-loop DMP rollouts, one or a batch, every DoF at once.

A rollout is one matrix product of the parameters against the cached response matrices of
``discretize``; it costs little more than writing the output.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from langmp.arrays import FloatArray
from langmp.dmp.basis import BasisKind
from langmp.dmp.config import DMPConfig
from langmp.dmp.discretize import response_matrices
from langmp.errors import InvalidInputError, WeightBoundsError


@dataclass(frozen=True)
class SampleGrid:
    """Uniform samples from t = 0 to the end of the settling tail.

    ``dtt`` is the step in normalized time; ``times_s = k * dtt * duration_s``.
    """

    duration_s: float
    n_samples: int
    dtt: float

    @property
    def times_s(self) -> FloatArray:
        return np.arange(self.n_samples, dtype=np.float64) * (self.dtt * self.duration_s)

    @property
    def dt_s(self) -> float:
        return self.dtt * self.duration_s


def sample_grid(
    duration_s: float,
    config: DMPConfig,
    *,
    n_samples: int | None = None,
    dt_s: float | None = None,
) -> SampleGrid:
    """Grid over ``[0, (1 + settle_fraction) T]``: either ``n_samples`` points or a fixed ``dt_s``.

    With ``dt_s`` the grid ends at the last whole step at or before the horizon, plus one more
    step if needed so the horizon is covered.
    """
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise InvalidInputError(f"duration_s (T) must be positive and finite, got {duration_s}")
    if (n_samples is None) == (dt_s is None):
        raise InvalidInputError("give exactly one of n_samples or dt_s")
    horizon = config.horizon_phase
    if n_samples is not None:
        if n_samples < 2:
            raise InvalidInputError(f"n_samples must be >= 2, got {n_samples}")
        return SampleGrid(duration_s, int(n_samples), horizon / (n_samples - 1))
    assert dt_s is not None
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise InvalidInputError(f"dt_s must be positive and finite, got {dt_s}")
    dtt = dt_s / duration_s
    steps = math.ceil(horizon / dtt - 1e-9)
    return SampleGrid(duration_s, max(steps, 1) + 1, dtt)


@dataclass(frozen=True)
class Rollout:
    """Sampled DMP trajectories of shape (..., n_dofs, n_samples), in the DoFs' own units.

    Velocities are per second and accelerations per second squared; both are exact derivatives
    of the piecewise-exact solution. They are None when not requested.
    """

    grid: SampleGrid
    positions: FloatArray = field(repr=False)
    velocities: FloatArray | None = field(default=None, repr=False)
    accelerations: FloatArray | None = field(default=None, repr=False)


def _as_finite(name: str, value: ArrayLike) -> FloatArray:
    array = np.asarray(value, dtype=np.float64)
    if not np.all(np.isfinite(array)):
        raise InvalidInputError(f"{name} contains NaN or inf: {array!r}")
    return array


def check_weights(weights: FloatArray, bound: ArrayLike) -> None:
    """Raise ``WeightBoundsError`` naming the first DoF and basis whose weight is out of bounds.

    ``bound`` is per DoF (broadcast against the DoF axis, the second to last of ``weights``).
    """
    limit = np.broadcast_to(np.asarray(bound, dtype=np.float64)[..., None], weights.shape)
    outside = np.abs(weights) > limit * (1 + 1e-12)
    if np.any(outside):
        index = tuple(int(i) for i in np.argwhere(outside)[0])
        raise WeightBoundsError(
            f"weight at index {index} is {weights[index]:.4g}; allowed range is "
            f"[-{limit[index]:.4g}, {limit[index]:.4g}] (weights are in the DoF's own unit)"
        )


def rollout(
    weights: ArrayLike,
    start: ArrayLike,
    goal: ArrayLike,
    duration_s: float,
    config: DMPConfig = DMPConfig(),
    *,
    n_samples: int | None = None,
    dt_s: float | None = None,
    start_velocity: ArrayLike | None = None,
    kind: BasisKind = BasisKind.GAUSSIAN,
    weight_bound: ArrayLike | None = None,
    derivatives: bool = False,
    out: FloatArray | None = None,
) -> Rollout:
    """Roll out DMPs with ``weights`` (..., D, n_basis) from ``start`` to ``goal`` (..., D).

    Leading axes are a batch. ``start_velocity`` is per second (default zero). Weights are checked
    against ``weight_bound`` (per DoF) when it is given. For step bases the goal should equal the
    start: the DoF then settles at ``start + sum(weights)``. ``out``, a C-contiguous float64
    array of the positions' shape, receives the positions; reusing it across calls of a large
    batch saves the page faults of a fresh allocation.
    """
    w = _as_finite("weights", weights)
    if w.ndim < 2 or w.shape[-1] != config.n_basis:
        raise InvalidInputError(
            f"weights must have shape (..., n_dofs, {config.n_basis}), got {w.shape}"
        )
    batch_shape = w.shape[:-1]
    x0 = _as_finite("start", start)
    g = _as_finite("goal", goal)
    v0 = (
        np.zeros(batch_shape)
        if start_velocity is None
        else _as_finite("start_velocity", start_velocity)
    )
    for name, array in (("start", x0), ("goal", g), ("start_velocity", v0)):
        if array.shape != batch_shape:
            raise InvalidInputError(f"{name} must have shape {batch_shape}, got {array.shape}")
    if weight_bound is not None:
        check_weights(w, weight_bound)
    grid = sample_grid(duration_s, config, n_samples=n_samples, dt_s=dt_s)
    matrices = response_matrices(config, kind, grid.n_samples, grid.dtt)
    parameters = np.concatenate(
        (w, (x0 - g)[..., None], (v0 * duration_s)[..., None], g[..., None]), axis=-1
    )
    flat = parameters.reshape(-1, parameters.shape[-1])
    shape = (*batch_shape, grid.n_samples)
    if out is not None and (
        out.shape != shape or out.dtype != np.float64 or not out.flags.c_contiguous
    ):
        raise InvalidInputError(f"out must be a C-contiguous float64 array of shape {shape}")
    target = None if out is None else out.reshape(-1, grid.n_samples)
    positions = np.matmul(flat, matrices.position_map, out=target).reshape(shape)
    if not derivatives:
        return Rollout(grid, positions)
    e_dot = flat[:, :-1] @ matrices.velocity_map
    ab = config.alpha * config.beta_value
    forcing = w.reshape(-1, config.n_basis) @ matrices.forcing.T
    error = positions.reshape(-1, grid.n_samples) - flat[:, -1:]
    e_ddot = -ab * error - config.alpha * e_dot + ab * forcing
    return Rollout(
        grid,
        positions,
        (e_dot / duration_s).reshape(positions.shape),
        (e_ddot / duration_s**2).reshape(positions.shape),
    )
