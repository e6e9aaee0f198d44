"""The target tracker: the constant-velocity filter follows a sliding target with little lag,
and association keeps the track on the right object, ignoring remembered ones and far ones."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from langmp.perception.scene import SceneObject, SceneState, Visibility
from langmp.perception.tracker import (
    FilterConfig,
    TargetTracker,
    associate,
    cv_predict,
    cv_start,
    cv_update,
)
from langmp.robot import EndEffectorState


def _object(name: str, label: str, xyz: tuple[float, float, float]) -> SceneObject:
    return SceneObject(name, label, np.array(xyz), xyz[2] * 2, np.array([0.1, 0.1, 0.1]), None, 500)


def _scene(*objects: SceneObject) -> SceneState:
    ee = EndEffectorState(np.zeros(5), np.zeros(5), 0.08, 0.0)
    return SceneState(objects, ee)


def test_the_filter_converges_on_a_target_moving_at_constant_velocity() -> None:
    config = FilterConfig()
    rng = np.random.default_rng(0)
    velocity = np.array([0.03, -0.02, 0.0])
    track = cv_start(np.array([0.5, 0.0, 0.05]), 0.0, config)
    errors = []
    for k in range(1, 61):  # 3 s at 20 Hz
        t = k / 20
        truth = np.array([0.5, 0.0, 0.05]) + velocity * t
        track = cv_update(cv_predict(track, t, config), truth + rng.normal(0, 0.004, 3), config)
        errors.append(float(np.linalg.norm(track.position_m - truth)))
    assert np.mean(errors[-20:]) < 0.004  # no lag behind the moving target once converged
    np.testing.assert_allclose(track.velocity_m_s, velocity, atol=0.03)


def test_association_takes_the_nearest_seen_object_of_the_label_within_the_gate() -> None:
    bowl = _object("bowl", "bowl", (0.5, 0.0, 0.04))
    other = _object("bowl 2", "bowl", (0.56, 0.0, 0.04))
    can = _object("can", "can", (0.5, 0.01, 0.05))
    remembered = replace(_object("bowl 3", "bowl", (0.501, 0.0, 0.04)), visibility=Visibility.HELD)
    prediction = np.array([0.51, 0.0, 0.04])
    assert associate(prediction, "bowl", (other, can, remembered, bowl), 0.08) is bowl
    assert associate(np.array([0.9, 0.5, 0.0]), "bowl", (bowl, other), 0.08) is None


def test_the_tracker_follows_a_moved_target_and_only_predicts_when_it_is_hidden() -> None:
    first = _scene(_object("bowl", "bowl", (0.5, 0.0, 0.04)))
    tracker = TargetTracker(first, ["bowl"], 0.0, FilterConfig())
    for k in range(1, 21):
        moved = _scene(_object("bowl", "bowl", (0.5 + 0.002 * k, 0.0, 0.04)))
        tracks = tracker.update(moved, k / 20)
    assert abs(tracks["bowl"].position_m[0] - 0.54) < 0.004
    hidden = _scene(replace(_object("bowl", "bowl", (0.9, 0.0, 0.04)), n_pixels=50))
    before = tracks["bowl"].position_m.copy()
    tracks = tracker.update(hidden, 21 / 20)
    assert tracker.misses == 1  # a mostly hidden target is not measured
    assert abs(tracks["bowl"].position_m[0] - before[0]) < 0.01  # predicted, not jumped to 0.9
