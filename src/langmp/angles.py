"""Angle and blending helpers shared by the simulator, perception and the policy.

Yaw of a top-down parallel gripper has two symmetries: a full turn (any angle) and, for the
grasp itself, a half turn (the fingers are symmetric). These are the one place for both.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from langmp.arrays import FloatArray


def unwrap_near(angle_rad: float, reference_rad: float) -> float:
    """``angle_rad + 2 k pi`` closest to ``reference_rad``: the same heading, no long way round."""
    return float(reference_rad + (angle_rad - reference_rad + np.pi) % (2 * np.pi) - np.pi)


HALF_TURN_TIE_RAD = 0.01
"""Two half-turn equivalents whose distances from the reference differ by less than this are a
tie (a quarter turn either way, as a rounded pi/2 gives): ``half_turn_near`` then turns
counter-clockwise, whatever the rounding."""


def half_turn_near(angle_rad: float, reference_rad: float) -> float:
    """``angle_rad + k pi`` closest to ``reference_rad``: the same grasp for a symmetric gripper.

    A tie (within ``HALF_TURN_TIE_RAD``) takes the counter-clockwise one, ``reference + pi/2``,
    so the branch does not depend on the last bit of a rounded angle."""
    offset = (angle_rad - reference_rad + np.pi / 2) % np.pi - np.pi / 2
    if offset < 0 and offset + np.pi / 2 < HALF_TURN_TIE_RAD / 2:
        offset += np.pi
    return float(reference_rad + offset)


def wrap_half_turn(angle_rad: ArrayLike) -> FloatArray:
    """Map angles to (-pi/2, pi/2], the range of a yaw with a half-turn symmetry."""
    return np.asarray(np.pi / 2 - np.mod(np.pi / 2 - np.asarray(angle_rad, np.float64), np.pi))


def min_jerk_blend(s: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Minimum-jerk blend ``10 s^3 - 15 s^4 + 6 s^5`` on [0, 1] and its first two derivatives
    with respect to ``s``; ``s`` is clipped to [0, 1]."""
    u = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
    return (
        10 * u**3 - 15 * u**4 + 6 * u**5,
        30 * u**2 - 60 * u**3 + 30 * u**4,
        60 * u - 180 * u**2 + 120 * u**3,
    )
