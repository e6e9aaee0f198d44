"""``langmp dmp-demo``: a figure of one five-DoF DMP family under a few weight settings."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from langmp.constants import GRIPPER, YAW, Z
from langmp.dmp.cartesian import CartesianDMP, DMPParameters, cartesian_rollout
from langmp.dmp.plot import plot_trajectories
from langmp.trajectory import CartesianTrajectory


@dataclass(frozen=True)
class DemoResult:
    figure_path: Path
    labels: tuple[str, ...]
    trajectories: tuple[CartesianTrajectory, ...]


def demo_weight_settings(dmp: CartesianDMP) -> dict[str, np.ndarray]:
    """Named weight matrices (5, n_basis) that show what weights do."""
    n = dmp.n_basis
    centers = np.linspace(0.0, 1.0, n)
    zero = np.zeros((5, n))
    lift = zero.copy()
    lift[Z] = 0.15 * np.exp(-((centers - 0.3) ** 2) / 0.02)
    grasp = lift.copy()
    grasp[GRIPPER, int(np.argmin(np.abs(centers - 0.6)))] = 1.0
    twist = zero.copy()
    twist[1] = 0.2 * np.sin(2 * np.pi * centers)
    twist[YAW] = 0.8 * np.exp(-((centers - 0.4) ** 2) / 0.02)
    return {
        "zero weights: straight reach": zero,
        "z up early: approach from above": lift,
        "plus gripper +1 at 60 %": grasp,
        "y wave and yaw twist": twist,
    }


def run_demo(out_dir: Path, duration_s: float = 4.0, n_samples: int = 1000) -> DemoResult:
    dmp = CartesianDMP()
    start = np.array([0.40, -0.20, 0.30, 0.0, 0.0])
    goal = np.array([0.55, 0.15, 0.05, 0.6])
    settings = demo_weight_settings(dmp)
    trajectories = tuple(
        cartesian_rollout(DMPParameters(weights, goal, duration_s), start, dmp, n_samples=n_samples)
        for weights in settings.values()
    )
    labels = tuple(settings)
    path = plot_trajectories(
        trajectories,
        labels,
        dmp,
        duration_s,
        out_dir / "dmp_family.png",
        title=(
            f"5-DoF DMP family (B = {dmp.n_basis}, alpha = {dmp.config.alpha}, T = {duration_s} s)"
        ),
    )
    return DemoResult(path, labels, trajectories)
