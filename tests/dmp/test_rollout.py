"""Rollout properties: convergence, shape of the response, time scaling, batches, exactness."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import solve_ivp

from langmp.dmp import (
    BasisKind,
    DMPConfig,
    basis_effects,
    forcing_matrix,
    rollout,
    worst_case_final_error,
)
from langmp.errors import InvalidInputError, WeightBoundsError

CONFIG = DMPConfig()
BOUND_M = 0.5
weights_strategy = arrays(
    np.float64, (3, CONFIG.n_basis), elements=st.floats(-BOUND_M, BOUND_M, allow_nan=False)
)
positions_strategy = arrays(np.float64, 3, elements=st.floats(-0.8, 0.8, allow_nan=False))


@settings(max_examples=60, deadline=None)
@given(
    weights=weights_strategy,
    start=positions_strategy,
    goal=positions_strategy,
    duration_s=st.floats(0.5, 20.0),
)
def test_converges_to_goal_within_1mm_for_any_bounded_weights(
    weights: np.ndarray, start: np.ndarray, goal: np.ndarray, duration_s: float
) -> None:
    result = rollout(weights, start, goal, duration_s, n_samples=1000, weight_bound=BOUND_M)
    assert np.max(np.abs(result.positions[:, -1] - goal)) < 1e-3


def test_worst_case_final_error_is_below_1mm_and_attained() -> None:
    bound = worst_case_final_error(CONFIG, BOUND_M)
    assert bound < 1e-3
    signs = np.sign(
        rollout(np.eye(CONFIG.n_basis), np.zeros(11), np.zeros(11), 1.0, n_samples=1001).positions[
            :, -1
        ]
    )
    worst = rollout(BOUND_M * signs[None], [0.0], [0.0], 1.0, n_samples=1001).positions[0, -1]
    assert abs(worst) == pytest.approx(bound, rel=1e-9)


def test_paper_phase_without_gate_does_not_converge_but_ours_does() -> None:
    """The reason for the gate: with z(T) = exp(-gamma) the paper's forcing stays on forever."""
    weights = np.full(11, 0.4)
    ab = CONFIG.alpha * CONFIG.beta_value

    def paper_dynamics(t: float, state: np.ndarray) -> np.ndarray:
        tt = min(t, 1.0)
        psi = np.exp(-CONFIG.h * (tt - np.linspace(0.0, 1.0, 11)) ** 2)
        forcing = ab * np.exp(-CONFIG.gamma * tt**3) * (psi @ weights) / psi.sum()
        return np.array(
            [state[1], CONFIG.alpha * (CONFIG.beta_value * -state[0] - state[1]) + forcing]
        )

    paper = solve_ivp(
        paper_dynamics, (0.0, 4.0), [0.3, 0.0], method="DOP853", rtol=1e-10, atol=1e-12
    )
    paper_offset = paper.y[0, -1]
    assert paper_offset == pytest.approx(0.4 * np.exp(-CONFIG.gamma), rel=1e-3)  # about 2 cm
    ours = rollout(weights[None], [0.3], [0.0], 1.0, n_samples=1000)
    assert abs(ours.positions[0, -1]) < 1e-3
    assert np.all(forcing_matrix(np.array([1.0, 1.2, 1.5]), CONFIG, BasisKind.GAUSSIAN) == 0.0)


def test_zero_weights_reach_without_overshoot() -> None:
    result = rollout(np.zeros((2, 11)), [0.0, 1.0], [1.0, -0.5], 3.0, n_samples=2000)
    up, down = result.positions
    assert np.all(np.diff(up) >= -1e-15) and up.max() <= 1.0 + 1e-12
    assert np.all(np.diff(down) <= 1e-15) and down.min() >= -0.5 - 1e-12
    assert CONFIG.damping_ratio == pytest.approx(1.0)


@pytest.mark.parametrize("index", [2, 5, 7])
def test_positive_weight_raises_path_near_its_basis_only(index: int) -> None:
    weights = np.zeros((1, 11))
    weights[0, index] = 0.2
    result = rollout(weights, [0.1], [0.1], 1.0, n_samples=1501)
    displacement = result.positions[0] - 0.1
    tt = result.grid.times_s / 1.0
    effect = basis_effects(CONFIG)[index]
    peak = int(np.argmax(displacement))
    assert displacement[peak] > 0
    assert tt[peak] == pytest.approx(effect.peak_phase, abs=2e-3)
    assert displacement[peak] == pytest.approx(0.2 * effect.peak_gain, rel=1e-6)
    far = np.abs(tt - effect.peak_phase) > 0.35
    assert np.max(np.abs(displacement[far])) < 0.1 * displacement[peak]
    assert tt[peak] > effect.center_phase  # the spring lags its virtual goal


def test_scaling_duration_stretches_time_exactly() -> None:
    rng = np.random.default_rng(0)
    weights = rng.uniform(-0.3, 0.3, (4, 11))
    start, goal = rng.uniform(-0.5, 0.5, (2, 4))
    short = rollout(weights, start, goal, 2.0, n_samples=700, derivatives=True)
    long = rollout(weights, start, goal, 6.0, n_samples=700, derivatives=True)
    np.testing.assert_allclose(long.grid.times_s, 3.0 * short.grid.times_s)
    np.testing.assert_allclose(long.positions, short.positions, rtol=0, atol=1e-14)
    assert long.velocities is not None and short.velocities is not None
    np.testing.assert_allclose(long.velocities, short.velocities / 3.0, atol=1e-13)


def test_batch_equals_loop() -> None:
    rng = np.random.default_rng(1)
    weights = rng.uniform(-0.5, 0.5, (7, 5, 11))
    start, goal, velocity = rng.uniform(-0.5, 0.5, (3, 7, 5))
    batch = rollout(weights, start, goal, 2.5, dt_s=2e-3, start_velocity=velocity, derivatives=True)
    for i in range(7):
        single = rollout(
            weights[i],
            start[i],
            goal[i],
            2.5,
            dt_s=2e-3,
            start_velocity=velocity[i],
            derivatives=True,
        )
        np.testing.assert_allclose(batch.positions[i], single.positions, atol=1e-14)
        assert batch.accelerations is not None and single.accelerations is not None
        np.testing.assert_allclose(batch.accelerations[i], single.accelerations, atol=1e-10)


def _reference_dop853(
    weights: np.ndarray, x0: float, g: float, duration_s: float, times_s: np.ndarray
) -> np.ndarray:
    ab = CONFIG.alpha * CONFIG.beta_value

    def dynamics(t: float, state: np.ndarray) -> np.ndarray:
        forcing = ab * float(
            forcing_matrix(np.array([t / duration_s]), CONFIG, BasisKind.GAUSSIAN)[0] @ weights
        )
        acceleration = (
            CONFIG.alpha * (CONFIG.beta_value * (g - state[0]) - duration_s * state[1]) + forcing
        ) / duration_s**2
        return np.array([state[1], acceleration])

    solution = solve_ivp(
        dynamics,
        (0.0, times_s[-1]),
        [x0, 0.0],
        method="DOP853",
        t_eval=times_s,
        rtol=1e-12,
        atol=1e-13,
    )
    return solution.y[0]


def _start_sampled_rollout(
    weights: np.ndarray, x0: float, g: float, n: int, dtt: float
) -> np.ndarray:
    from langmp.dmp.discretize import step_transition

    phi, gamma = step_transition(CONFIG, dtt)
    forcing = forcing_matrix(np.arange(n - 1) * dtt, CONFIG, BasisKind.GAUSSIAN) @ weights
    state = np.array([x0 - g, 0.0])
    out = [x0]
    for k in range(n - 1):
        state = phi @ state + gamma * forcing[k]
        out.append(state[0] + g)
    return np.array(out)


def test_exact_integration_matches_dop853_and_midpoint_beats_start_sampling() -> None:
    rng = np.random.default_rng(2)
    weights = rng.uniform(-0.5, 0.5, 11)
    duration_s = 1.0
    result = rollout(weights[None], [0.2], [-0.1], duration_s, dt_s=1e-3)
    reference = _reference_dop853(weights, 0.2, -0.1, duration_s, result.grid.times_s)
    midpoint_error = np.max(np.abs(result.positions[0] - reference))
    start_error = np.max(
        np.abs(
            _start_sampled_rollout(weights, 0.2, -0.1, result.grid.n_samples, result.grid.dtt)
            - reference
        )
    )
    assert midpoint_error < 1e-6  # sub-micron at a 1 ms step
    assert start_error / midpoint_error > 500


def test_discretization_is_exact_for_forcing_held_per_step() -> None:
    """Against DOP853 on the same piecewise-constant forcing, only round-off remains."""
    rng = np.random.default_rng(8)
    weights = rng.uniform(-0.5, 0.5, 11)
    result = rollout(weights[None], [0.3], [0.0], 1.0, n_samples=61)
    dtt = result.grid.dtt
    ab = CONFIG.alpha * CONFIG.beta_value
    held = ab * forcing_matrix((np.arange(60) + 0.5) * dtt, CONFIG, BasisKind.GAUSSIAN) @ weights
    state = np.array([0.3, 0.0])
    reference = [state[0]]
    for forcing in held:

        def dynamics(t: float, s: np.ndarray, f: float = forcing) -> np.ndarray:
            return np.array([s[1], CONFIG.alpha * (CONFIG.beta_value * -s[0] - s[1]) + f])

        state = solve_ivp(dynamics, (0.0, dtt), state, method="DOP853", rtol=1e-13, atol=1e-14).y[
            :, -1
        ]
        reference.append(state[0])
    np.testing.assert_allclose(result.positions[0], reference, atol=1e-11)


def test_bad_input_is_refused_with_clear_errors() -> None:
    with pytest.raises(InvalidInputError, match="NaN"):
        rollout(np.full((1, 11), np.nan), [0.0], [1.0], 1.0, n_samples=100)
    with pytest.raises(InvalidInputError, match="shape"):
        rollout(np.zeros((1, 7)), [0.0], [1.0], 1.0, n_samples=100)
    with pytest.raises(InvalidInputError, match="start must have shape"):
        rollout(np.zeros((2, 11)), [0.0], [1.0, 2.0], 1.0, n_samples=100)
    with pytest.raises(InvalidInputError, match="duration_s"):
        rollout(np.zeros((1, 11)), [0.0], [1.0], 0.0, n_samples=100)
    with pytest.raises(InvalidInputError, match="duration_s"):
        rollout(np.zeros((1, 11)), [0.0], [1.0], -2.0, n_samples=100)
    with pytest.raises(InvalidInputError, match="exactly one"):
        rollout(np.zeros((1, 11)), [0.0], [1.0], 1.0)
    weights = np.zeros((1, 11))
    weights[0, 3] = 0.9
    with pytest.raises(WeightBoundsError, match=r"index \(0, 3\).*0\.9"):
        rollout(weights, [0.0], [1.0], 1.0, n_samples=100, weight_bound=0.5)
    with pytest.raises(InvalidInputError, match="n_basis"):
        DMPConfig(n_basis=1)
    with pytest.raises(InvalidInputError, match="alpha"):
        DMPConfig(alpha=float("nan"))


def test_out_array_receives_positions_and_is_checked() -> None:
    rng = np.random.default_rng(9)
    weights = rng.uniform(-0.5, 0.5, (4, 3, 11))
    start, goal = rng.uniform(-0.5, 0.5, (2, 4, 3))
    out = np.empty((4, 3, 200))
    result = rollout(weights, start, goal, 1.0, n_samples=200, out=out)
    assert result.positions.base is out or result.positions is out
    np.testing.assert_array_equal(out, rollout(weights, start, goal, 1.0, n_samples=200).positions)
    with pytest.raises(InvalidInputError, match="C-contiguous"):
        rollout(weights, start, goal, 1.0, n_samples=200, out=np.empty((4, 3, 100)))
