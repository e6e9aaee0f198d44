"""A seeded noise and dropout model for depth images, to test perception against sensor realism.

Three effects of structured-light and stereo RGB-D sensors, each optional:
- axial noise that grows with distance, sigma(z) = a + b (z - z0)^2 (the Kinect model of
  Nguyen, Izadi and Lovell, 2012: a = 1.2 mm, b = 1.9 mm/m^2, z0 = 0.4 m);
- holes at depth edges: pixels next to a jump larger than ``edge_jump_m`` drop out with
  probability ``edge_dropout_prob`` (the sensor cannot match them);
- scattered holes anywhere with probability ``random_dropout_prob``.
Dropped pixels read 0, the RGBDFrame convention for "no depth".
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from langmp.camera import RGBDFrame
from langmp.errors import InvalidInputError


@dataclass(frozen=True)
class DepthNoiseModel:
    """Parameters of the noise model; the defaults resemble a consumer RGB-D camera at ~1 m."""

    sigma_base_m: float = 0.0012
    sigma_quadratic_per_m: float = 0.0019
    sigma_reference_depth_m: float = 0.4
    edge_jump_m: float = 0.01
    edge_dropout_prob: float = 0.5
    random_dropout_prob: float = 0.002

    def __post_init__(self) -> None:
        for name in ("edge_dropout_prob", "random_dropout_prob"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise InvalidInputError(f"{name} must lie in [0, 1], got {value}")
        for name in ("sigma_base_m", "sigma_quadratic_per_m", "edge_jump_m"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise InvalidInputError(f"{name} must be finite and >= 0, got {value}")

    def sigma_m(self, depth_m: NDArray[np.floating]) -> NDArray[np.float64]:
        """Axial standard deviation (m) at each depth."""
        offset = np.asarray(depth_m, dtype=np.float64) - self.sigma_reference_depth_m
        return self.sigma_base_m + self.sigma_quadratic_per_m * offset**2


def depth_edges(depth_m: NDArray[np.floating], jump_m: float) -> NDArray[np.bool_]:
    """Pixels on either side of a depth jump larger than ``jump_m`` (4-neighborhood)."""
    depth = np.where(np.isfinite(depth_m) & (depth_m > 0), depth_m, 0.0)
    edges = np.zeros(depth.shape, dtype=bool)
    horizontal = np.abs(np.diff(depth, axis=1)) > jump_m
    vertical = np.abs(np.diff(depth, axis=0)) > jump_m
    edges[:, :-1] |= horizontal
    edges[:, 1:] |= horizontal
    edges[:-1, :] |= vertical
    edges[1:, :] |= vertical
    return edges


def apply_depth_noise(
    depth_m: NDArray[np.floating], model: DepthNoiseModel, rng: np.random.Generator
) -> NDArray[np.float32]:
    """A noisy copy of ``depth_m`` (H, W); missing pixels stay missing (0)."""
    depth = np.asarray(depth_m, dtype=np.float64)
    valid = np.isfinite(depth) & (depth > 0)
    noisy = np.where(valid, depth, 0.0)
    noisy = noisy + rng.standard_normal(depth.shape) * model.sigma_m(noisy) * valid
    drop = depth_edges(depth, model.edge_jump_m) & (
        rng.random(depth.shape) < model.edge_dropout_prob
    )
    drop |= rng.random(depth.shape) < model.random_dropout_prob
    noisy[drop | ~valid | (noisy <= 0)] = 0.0
    return noisy.astype(np.float32)


def noisy_frame(frame: RGBDFrame, model: DepthNoiseModel, seed: int) -> RGBDFrame:
    """The same frame with its depth passed through ``model``, reproducibly for one ``seed``."""
    rng = np.random.default_rng(seed)
    return replace(frame, depth_m=apply_depth_noise(frame.depth_m, model, rng))
