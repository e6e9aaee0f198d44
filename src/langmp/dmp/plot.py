"""Figures of DMP trajectories with their basis activations (matplotlib, written to PNG).

Every attempt of every run writes one, so the figure is built without pyplot's global state and
with a fixed layout: ``tight_layout`` measured every tick label and took a third of the time.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from langmp.constants import CARTESIAN_DOFS, DOF_UNITS, GRIPPER
from langmp.dmp.basis import BasisKind, forcing_matrix, gated_phase, gaussian_activations
from langmp.dmp.cartesian import CartesianDMP
from langmp.trajectory import CartesianTrajectory


def plot_trajectories(
    trajectories: Sequence[CartesianTrajectory],
    labels: Sequence[str],
    dmp: CartesianDMP,
    duration_s: float,
    path: Path,
    title: str = "",
) -> Path:
    """One column per DoF: the trajectories on top, the basis activations below."""
    figure = Figure(figsize=(4 * len(CARTESIAN_DOFS), 6))
    FigureCanvasAgg(figure)
    axes = figure.subplots(
        2, len(CARTESIAN_DOFS), gridspec_kw={"height_ratios": [3, 1]}, sharex=True, squeeze=False
    )
    for dof, (name, unit) in enumerate(zip(CARTESIAN_DOFS, DOF_UNITS, strict=True)):
        top, bottom = axes[0, dof], axes[1, dof]
        for trajectory, label in zip(trajectories, labels, strict=True):
            top.plot(trajectory.times_s, trajectory.positions[:, dof], label=label)
        top.axvline(duration_s, color="0.6", linestyle=":", linewidth=1)
        top.set_title(f"{name} [{unit}]")
        top.grid(alpha=0.3)
        times = trajectories[0].times_s
        tt = times / duration_s
        if dof == GRIPPER:
            activations = forcing_matrix(tt, dmp.gripper_config, BasisKind.STEP)
            bottom.set_ylabel("step bases")
        else:
            activations = gaussian_activations(tt, dmp.config)
            bottom.plot(times, gated_phase(tt, dmp.config.gamma), "k--", linewidth=1, label="z")
            bottom.set_ylabel("psi_i, z")
        shaped = tt <= 1.0
        bottom.plot(times[shaped], activations[shaped], linewidth=0.8)
        bottom.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=7)
    if title:
        figure.suptitle(title)
    figure.subplots_adjust(
        left=0.04, right=0.99, bottom=0.09, top=0.88 if title else 0.94, wspace=0.28, hspace=0.06
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=90)
    return path
