"""The whole system in the simulator with the rule-based planner: the run succeeds by the
scene's own checker and leaves a complete run folder."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from langmp.agent.records import load_trajectories
from langmp.checkers import SCENE_TASKS
from langmp.models.transcript import read_events
from langmp.run import run_scene
from langmp.sim import SceneSpec
from langmp.sim.builtin_scenes import get_scene
from records_check import assert_attempt_records, decisions

SCENES = ("pick-and-place", "banana-plate-obstacle", "wipe-plate")


def _assert_complete(root: Path, n_subtasks: int, video: bool) -> dict:
    summary = json.loads((root / "summary.json").read_text())
    assert summary["finished"] and summary["success"] is True, summary["check"]
    assert summary["decomposer"] == summary["generator"] == "rule-based planner"
    assert summary["model_usage"] is None  # no model was called
    assert len(summary["subtasks"]) == n_subtasks
    assert all(s["accepted"] for s in summary["subtasks"])
    attempts = [a for s in summary["subtasks"] for a in s["attempts"]]
    for attempt in attempts:
        assert attempt["executed"] and attempt["safety"] is None
        assert (root / attempt["plot"]).stat().st_size > 10_000
        assert_attempt_records(root, attempt, control_rate_hz=500.0)
    scenes = (root / "scenes.md").read_text()
    assert scenes.count("## ") == n_subtasks + 1  # before each subtask and before "done"
    # one transcript line per decision (subtasks + "done", one DMP each) and per execution
    made = decisions(root)
    assert [(d["role"], d["source"]) for d in made] == [
        ("decomposer", "rule-based planner"),
        ("generator", "rule-based planner"),
    ] * n_subtasks + [("decomposer", "rule-based planner")]
    assert [d["subtask"] for d in made[::2]] == [s["subtask"] for s in summary["subtasks"]] + [
        "done"
    ]
    assert made[-1]["done"] is True
    events = [e["event"] for e in read_events(root / "transcript.jsonl")]
    assert events.count("execution") == len(attempts) and len(events) == len(made) + len(attempts)
    assert not list(root.rglob("*.tmp"))
    if video:
        assert (root / "video.mp4").stat().st_size > 20_000
    assert summary["timings_s"]["total"] > 0 and summary["sim_s"] > 5
    return summary


@pytest.mark.parametrize("scene", SCENES)
def test_builtin_scene_succeeds_with_the_rule_based_planner(scene: str, tmp_path: Path) -> None:
    task = SCENE_TASKS[scene].instruction
    outcome = run_scene(
        task, scene, seed=0, out=tmp_path / scene, video_fps=12.0 if scene == "wipe-plate" else None
    )
    expected = 3 if scene == "wipe-plate" else 2
    _assert_complete(outcome.folder.root, expected, video=scene == "wipe-plate")
    assert scene in outcome.summary.scene
    if scene == "banana-plate-obstacle":
        _assert_lifted_over_the_bottle(outcome.folder.root, get_scene(scene, 0))


def _assert_lifted_over_the_bottle(root: Path, spec: SceneSpec) -> None:
    """The carry passes right over the bottle with the hanging banana well above its top."""
    summary = json.loads((root / "summary.json").read_text())
    assert "touched" not in summary["check"]
    grasp, place = (
        load_trajectories(root / s["attempts"][0]["trajectory"]) for s in summary["subtasks"]
    )
    hang_m = float(grasp.commanded.positions[-1, 2])  # TCP height when the banana sat on the table
    bottle = next(o for o in spec.objects if o.name == "bottle")
    top_m = bottle.resolved_size_m[2]
    for positions in (place.commanded.positions, place.measured_poses):
        near = np.linalg.norm(positions[:, :2] - np.array(bottle.xy_m), axis=1)
        assert near.min() < 0.03  # over it, not around it
        over = positions[near < bottle.resolved_size_m[0] / 2 + 0.09, 2]  # banana half-length
        assert over.min() - hang_m > top_m + 0.04, (over.min(), hang_m, top_m)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("scene", SCENES)
def test_builtin_scene_succeeds_on_many_seeds(scene: str, seed: int, tmp_path: Path) -> None:
    task = SCENE_TASKS[scene].instruction
    outcome = run_scene(task, scene, seed=seed, out=tmp_path / f"{scene}-{seed}", plots=False)
    assert outcome.summary.success is True, outcome.summary.check
    if scene == "banana-plate-obstacle":
        _assert_lifted_over_the_bottle(outcome.folder.root, get_scene(scene, seed))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("scene", "task"),
    [
        ("pick-and-place", "pick up the red cube and place it onto the plate"),
        ("banana-plate-obstacle", "could you move the fruit to the dish"),
        ("wipe-plate", "clean the plate"),
    ],
)
def test_paraphrases_succeed(scene: str, task: str, tmp_path: Path) -> None:
    outcome = run_scene(task, scene, seed=7, out=tmp_path / scene, video_fps=None, plots=False)
    assert outcome.summary.success is True, outcome.summary.check
