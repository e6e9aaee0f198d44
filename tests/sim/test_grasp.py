"""Grasp and lift of a 5 cm, 0.1 kg box at random positions and yaws: at least 29 of 30."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.sim import ObjectSpec, SceneSpec, SimRobot


def _grasp_and_lift(x: float, y: float, yaw: float) -> bool:
    scene = SceneSpec((ObjectSpec("box", "box", (x, y), yaw, mass_kg=0.1),))
    robot = SimRobot(scene)
    grip_yaw = (yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4  # box is square: any face pair
    robot.move_to(np.array([x, y, 0.15, grip_yaw, 0.0]))
    robot.move_to(np.array([x, y, 0.025, grip_yaw, 0.0]), 1.0)
    robot.move_to(np.array([x, y, 0.025, grip_yaw, 1.0]), 0.5)
    robot.hold(0.2)
    result = robot.move_to(np.array([x, y, 0.2, grip_yaw, 1.0]), 1.0)
    robot.hold(0.5)
    box = robot.ground_truth_object_poses()["box"].position_m
    touched = {frozenset((c.body_a, c.body_b)) for c in result.contacts}
    assert frozenset(("panda_hand", "table")) not in touched
    return bool(box[2] > 0.15 and np.hypot(box[0] - x, box[1] - y) < 0.03)


def test_single_grasp_and_lift() -> None:
    assert _grasp_and_lift(0.5, 0.1, 0.7)


@pytest.mark.slow
def test_grasp_and_lift_rate() -> None:
    rng = np.random.default_rng(2024)
    successes = 0
    for _ in range(30):
        x, y = rng.uniform(0.38, 0.68), rng.uniform(-0.25, 0.25)
        successes += _grasp_and_lift(x, y, float(rng.uniform(-np.pi, np.pi)))
    assert successes >= 29
