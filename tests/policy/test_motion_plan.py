"""MotionPlan validates like DMPParameters (one check for both); the planner's height floors sit
above the safety envelope's."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.constants import TCP_MIN_HEIGHT_M
from langmp.dmp import CartesianDMP
from langmp.errors import InvalidInputError
from langmp.policy.generator import MotionPlan
from langmp.policy.rule_based.motions.context import min_path_height_m, min_safe_height_m
from langmp.safety import SafetyEnvelope

N_BASIS = CartesianDMP().n_basis


def _plan(weights: np.ndarray, duration_s: float = 2.0, dz_m: float = 0.0) -> MotionPlan:
    return MotionPlan(weights, dz_m=dz_m, dyaw_rad=0.0, duration_s=duration_s, goal_object="cube")


def test_a_valid_plan_keeps_float_weights() -> None:
    plan = _plan(np.zeros((5, N_BASIS), dtype=np.int64))
    assert plan.weights.dtype == np.float64 and plan.weights.shape == (5, N_BASIS)


@pytest.mark.parametrize(
    ("weights", "duration_s", "dz_m", "message"),
    [
        (np.zeros((4, N_BASIS)), 2.0, 0.0, r"weights must have shape \(5, n_basis\)"),
        (np.full((5, N_BASIS), np.nan), 2.0, 0.0, "weights contains NaN or inf"),
        (np.zeros((5, N_BASIS)), 0.0, 0.0, "duration_s must be positive"),
        (np.zeros((5, N_BASIS)), float("inf"), 0.0, "duration_s must be positive"),
        (np.zeros((5, N_BASIS)), 2.0, float("nan"), "dz_m must be finite"),
    ],
)
def test_bad_plans_are_refused_with_the_dmp_messages(
    weights: np.ndarray, duration_s: float, dz_m: float, message: str
) -> None:
    with pytest.raises(InvalidInputError, match=message):
        _plan(weights, duration_s, dz_m)


@pytest.mark.parametrize("table_height_m", [0.0, -0.2])
def test_the_planner_floors_stay_above_the_envelope_floor(table_height_m: float) -> None:
    envelope = SafetyEnvelope(table_height_m=table_height_m)
    assert SafetyEnvelope().min_height_m == TCP_MIN_HEIGHT_M
    assert envelope.floor_m < min_safe_height_m(envelope) < min_path_height_m(envelope)
    assert min_path_height_m(envelope) < table_height_m + 0.02
