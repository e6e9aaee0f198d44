"""Table III's per-DoF change: how far the adapted weights moved the motion, and how much of
that is timing rather than path.

Both motions are rolled out from the same start to the same goal over ``N_TIMESTEPS`` samples,
one from the original weights and one from the adapted ones. ``plain`` accumulates the absolute
difference timestep by timestep; ``warped`` accumulates it along the dynamic-time-warping path
(``dtaidistance``), which forgives a change of speed along the same path.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import ArrayLike

from langmp.arrays import FloatArray
from langmp.constants import GRIPPER
from langmp.dmp import CartesianDMP, DMPParameters, cartesian_rollout

N_TIMESTEPS: Final = 1000
PER_DOF_UNITS: Final = ("cm", "cm", "cm", "rad")
"""The paper reports x, y, z in cm; yaw stays in radians."""
_SCALE: Final = np.array([100.0, 100.0, 100.0, 1.0])


@dataclass(frozen=True)
class PerDofChange:
    """x_cm, y_cm, z_cm, yaw_rad accumulated over ``N_TIMESTEPS``: plain and after DTW."""

    plain: tuple[float, float, float, float]
    warped: tuple[float, float, float, float]


def accumulated_difference(a: ArrayLike, b: ArrayLike) -> float:
    """Sum over timesteps of |a_t - b_t| (two series of one length)."""
    return float(np.abs(np.asarray(a, float) - np.asarray(b, float)).sum())


def warping_path(a: FloatArray, b: FloatArray) -> list[tuple[int, int]]:
    """The DTW path between two series (``dtaidistance``, its C implementation when built)."""
    from dtaidistance import dtw

    path = dtw.warping_path_fast(np.asarray(a, float), np.asarray(b, float))
    return [(int(i), int(j)) for i, j in path]


def warped_difference(a: ArrayLike, b: ArrayLike) -> float:
    """Sum of |a_i - b_j| along the DTW path between ``a`` and ``b``."""
    x, y = np.asarray(a, float), np.asarray(b, float)
    path = np.array(warping_path(x, y))
    return float(np.abs(x[path[:, 0]] - y[path[:, 1]]).sum())


def per_dof_changes(
    original_weights: FloatArray,
    adapted_weights: FloatArray,
    goal: FloatArray,
    duration_s: float,
    start_pose: ArrayLike,
    dmp: CartesianDMP = CartesianDMP(),
) -> PerDofChange:
    """The per-DoF change between the motions of two weight sets (same start, goal and T)."""
    rolled = [
        cartesian_rollout(
            DMPParameters(w, goal, duration_s), start_pose, dmp, n_samples=N_TIMESTEPS
        )
        for w in (original_weights, adapted_weights)
    ]
    a, b = (r.positions[:, :GRIPPER] * _SCALE for r in rolled)
    if np.allclose(a, b, rtol=0.0, atol=1e-12):
        zero = (0.0, 0.0, 0.0, 0.0)
        return PerDofChange(zero, zero)
    plain = tuple(accumulated_difference(a[:, d], b[:, d]) for d in range(GRIPPER))
    warped = tuple(warped_difference(a[:, d], b[:, d]) for d in range(GRIPPER))
    return PerDofChange(plain, warped)  # type: ignore[arg-type]
