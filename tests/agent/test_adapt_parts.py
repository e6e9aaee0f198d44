"""LMP-Adapt's parts without the simulator: the per-DoF measures (DTW against a plain NumPy
DTW), requests that never block and the latency that releases them, and the settings."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from langmp.agent.adapt.metrics import (
    N_TIMESTEPS,
    accumulated_difference,
    per_dof_changes,
    warped_difference,
    warping_path,
)
from langmp.agent.adapt.records import AdaptSummary, MotionAdaptation, reaction
from langmp.agent.adapt.requests import submit
from langmp.agent.adapt.settings import AdaptSettings, LatencyMode, parse_model_latency
from langmp.dmp import DMPParameters, cartesian_rollout
from langmp.errors import InvalidInputError
from langmp.trajectory import CartesianTrajectory


def numpy_dtw(a: np.ndarray, b: np.ndarray) -> tuple[float, list[tuple[int, int]]]:
    """Textbook DTW with squared local cost: its optimal cost and one optimal path."""
    n, m = len(a), len(b)
    cost = np.full((n + 1, m + 1), np.inf)
    cost[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost[i, j] = (a[i - 1] - b[j - 1]) ** 2 + min(
                cost[i - 1, j], cost[i, j - 1], cost[i - 1, j - 1]
            )
    i, j, path = n, m, [(n - 1, m - 1)]
    while (i, j) != (1, 1):
        i, j = min(((i - 1, j - 1), (i - 1, j), (i, j - 1)), key=lambda c: cost[c])
        path.append((i - 1, j - 1))
    return float(cost[n, m]), path[::-1]


def test_the_warping_path_is_an_optimal_dtw_path() -> None:
    t = np.linspace(0.0, 1.0, 120)
    a, b = np.sin(3 * t), np.sin(3 * t**1.4) + 0.01 * np.cos(17 * t)
    best, reference_path = numpy_dtw(a, b)
    path = warping_path(a, b)
    assert path[0] == (0, 0) and path[-1] == (len(a) - 1, len(b) - 1)
    steps = np.diff(np.array(path), axis=0)
    assert np.all((steps >= 0) & (steps <= 1)) and np.all(steps.sum(axis=1) >= 1)
    ours = sum((a[i] - b[j]) ** 2 for i, j in path)
    assert ours == pytest.approx(best, rel=1e-9)
    assert sum((a[i] - b[j]) ** 2 for i, j in reference_path) == pytest.approx(best, rel=1e-9)


def test_a_change_of_timing_alone_is_forgiven_by_dtw_and_not_by_the_plain_sum() -> None:
    t = np.linspace(0.0, 1.0, 400)
    path = 0.1 * (1 - np.cos(np.pi * t))
    slower = 0.1 * (1 - np.cos(np.pi * t**1.5))
    assert accumulated_difference(path, slower) > 10 * warped_difference(path, slower)
    assert warped_difference(path, path) == 0.0


def test_per_dof_changes_see_only_the_changed_dof() -> None:
    start = np.array([0.4, -0.2, 0.1, 0.0, 0.0])
    planned = cartesian_rollout(
        DMPParameters(np.zeros((5, 11)), np.array([0.5, 0.2, 0.1, 0.0]), 3.0), start,
        n_samples=300,
    )  # fmt: skip
    positions = planned.positions.copy()
    positions[:, 2] += 0.05 * np.sin(np.pi * planned.times_s / planned.times_s[-1])  # a lift
    executed = CartesianTrajectory(
        planned.times_s, positions, planned.velocities, planned.accelerations
    )
    change = per_dof_changes(planned, executed)
    assert change.plain[2] > 100.0  # cm accumulated over N_TIMESTEPS
    assert change.plain[0] == change.plain[1] == change.plain[3] == 0.0
    assert 0.0 < change.warped[2] <= change.plain[2]
    assert N_TIMESTEPS == 1000
    same = per_dof_changes(planned, planned)
    assert same.plain == same.warped == (0.0, 0.0, 0.0, 0.0)


def test_a_request_never_blocks_and_is_released_after_its_simulated_latency() -> None:
    never = threading.Event()
    started = time.monotonic()
    hanging = submit(lambda: never.wait() and 1, sent_s=0.0, latency_s=1.0)
    assert time.monotonic() - started < 0.5
    assert not hanging.arrived and not hanging.released(100.0)
    quick = submit(lambda: 7, sent_s=2.0, latency_s=1.0)
    for _ in range(200):
        if quick.arrived:
            break
        time.sleep(0.005)
    assert quick.arrived
    assert not quick.released(2.5)  # the reply exists, but 1 s of simulated time has not passed
    assert quick.released(3.0) and quick.result() == 7
    live = submit(lambda: 8, sent_s=0.0, latency_s=None)
    while not live.arrived:
        time.sleep(0.001)
    assert live.released(0.0)  # real time: as soon as it arrives
    failing = submit(lambda: 1 / 0, sent_s=0.0, latency_s=0.0)
    while not failing.arrived:
        time.sleep(0.001)
    with pytest.raises(ZeroDivisionError):
        failing.result()
    never.set()


def test_latency_settings_parse_and_say_their_mode() -> None:
    assert parse_model_latency("real") is None
    assert parse_model_latency(" 3.0 ") == 3.0
    assert AdaptSettings(model_latency_s=None).mode is LatencyMode.REAL_TIME
    assert "simulated latency 3 s" in AdaptSettings(model_latency_s=3.0).describe()
    for bad in ("-1", "soon", "nan"):
        with pytest.raises(InvalidInputError, match="model-latency"):
            parse_model_latency(bad)
    with pytest.raises(InvalidInputError, match="20 Hz"):
        AdaptSettings(tracking_rate_hz=10.0)


def test_reaction_counts_only_changed_weights_asked_for_after_the_change() -> None:
    motion = MotionAdaptation("carry", 0.0, 6.0)
    motion.swap_times_s = [1.0, 2.0, 3.0, 4.0]
    motion.swap_request_times_s = [0.0, 1.0, 2.0, 3.0]
    motion.swap_changed = [True, False, False, True]
    summary = AdaptSummary("s", "simulated", 1.0, 20.0, [motion])
    assert reaction(summary, 1.5) == (2.5, 0)  # asked at 2.0: unchanged; at 3.0: changed
    assert reaction(summary, 3.5) == (None, 0)


def test_reaction_counts_the_reactive_lift_too() -> None:
    motion = MotionAdaptation("carry", 0.0, 6.0)
    motion.swap_times_s, motion.swap_request_times_s, motion.swap_changed = [3.0], [2.0], [True]
    motion.reaction_times_s = [1.552]
    summary = AdaptSummary("s", "simulated", 1.0, 20.0, [motion])
    assert reaction(summary, 1.5) == (0.052, 0)  # the lift, before the model's reply
    assert reaction(summary, 1.6) == (1.4, 0)  # after the lift: the reply asked at 2.0
