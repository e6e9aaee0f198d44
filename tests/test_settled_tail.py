"""The settled tail of a DMP rollout is left out of what the robot tracks, and only that: the
cut is where the path stays within the tolerance of its end, and the goal is still reached."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.agent.config import AgentConfig
from langmp.dmp import CartesianDMP, DMPParameters, cartesian_rollout
from langmp.errors import InvalidInputError
from langmp.trajectory import without_settled_tail

DMP = CartesianDMP()
TOLERANCE = np.array(AgentConfig().settle_tolerance)
START = np.array([0.45, 0.0, 0.3, 0.0, 0.0])


def _rollout(seed: int) -> tuple[DMPParameters, np.ndarray]:
    rng = np.random.default_rng(seed)
    weights = rng.uniform(-0.1, 0.1, (5, DMP.n_basis))
    weights[4] = 0.0
    weights[4, rng.integers(DMP.n_basis)] = 1.0
    goal = np.array([0.5, rng.uniform(-0.2, 0.2), 0.15, rng.uniform(-1, 1)])
    return DMPParameters(weights, goal, float(rng.uniform(2, 8))), goal


@pytest.mark.parametrize("seed", range(6))
def test_the_cut_keeps_every_sample_that_moves_and_ends_near_the_goal(seed: int) -> None:
    parameters, goal = _rollout(seed)
    full = cartesian_rollout(parameters, START, DMP, dt_s=0.01)
    cut = without_settled_tail(full, TOLERANCE)
    n = cut.n_samples
    assert 2 <= n < full.n_samples
    np.testing.assert_array_equal(cut.positions, full.positions[:n])
    np.testing.assert_array_equal(cut.times_s, full.times_s[:n])
    rest = np.abs(full.positions[n - 1 :] - full.positions[-1])
    assert np.all(rest <= TOLERANCE)
    assert np.any(np.abs(full.positions[n - 2] - full.positions[-1]) > TOLERANCE)
    assert np.linalg.norm(cut.positions[-1, :3] - goal[:3]) < 2e-3
    assert cut.duration_s > parameters.duration_s * 0.9


def test_a_path_still_moving_at_its_end_is_kept_whole() -> None:
    parameters, _ = _rollout(0)
    full = cartesian_rollout(parameters, START, DMP, dt_s=0.01)
    assert without_settled_tail(full, np.zeros(5)).n_samples == full.n_samples


def test_a_path_that_never_moves_keeps_two_samples() -> None:
    still = cartesian_rollout(
        DMPParameters(np.zeros((5, DMP.n_basis)), START[:4], 2.0), START, DMP, dt_s=0.01
    )
    assert without_settled_tail(still, TOLERANCE).n_samples == 2


@pytest.mark.parametrize("tolerance", [np.ones(4), -np.ones(5)])
def test_a_bad_tolerance_is_refused(tolerance: np.ndarray) -> None:
    parameters, _ = _rollout(1)
    full = cartesian_rollout(parameters, START, DMP, dt_s=0.01)
    with pytest.raises(InvalidInputError, match="tolerance"):
        without_settled_tail(full, tolerance)


def test_the_agent_refuses_a_non_finite_tolerance() -> None:
    with pytest.raises(InvalidInputError, match="settle_tolerance"):
        AgentConfig(settle_tolerance=(1e-3, 1e-3, float("nan"), 1e-3, 1e-2))
