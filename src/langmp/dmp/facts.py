"""What a weight does, measured from the actual dynamics, for prompts and documentation.

The grounding prompt quotes these numbers instead of hand-written ones, so it stays true when
the number of bases, alpha or gamma change.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np

from langmp.arrays import FloatArray
from langmp.dmp.basis import BasisKind, basis_centers
from langmp.dmp.config import DMPConfig
from langmp.dmp.discretize import response_matrices
from langmp.errors import InvalidInputError

_N_SAMPLES = 1501


@dataclass(frozen=True)
class BasisEffect:
    """Effect of a unit weight on one basis, all times in fractions of T.

    ``peak_gain`` is the largest displacement per unit weight (a weight of 0.1 m moves the path
    by ``0.1 * peak_gain`` m at most), reached at ``peak_phase``; the displacement exceeds half
    its peak between ``active_from_phase`` and ``active_until_phase``.
    """

    index: int
    center_phase: float
    peak_gain: float
    peak_phase: float
    active_from_phase: float
    active_until_phase: float


def _unit_responses(config: DMPConfig, kind: BasisKind) -> tuple[FloatArray, FloatArray]:
    dtt = config.horizon_phase / (_N_SAMPLES - 1)
    matrices = response_matrices(config, kind, _N_SAMPLES, dtt)
    return matrices.tt, matrices.weight_position


def basis_effects(config: DMPConfig = DMPConfig()) -> tuple[BasisEffect, ...]:
    """Per-basis effect of a unit weight on a Gaussian DoF (x, y, z or yaw)."""
    tt, responses = _unit_responses(config, BasisKind.GAUSSIAN)
    effects = []
    for index, center in enumerate(basis_centers(config)):
        response = responses[:, index]
        peak = int(np.argmax(np.abs(response)))
        above = np.flatnonzero(np.abs(response) >= 0.5 * abs(response[peak]))
        effects.append(
            BasisEffect(
                index=index,
                center_phase=float(center),
                peak_gain=float(response[peak]),
                peak_phase=float(tt[peak]),
                active_from_phase=float(tt[above[0]]),
                active_until_phase=float(tt[above[-1]]),
            )
        )
    return tuple(effects)


@dataclass(frozen=True)
class StepEffect:
    """A gripper step weight on basis ``index`` switches the command at ``center_phase``; the
    gripper is 90 % of the way there at ``settled_phase`` (fractions of T)."""

    index: int
    center_phase: float
    settled_phase: float


def step_effects(config: DMPConfig = DMPConfig()) -> tuple[StepEffect, ...]:
    """Timing of each gripper step basis."""
    tt, responses = _unit_responses(config, BasisKind.STEP)
    effects = []
    for index, center in enumerate(basis_centers(config)):
        reached = np.flatnonzero(responses[:, index] >= 0.9)
        settled = float(tt[reached[0]]) if reached.size else float("inf")
        effects.append(StepEffect(index, float(center), settled))
    return tuple(effects)


def worst_case_final_error(config: DMPConfig, weight_bound: float, n_samples: int = 1001) -> float:
    """Largest distance from the goal at the end of the horizon over all weights within bounds.

    The error is linear in the weights, so the worst case is ``bound * sum_i |R_i(end)|``.
    """
    matrices = response_matrices(
        config, BasisKind.GAUSSIAN, n_samples, config.horizon_phase / (n_samples - 1)
    )
    return float(weight_bound * np.abs(matrices.weight_position[-1]).sum())


SUPERPOSITION_PHASES = tuple(round(0.1 * k, 1) for k in range(16))
"""Times (fractions of T) at which ``superposition_table`` reports the path."""


@dataclass(frozen=True)
class SuperpositionTable:
    """The exact path of a Gaussian DoF at ``phases`` (fractions of T), for a model to add up.

    The DMP is affine in its weights and start, so at each phase ``k``
    ``x(t_k) = start + (goal - start) * reach[k] + sum_i w_i * displacement[k, i]``: ``reach`` is
    the zero-weight fraction of the way to the goal, ``displacement`` (n_phases, n_basis) the
    displacement per unit weight (in the DoF's own unit).
    """

    phases: tuple[float, ...]
    reach: FloatArray
    displacement: FloatArray


def superposition_table(
    config: DMPConfig = DMPConfig(), phases: tuple[float, ...] = SUPERPOSITION_PHASES
) -> SuperpositionTable:
    """The reach and the unit-weight responses at ``phases``, on the fine grid of the facts."""
    dtt = config.horizon_phase / (_N_SAMPLES - 1)
    matrices = response_matrices(config, BasisKind.GAUSSIAN, _N_SAMPLES, dtt)
    index = np.rint(np.asarray(phases) / dtt).astype(int)
    if np.any(index < 0) or np.any(index >= _N_SAMPLES):
        raise InvalidInputError(
            f"phases must lie in [0, {config.horizon_phase:g}] (the horizon), got {phases}"
        )
    initial_error = matrices.position_map[config.n_basis]
    return SuperpositionTable(
        tuple(phases),
        1.0 - initial_error[index],
        np.ascontiguousarray(matrices.weight_position[index]),
    )


def constant_weight_gain(config: DMPConfig = DMPConfig()) -> float:
    """Peak displacement per unit weight when every basis of a DoF has the same weight."""
    _, responses = _unit_responses(config, BasisKind.GAUSSIAN)
    return float(np.max(np.abs(responses.sum(axis=1))))


ORIENTATION_PROBE_RAD = 0.1
"""The weight ``orientation_facts`` puts on one basis to measure what a rotation weight does."""
ORIENTATION_START_RAD = 0.4
"""The start-to-goal rotation whose remaining fraction ``orientation_facts`` reports."""


@dataclass(frozen=True)
class OrientationFacts:
    """What the quaternion option's orientation DMP does, measured through
    ``orientation_rollout`` itself (angles between sampled quaternions, not the linear model).

    ``peak_angle_per_rad`` (n_basis,): largest angle from the goal per radian of weight on that
    basis about one axis, with start = goal (``ORIENTATION_PROBE_RAD`` of weight, divided back),
    at ``peak_phase``; ``remaining`` (n_phases,): fraction of a start-to-goal rotation still
    left at ``phases`` with zero weights; ``worst_case_final_rad``: the largest angle from the
    goal at the end of the horizon with every weight at the bound (signs that add up);
    ``composed``: a goal rotation applied to the tool pointing down at heading 0:
    (rotation vector (3,), its tilt from straight down, its heading, where the fingertips point).
    """

    peak_angle_per_rad: tuple[float, ...]
    peak_phase: tuple[float, ...]
    phases: tuple[float, ...]
    remaining: tuple[float, ...]
    weight_bound_rad: float
    worst_case_final_rad: float
    composed: tuple[
        tuple[tuple[float, float, float], float, float, tuple[float, float, float]], ...
    ]


COMPOSED_EXAMPLES: Final = ((0.0, 0.0, 0.5), (0.3, 0.0, 0.0), (0.0, -0.3, 0.0), (0.3, 0.0, 0.5))
"""Goal rotations (rad about base x, y, z) whose tilt and heading ``orientation_facts`` reports."""


def orientation_facts(
    config: DMPConfig = DMPConfig(),
    weight_bound_rad: float = float(np.pi),
    phases: tuple[float, ...] = SUPERPOSITION_PHASES,
) -> OrientationFacts:
    """Measure the orientation DMP for the grounding prompt (``OrientationFacts``)."""
    from langmp.dmp.quaternion import orientation_rollout
    from langmp.orientation import (
        angle_between_rad,
        heading_rad,
        quaternion_exp,
        quaternion_multiply,
        tilt_rad,
        tool_axis,
        tool_quaternion,
    )

    down = tool_quaternion(0.0)
    duration = 1.0
    n = config.n_basis
    peaks, peak_phases = [], []
    for index in range(n):
        weights = np.zeros((3, n))
        weights[0, index] = ORIENTATION_PROBE_RAD
        times, q = orientation_rollout(
            weights, down, down, duration, config, n_samples=_N_SAMPLES, weight_bound_rad=np.inf
        )
        angle = angle_between_rad(q, down)
        peak = int(np.argmax(angle))
        peaks.append(float(angle[peak]) / ORIENTATION_PROBE_RAD)
        peak_phases.append(float(times[peak] / duration))
    start = quaternion_multiply(quaternion_exp(np.array([ORIENTATION_START_RAD, 0.0, 0.0])), down)
    times, q = orientation_rollout(
        np.zeros((3, n)), start, down, duration, config, n_samples=_N_SAMPLES
    )
    index = np.rint(np.asarray(phases) / (times[1] - times[0])).astype(int)
    if np.any(index >= len(times)):
        raise InvalidInputError(f"phases must lie in [0, {config.horizon_phase:g}], got {phases}")
    remaining = angle_between_rad(q[index], down) / ORIENTATION_START_RAD
    _, responses = _unit_responses(config, BasisKind.GAUSSIAN)
    signs = np.sign(responses[-1])
    worst = np.tile(weight_bound_rad * signs, (3, 1))
    _, q = orientation_rollout(
        worst, down, down, duration, config, n_samples=_N_SAMPLES, weight_bound_rad=np.inf
    )
    composed = []
    for r in COMPOSED_EXAMPLES:
        goal = quaternion_multiply(quaternion_exp(np.asarray(r)), down)
        axis = tool_axis(goal)
        composed.append(
            (
                r,
                float(tilt_rad(goal)),
                float(heading_rad(goal)),
                (float(axis[0]), float(axis[1]), float(axis[2])),
            )
        )
    return OrientationFacts(
        peak_angle_per_rad=tuple(peaks),
        peak_phase=tuple(peak_phases),
        phases=tuple(phases),
        remaining=tuple(float(v) for v in remaining),
        weight_bound_rad=float(weight_bound_rad),
        worst_case_final_rad=float(angle_between_rad(q[-1], down)),
        composed=tuple(composed),
    )
