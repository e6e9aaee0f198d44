"""Checks of a run folder's records, shared by the end-to-end and crash tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from langmp.agent.records import load_parameters, load_trajectories
from langmp.dmp import CartesianDMP, cartesian_rollout
from langmp.models.transcript import read_events


def assert_attempt_records(root: Path, attempt: dict[str, Any], control_rate_hz: float) -> None:
    """The attempt's JSON re-rolls to the saved commanded trajectory; measurements line up."""
    saved = load_parameters(root / attempt["parameters"])
    assert saved.subtask == attempt["subtask"] and saved.attempt == attempt["attempt"]
    assert {d: w.unit for d, w in saved.weights.items()} == {
        "x": "m",
        "y": "m",
        "z": "m",
        "yaw": "rad",
        "gripper": "closure step",
    }
    assert saved.cartesian_dmp() == CartesianDMP()
    assert [saved.goal.x_m, saved.goal.y_m, saved.goal.z_m, saved.goal.yaw_rad] == attempt["goal"]
    trajectories = load_trajectories(root / attempt["trajectory"])
    again = saved.commanded()
    whole = cartesian_rollout(
        saved.parameters(), saved.start_array(), saved.cartesian_dmp(), dt_s=saved.dt_s
    )
    assert saved.settle_tolerance is not None
    assert again.n_samples <= whole.n_samples
    np.testing.assert_array_equal(again.positions, whole.positions[: again.n_samples])
    np.testing.assert_allclose(trajectories.commanded.positions, again.positions, atol=1e-12)
    np.testing.assert_allclose(trajectories.commanded.times_s, again.times_s, atol=1e-12)
    np.testing.assert_allclose(trajectories.commanded.positions[0], saved.start_array())
    measured = trajectories.measured_poses
    if not attempt["executed"]:
        assert measured.shape == (0, 5)
        return
    assert measured.shape[0] == trajectories.measured_times_s.shape[0] > 100
    np.testing.assert_allclose(np.diff(trajectories.measured_times_s), 1 / control_rate_hz)
    # the arm tracked what was commanded: it ends within a centimetre of the commanded end
    assert np.linalg.norm(measured[-1, :3] - trajectories.commanded.positions[-1, :3]) < 0.01
    assert trajectories.contact_bodies.shape == (len(trajectories.contact_times_s), 2)


def decisions(root: Path) -> list[dict[str, Any]]:
    return [e for e in read_events(root / "transcript.jsonl") if e["event"] == "decision"]
