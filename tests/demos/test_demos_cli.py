"""``langmp demos``: bad input exits 2 and touches nothing; one real episode of the rule-based
planner (about 5 s here) becomes a LeRobot episode whose frames match the run's
own records."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from lerobot_reader import load_episode, load_info
from openpi_stand_in import StandIn, send_chunk, still

from langmp.agent.records import load_trajectories
from langmp.cli.main import main
from langmp.sim import SimRobot
from langmp.tasks.suite import get_task

TASK = "pick-left-chip-bag"  # the rule-based planner solves it in 6.7 s of simulated time
KEY = "observation.images.front"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--tasks", "no-such-task"], "unknown task"),
        (["--per-task", "0"], "--per-task must be in 1..1000"),
        (["--per-task", "3", "--max-seeds", "2"], "fewer than --per-task"),
        (["--method", "openpi"], "needs a running openpi policy server"),
        (["--method", "lmp"], "needs a model"),
        (["--fps", "0"], "--fps must be a whole number"),
        (["--resume"], "holds no langmp demos dataset"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(
    args: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "demos"
    assert main(["demos", "--tasks", TASK, *args, "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert message in " ".join((captured.out + captured.err).split())
    assert not out.exists() or not any(out.iterdir())


def test_a_folder_in_use_is_refused_and_only_a_demos_dataset_is_overwritten(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "demos"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert main(["demos", "--tasks", TASK, "--out", str(out)]) == 2
    assert "--out" in capsys.readouterr().err and (out / "keep.txt").read_text() == "mine"
    assert main(["demos", "--tasks", TASK, "--overwrite", "--out", str(out)]) == 2
    assert "not removed" in capsys.readouterr().err and (out / "keep.txt").read_text() == "mine"
    with pytest.raises(SystemExit) as refused:  # argparse: the two flags exclude each other
        main(["demos", "--overwrite", "--resume", "--out", str(out)])
    assert refused.value.code == 2 and (out / "keep.txt").read_text() == "mine"


def test_one_successful_episode_becomes_a_lerobot_episode_matching_its_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "demos"
    args = ["demos", "--tasks", TASK, "--per-task", "1", "--max-seeds", "1", "--out", str(out)]
    assert main(args) == 0
    assert f"{TASK}: 1/1 demonstrations" in capsys.readouterr().out
    (tried,) = [json.loads(line) for line in (out / "demos.jsonl").read_text().splitlines()]
    assert tried["success"] is True and tried["episode_index"] == 0
    summary = json.loads((out / tried["run_folder"] / "summary.json").read_text())
    assert summary["success"] is True  # the checker's verdict, on the run's record

    info = load_info(out)
    loaded = load_episode(out, 0)
    n = tried["frames"]
    assert info["total_frames"] == n == len(loaded.rows["index"]) > 50
    assert loaded.task == get_task(TASK).instruction
    np.testing.assert_allclose(loaded.rows["timestamp"], np.arange(n) / 10, atol=1e-6)

    # every state after the first is a pose the run recorded, in the order it was measured
    attempts = sorted((out / tried["run_folder"] / "attempts").glob("*.npz"))
    saved = [load_trajectories(p) for p in attempts]
    measured = np.vstack([s.measured_poses for s in saved])
    states = loaded.rows["observation.state"]
    gaps = np.abs(measured[None, :, :3] - states[1:, None, :3]).max(axis=2)
    assert gaps.min(axis=1).max() < 1e-6, "a state is no measured pose of the run"
    assert np.all(np.diff(gaps.argmin(axis=1)) > 0)
    # while the first motion runs, the action is its commanded pose one frame (0.1 s) later
    first = saved[0].commanded
    inside = np.arange(n - 1)[(np.arange(1, n) / 10) <= first.times_s[-1]]
    wanted = np.array([first.positions[round((i + 1) * 0.1 / 0.01)] for i in inside])
    np.testing.assert_allclose(loaded.rows["action"][inside], wanted, atol=2e-4)

    # the video's first frame is the task's scene as a fresh robot sees it; the arm then moves
    images = loaded.images[KEY]
    with SimRobot(get_task(TASK).scene(tried["seed"])) as robot:
        fresh = robot.render_rgb("front").astype(np.float64)
    mse = np.mean((images[0] - fresh) ** 2)
    assert 10 * np.log10(255**2 / mse) > 30
    assert np.mean(np.abs(images[-1] - fresh)) > 2.0

    # a resume of a finished run runs nothing; one with other settings is refused
    log = (out / "demos.jsonl").read_text()
    assert main([*args, "--resume"]) == 0 and (out / "demos.jsonl").read_text() == log
    assert main([*args, "--resume", "--fps", "5"]) == 2
    assert load_info(out)["total_episodes"] == 1


def test_a_task_the_method_never_solves_gets_no_episode_and_says_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """openpi driven by a stand-in that never moves: the checker fails it, nothing is written."""
    server = StandIn([send_chunk(still())])
    out = tmp_path / "demos"
    try:
        code = main(
            [
                "demos", "--tasks", TASK, "--method", "openpi", "--policy-server", server.address,
                "--time-limit", "0.3", "--per-task", "1", "--max-seeds", "1", "--out", str(out),
            ]
        )  # fmt: skip
    finally:
        server.server.shutdown()
    assert code == 1 and server.observations
    assert f"{TASK}: 0/1 demonstrations short: 1 seeds tried" in " ".join(
        capsys.readouterr().out.split()
    )
    (tried,) = [json.loads(line) for line in (out / "demos.jsonl").read_text().splitlines()]
    assert tried["success"] is False and tried["episode_index"] is None
    assert load_info(out)["total_episodes"] == 0 and not (out / "data").exists()


def test_a_kill_between_log_and_dataset_reruns_only_that_seed(tmp_path: Path) -> None:
    """A kill mid-line leaves a torn last line, which is cut; a kill after the line, before
    the episode was written, leaves a success the dataset lacks, which is forgotten. Either
    way the next seed to run is the killed one; the last line of a seed wins."""
    from langmp.demos.record import DEMOS_LOG, _drop_torn_tail, _kept, read_tried

    def line(seed: int, success: bool, episode: int | None) -> str:
        record = {"task": TASK, "seed": seed, "success": success, "check": "", "frames": 3}
        return json.dumps(record | {"run_folder": f"s{seed}", "episode_index": episode}) + "\n"

    log = tmp_path / DEMOS_LOG
    done = line(0, False, None) + line(0, True, 0) + line(1, False, None)  # seed 0 rerun once
    for tail in (line(2, True, 1)[:20], line(2, True, 1)):  # torn, then whole but unwritten
        log.write_text(done + tail)
        _drop_torn_tail(log)
        assert log.read_text().endswith("\n")
        kept = [t for t in read_tried(tmp_path) if _kept(t, 1)]  # the dataset has 1 episode
        assert [(t.seed, t.success) for t in kept] == [(0, True), (1, False)]
        assert max(t.seed for t in kept) + 1 == 2


def test_a_seed_whose_scene_cannot_be_drawn_is_logged_and_the_next_seed_runs(
    tmp_path: Path,
) -> None:
    """Seed 0 cannot be drawn; seed 1 runs (openpi on a still stand-in: short, and failed)."""
    from dataclasses import replace

    from langmp.config.options import MethodOptions
    from langmp.demos.record import DemosSpec, read_tried, record_demos
    from langmp.errors import InvalidInputError
    from langmp.methods.registry import get_method

    real = get_task(TASK)

    def scene(seed: int) -> Any:
        if seed == 0:
            raise InvalidInputError(f"scene {real.scene_name!r}: no acceptable layout for seed 0")
        return real.scene(seed)

    server = StandIn([send_chunk(still())])
    options = MethodOptions.parse(policy_server=server.address, time_limit_s=0.3)
    spec = DemosSpec(
        (replace(real, scene=scene),), get_method("openpi"), options, 1, 2, tmp_path / "demos"
    )
    try:
        (tally,) = record_demos(spec)
    finally:
        server.server.shutdown()
    assert (tally.successes, tally.seeds_tried) == (0, 2) and server.observations
    first, second = read_tried(spec.out)
    assert first.error is not None and "no acceptable layout" in first.error
    assert (second.seed, second.error, second.success) == (1, None, False) and second.frames > 1
