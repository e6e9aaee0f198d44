"""Closed-loop stepping: equal to the rollout, moving goals, weight swaps without jumps."""

from __future__ import annotations

import numpy as np

from langmp.dmp import DMPConfig, DMPState, rollout, step

CONFIG = DMPConfig()
DURATION_S = 2.0
DT_S = 2e-3


def _run(
    weights_at: object, goal_at: object, n: int, start: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    state = DMPState(0.0, start.copy(), np.zeros_like(start))
    positions, velocities = [state.position], [state.velocity]
    for k in range(n - 1):
        state = step(state, weights_at(k), goal_at(k), DURATION_S, DT_S, CONFIG)  # type: ignore[operator]
        positions.append(state.position)
        velocities.append(state.velocity)
    return np.array(positions), np.array(velocities)


def test_stepper_equals_rollout_on_the_same_grid() -> None:
    rng = np.random.default_rng(3)
    weights = rng.uniform(-0.4, 0.4, (3, 11))
    start, goal = rng.uniform(-0.4, 0.4, (2, 3))
    reference = rollout(weights, start, goal, DURATION_S, dt_s=DT_S, derivatives=True)
    positions, velocities = _run(lambda k: weights, lambda k: goal, reference.grid.n_samples, start)
    np.testing.assert_allclose(positions.T, reference.positions, atol=1e-12)
    assert reference.velocities is not None
    np.testing.assert_allclose(velocities.T, reference.velocities, atol=1e-10)


def test_goal_change_mid_run_converges_to_new_goal() -> None:
    weights = np.full((3, 11), 0.1)
    old, new = np.array([0.5, 0.0, 0.2]), np.array([0.3, 0.25, 0.1])
    n = int(1.5 * DURATION_S / DT_S) + 1
    positions, _ = _run(lambda k: weights, lambda k: old if k < n // 3 else new, n, np.zeros(3))
    assert np.max(np.abs(positions[-1] - new)) < 1e-3
    assert np.max(np.abs(positions[n // 3] - new)) > 0.05  # it really was heading elsewhere


def test_weight_swap_keeps_position_and_velocity_continuous() -> None:
    rng = np.random.default_rng(4)
    first, second = rng.uniform(-0.5, 0.5, (2, 3, 11))
    goal = np.array([0.4, -0.2, 0.1])
    n = int(1.5 * DURATION_S / DT_S) + 1
    swap = n // 4
    positions, velocities = _run(
        lambda k: first if k < swap else second, lambda k: goal, n, np.zeros(3)
    )
    velocity_steps = np.abs(np.diff(velocities, axis=0))
    position_steps = np.abs(np.diff(positions, axis=0))
    typical_velocity_step = np.median(velocity_steps[swap - 20 : swap - 1], axis=0)
    # The swap changes only the acceleration: one step's velocity change stays O(dt).
    assert np.all(velocity_steps[swap] < 20 * typical_velocity_step + 1e-6)
    assert np.all(position_steps[swap] < np.max(np.abs(velocities), axis=0) * DT_S * 1.01)
    assert np.max(np.abs(positions[-1] - goal)) < 1e-3
