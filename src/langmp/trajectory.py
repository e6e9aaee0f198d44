"""The sampled end-effector trajectory that every motion source hands to a robot.

DMPs produce it, baselines produce it, and the safety envelope and the robot consume it, so it
lives outside any one of them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from langmp.arrays import FloatArray
from langmp.constants import CARTESIAN_DOFS, N_CARTESIAN_DOFS, YAW
from langmp.errors import InvalidInputError
from langmp.orientation import angle_between_rad, heading_rad


@dataclass(frozen=True)
class CartesianTrajectory:
    """End-effector reference sampled at uniform times.

    Columns follow ``CARTESIAN_DOFS``: x, y, z in meters in the robot base frame, yaw in radians
    about base z (gripper pointing down), gripper closure in [0, 1]. ``velocities`` and
    ``accelerations`` are the exact time derivatives of ``positions`` (per second).

    ``orientations`` (n, 4), the quaternion option (``--orientation quaternion``): the tool's
    full orientation, unit quaternions (w, x, y, z) in the base frame, which a robot tracks
    instead of "pointing down, turned by yaw"; the yaw column is then its heading
    (``langmp.orientation.heading_rad``, continuous). None: the five-DoF (Euler) trajectory.
    """

    times_s: FloatArray = field(repr=False)
    positions: FloatArray = field(repr=False)
    velocities: FloatArray = field(repr=False)
    accelerations: FloatArray = field(repr=False)
    orientations: FloatArray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        times = np.asarray(self.times_s, dtype=np.float64)
        n = times.shape[0] if times.ndim == 1 else -1
        if n < 2:
            raise InvalidInputError(f"times_s must be 1-D with >= 2 samples, got {times.shape}")
        if not np.all(np.diff(times) > 0):
            raise InvalidInputError("times_s must be strictly increasing")
        for name in ("positions", "velocities", "accelerations"):
            values = np.asarray(getattr(self, name), dtype=np.float64)
            if values.shape != (n, N_CARTESIAN_DOFS):
                raise InvalidInputError(
                    f"{name} must have shape ({n}, {N_CARTESIAN_DOFS}) for DoFs "
                    f"{CARTESIAN_DOFS}, got {values.shape}"
                )
            if not np.all(np.isfinite(values)):
                raise InvalidInputError(f"{name} contains NaN or inf")
            object.__setattr__(self, name, values)
        object.__setattr__(self, "times_s", times)
        if self.orientations is not None:
            object.__setattr__(self, "orientations", self._checked_orientations(n))

    def _checked_orientations(self, n: int) -> FloatArray:
        q = np.asarray(self.orientations, dtype=np.float64)
        if q.shape != (n, 4) or not np.all(np.isfinite(q)):
            raise InvalidInputError(
                f"orientations must be {n} finite quaternions (w, x, y, z), shape ({n}, 4); got "
                f"shape {q.shape}"
            )
        norm = np.linalg.norm(q, axis=1)
        if np.any(np.abs(norm - 1.0) > 1e-6):
            worst = int(np.argmax(np.abs(norm - 1.0)))
            raise InvalidInputError(
                f"orientations must be unit quaternions; sample {worst} has norm {norm[worst]:.6g}"
            )
        q = q / norm[:, None]
        # Where the tool's x axis is near vertical its heading is undefined; nowhere else may
        # the yaw column disagree with the quaternions.
        w, x, y, z = q.T
        horizontal = np.hypot(1 - 2 * (y * y + z * z), 2 * (x * y + w * z))
        gap = np.angle(np.exp(1j * (self.positions[:, YAW] - heading_rad(q))))
        off = np.flatnonzero((horizontal > 0.2) & (np.abs(gap) > 1e-3))
        if off.size:
            raise InvalidInputError(
                f"the yaw column must be the orientations' heading; sample {int(off[0])} differs "
                f"by {float(gap[off[0]]):.4f} rad"
            )
        return q

    @property
    def oriented(self) -> bool:
        """Whether the trajectory carries a full orientation (the quaternion option)."""
        return self.orientations is not None

    @property
    def n_samples(self) -> int:
        return int(self.times_s.shape[0])

    @property
    def dt_s(self) -> float:
        return float(self.times_s[1] - self.times_s[0])

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1] - self.times_s[0])


def without_settled_tail(
    trajectory: CartesianTrajectory, tolerance: FloatArray
) -> CartesianTrajectory:
    """``trajectory`` up to the first sample from which it stays within ``tolerance`` (per DoF,
    in the DoF's unit) of its final sample.

    A DMP is sampled until ``(1 + settle_fraction) T`` so that the worst case over all weights
    reaches its goal; a typical path has settled long before, and a robot tracking the rest
    would only hold still. At least two samples are kept.
    """
    tolerance = np.asarray(tolerance, dtype=np.float64)
    if tolerance.shape != (N_CARTESIAN_DOFS,) or not np.all(tolerance >= 0):
        raise InvalidInputError(
            f"tolerance must be {N_CARTESIAN_DOFS} non-negative values, got {tolerance}"
        )
    away = np.any(np.abs(trajectory.positions - trajectory.positions[-1]) > tolerance, axis=1)
    if trajectory.orientations is not None:
        # The yaw tolerance bounds the whole rotation: a tilt still settling keeps its samples.
        turn = angle_between_rad(trajectory.orientations, trajectory.orientations[-1])
        away |= turn > tolerance[YAW]
    moving = np.flatnonzero(away)
    end = max(2, int(moving[-1]) + 2) if moving.size else 2
    if end >= trajectory.n_samples:
        return trajectory
    return CartesianTrajectory(
        trajectory.times_s[:end],
        trajectory.positions[:end],
        trajectory.velocities[:end],
        trajectory.accelerations[:end],
        None if trajectory.orientations is None else trajectory.orientations[:end],
    )
