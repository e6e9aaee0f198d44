"""Following one object from frame to frame: association and a constant-velocity filter.

LMP-Adapt moves a running DMP's goal with its target (the paper uses a video segmentation and
tracking model). Each look gives the scene's objects; ``associate`` picks the one that
continues the track (same label, nearest the prediction, within a gate), and a Kalman filter
with a constant-velocity model (``cv_predict``, ``cv_update``: state (position_m (3,),
velocity_m_s (3,)) smooths it. ``TargetTracker`` keeps one track per target name.
``without_vanished`` forgets a remembered object whose place the camera sees empty.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from langmp.arrays import FloatArray
from langmp.camera import RGBDFrame, project_points
from langmp.errors import InvalidInputError
from langmp.perception.scene import SceneObject, SceneState, Visibility


@dataclass(frozen=True)
class TrackState:
    """Filter state: ``mean`` (6,) = position_m (3,) then velocity_m_s (3,); ``cov`` (6, 6);
    ``time_s`` the time it describes."""

    mean: FloatArray = field(repr=False)
    cov: FloatArray = field(repr=False)
    time_s: float

    @property
    def position_m(self) -> FloatArray:
        return self.mean[:3]

    @property
    def velocity_m_s(self) -> FloatArray:
        return self.mean[3:]


@dataclass(frozen=True)
class FilterConfig:
    """``accel_std_m_s2``: the white acceleration that the constant-velocity model allows;
    ``measurement_std_m``: perception's position noise; ``gate_m``: the farthest a detection may
    lie from the prediction and still continue the track."""

    accel_std_m_s2: float = 0.3
    measurement_std_m: float = 0.004
    gate_m: float = 0.08

    def __post_init__(self) -> None:
        if not (self.accel_std_m_s2 > 0 and self.measurement_std_m > 0 and self.gate_m > 0):
            raise InvalidInputError(f"filter settings must be > 0, got {self}")


def cv_start(position_m: FloatArray, time_s: float, config: FilterConfig) -> TrackState:
    """A track at rest at a first detection, its velocity unknown (1 m/s standard deviation)."""
    cov = np.diag([config.measurement_std_m**2] * 3 + [1.0] * 3)
    return TrackState(np.concatenate((np.asarray(position_m, float), np.zeros(3))), cov, time_s)


def cv_predict(state: TrackState, time_s: float, config: FilterConfig) -> TrackState:
    """The state propagated to ``time_s`` (constant velocity, white-acceleration noise)."""
    dt = time_s - state.time_s
    if dt < 0:
        raise InvalidInputError(f"cannot predict backwards: {state.time_s} -> {time_s}")
    f = np.eye(6)
    f[:3, 3:] = dt * np.eye(3)
    q1 = np.array([[dt**4 / 4, dt**3 / 2], [dt**3 / 2, dt**2]]) * config.accel_std_m_s2**2
    q = np.kron(q1, np.eye(3))
    return TrackState(f @ state.mean, f @ state.cov @ f.T + q, time_s)


def cv_update(state: TrackState, position_m: FloatArray, config: FilterConfig) -> TrackState:
    """The state corrected by one position measurement at its own time."""
    h = np.hstack((np.eye(3), np.zeros((3, 3))))
    s = h @ state.cov @ h.T + config.measurement_std_m**2 * np.eye(3)
    gain = state.cov @ h.T @ np.linalg.inv(s)
    innovation = np.asarray(position_m, float) - h @ state.mean
    cov = (np.eye(6) - gain @ h) @ state.cov
    return TrackState(state.mean + gain @ innovation, 0.5 * (cov + cov.T), state.time_s)


def associate(
    predicted_m: FloatArray, label: str, candidates: Sequence[SceneObject], gate_m: float
) -> SceneObject | None:
    """The candidate seen in this frame with ``label`` nearest ``predicted_m`` (horizontally),
    if within ``gate_m``; objects only remembered, not seen, never continue a track."""
    best: SceneObject | None = None
    best_m = gate_m
    for obj in candidates:
        if obj.label != label or obj.visibility is not Visibility.SEEN:
            continue
        distance = float(np.linalg.norm(obj.position_m[:2] - predicted_m[:2]))
        if distance <= best_m:
            best, best_m = obj, distance
    return best


class TargetTracker:
    """Tracks of the named objects of a first look, updated by each later look."""

    def __init__(
        self, scene: SceneState, names: Sequence[str], time_s: float, config: FilterConfig
    ) -> None:
        self.config = config
        self._labels = {n: scene.get(n).label for n in names}
        self._pixels = {n: scene.get(n).n_pixels for n in names}
        self.tracks = {n: cv_start(scene.get(n).position_m[:3], time_s, config) for n in names}
        self.misses = 0

    def update(self, scene: SceneState, time_s: float) -> dict[str, TrackState]:
        """Predict every track to ``time_s`` and correct it by its detection in ``scene``, if
        one continues it (seen, with at least half the pixels of the first look: a target the
        arm hides is predicted, not measured)."""
        for name, track in self.tracks.items():
            predicted = cv_predict(track, time_s, self.config)
            found = associate(
                predicted.position_m, self._labels[name], scene.objects, self.config.gate_m
            )
            if found is not None and found.n_pixels >= 0.5 * self._pixels[name]:
                predicted = cv_update(predicted, found.position_m[:3], self.config)
            else:
                self.misses += 1
            self.tracks[name] = predicted
        return dict(self.tracks)


def seen_gone(obj: SceneObject, frame: RGBDFrame, margin_m: float = 0.03) -> bool:
    """Whether ``frame`` sees through where ``obj`` would be: at its top's center and its
    middle, every pixel in the image measures a depth beyond the object by ``margin_m`` (the
    table or the floor behind it). Something in front (the arm) proves nothing, so it is kept."""
    center = np.asarray(obj.position_m, dtype=np.float64)
    points = np.array([[center[0], center[1], obj.top_height_m], [center[0], center[1], center[2]]])
    uv, expected_m = project_points(points, frame.camera)
    h, w = frame.depth_m.shape
    inside = (expected_m > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    if not np.any(inside):
        return False
    measured = frame.depth_m[uv[inside, 1].astype(int), uv[inside, 0].astype(int)]
    valid = np.isfinite(measured) & (measured > 0)
    return bool(np.all(valid) and np.all(measured > expected_m[inside] + margin_m))


def without_vanished(scene: SceneState, frame: RGBDFrame) -> tuple[SceneState, tuple[str, ...]]:
    """``scene`` less the objects the memory keeps as hidden but ``frame`` sees gone (an
    obstacle taken away), and their names. The perception memory keeps what it does not see;
    a motion adapting to the scene must also notice what left it."""
    gone = tuple(
        o.name
        for o in scene.objects
        if o.visibility is Visibility.HIDDEN and o.name != scene.held_object and seen_gone(o, frame)
    )
    if not gone:
        return scene, ()
    kept = tuple(o for o in scene.objects if o.name not in gone)
    return replace(scene, objects=kept), gone
