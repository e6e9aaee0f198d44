"""Table III's per-DoF change: how far adaptation moved the motion, and how much of that is
timing rather than path.

The reference first planned and the reference executed (stitched from every replacement: goal
updates, new weights, the reactive lift) are each resampled to ``N_TIMESTEPS`` over their own
span. ``plain`` accumulates the absolute difference timestep by timestep; ``warped``
accumulates it along the dynamic-time-warping path (``dtaidistance``), which forgives a change
of speed along the same path.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import ArrayLike

from langmp.arrays import FloatArray
from langmp.constants import GRIPPER
from langmp.trajectory import CartesianTrajectory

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


def resampled(trajectory: CartesianTrajectory, n: int = N_TIMESTEPS) -> FloatArray:
    """x, y, z (cm) and yaw (rad) at ``n`` evenly spaced times over the trajectory (n, 4)."""
    times = np.linspace(trajectory.times_s[0], trajectory.times_s[-1], n)
    columns = [
        np.interp(times, trajectory.times_s, trajectory.positions[:, d]) for d in range(GRIPPER)
    ]
    return np.stack(columns, axis=1) * _SCALE


def per_dof_changes(planned: CartesianTrajectory, executed: CartesianTrajectory) -> PerDofChange:
    """The per-DoF change between the reference first planned and the one executed."""
    a, b = resampled(planned), resampled(executed)
    if np.allclose(a, b, rtol=0.0, atol=1e-12):
        zero = (0.0, 0.0, 0.0, 0.0)
        return PerDofChange(zero, zero)
    plain = tuple(accumulated_difference(a[:, d], b[:, d]) for d in range(GRIPPER))
    warped = tuple(warped_difference(a[:, d], b[:, d]) for d in range(GRIPPER))
    return PerDofChange(plain, warped)  # type: ignore[arg-type]
