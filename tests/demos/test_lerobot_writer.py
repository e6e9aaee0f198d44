"""The LeRobot v3.0 writer on tiny synthetic episodes, read back the way LeRobot's loader reads
(``lerobot_reader``), and the frame sampler on the real MuJoCo tabletop across a restore."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from lerobot_reader import load_episode, load_info

from langmp.demos.frames import EpisodeFrames, FrameSampler
from langmp.demos.lerobot_v3 import LeRobotWriter, encode_video
from langmp.errors import InvalidInputError
from langmp.sim import ObjectSpec, SceneSpec, SimRobot

KEY = "observation.images.front"


def _episode(n: int, seed: int, fps: int = 10) -> EpisodeFrames:
    """A smooth gradient with a bright block moving 6 px a frame; random states and actions."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:48, 0:64]
    background = np.stack([x * 3, y * 4 + 10 * seed, (x + y) * 2], -1)
    images = np.repeat(background[None], n, axis=0).astype(np.uint8)
    for i in range(n):
        images[i, 16:32, 6 * i : 6 * i + 16] = 240
    return EpisodeFrames(
        "front",
        fps,
        np.arange(n) / fps,
        images,
        rng.normal(size=(n, 8)).astype(np.float32),
        rng.normal(size=(n, 5)).astype(np.float32),
    )


def _psnr_db(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return 10 * np.log10(255.0**2 / max(mse, 1e-12))


def test_episodes_read_back_as_lerobot_reads_them_and_resume_appends(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    episodes = [(_episode(7, 0), "put the banana on the plate"), (_episode(5, 1), "stir the pot")]
    writer = LeRobotWriter(root, 10, "panda")
    writer.create()
    writer.add_episode(*episodes[0])
    resumed = LeRobotWriter.open(root)  # a second process continues the dataset
    written = resumed.add_episode(*episodes[1])
    assert (written.episode_index, written.dataset_from_index, written.task_index) == (1, 7, 1)

    info = load_info(root)
    assert info["codebase_version"] == "v3.0" and info["fps"] == 10
    assert (info["total_episodes"], info["total_frames"], info["total_tasks"]) == (2, 12, 2)
    assert info["features"][KEY]["info"]["video.codec"] == "av1"
    start = 0
    for index, (frames, task) in enumerate(episodes):
        loaded = load_episode(root, index)
        n = len(frames)
        assert loaded.task == task
        np.testing.assert_array_equal(loaded.rows["observation.state"], frames.states)
        np.testing.assert_array_equal(loaded.rows["action"], frames.actions)
        np.testing.assert_array_equal(loaded.rows["frame_index"], np.arange(n))
        np.testing.assert_array_equal(loaded.rows["index"], np.arange(start, start + n))
        np.testing.assert_array_equal(loaded.rows["episode_index"], np.full(n, index))
        np.testing.assert_allclose(loaded.rows["timestamp"], np.arange(n) / 10, atol=1e-6)
        images = loaded.images[KEY]
        assert images.shape == frames.images.shape
        assert min(_psnr_db(a, b) for a, b in zip(images, frames.images, strict=True)) > 30
        closest = [int(np.argmax([_psnr_db(a, b) for b in frames.images])) for a in images]
        assert closest == list(range(n)), "a decoded frame is not the one at its timestamp"
        start += n

    stats = json.loads((root / "meta/stats.json").read_text())
    states = np.vstack([f.states for f, _ in episodes]).astype(np.float64)
    np.testing.assert_allclose(stats["observation.state"]["mean"], states.mean(0), rtol=1e-6)
    np.testing.assert_allclose(stats["observation.state"]["std"], states.std(0), rtol=1e-6)
    np.testing.assert_allclose(stats["observation.state"]["min"], states.min(0), rtol=1e-6)
    assert stats["observation.state"]["count"] == [12]
    assert np.asarray(stats[KEY]["mean"]).shape == (3, 1, 1)
    assert np.min(stats[KEY]["mean"]) > 0 and np.max(stats[KEY]["max"]) <= 1


def test_bad_episodes_are_refused_and_nothing_is_written(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    writer = LeRobotWriter(root, 10, "panda")
    writer.create()
    frames = _episode(4, 0)
    with pytest.raises(InvalidInputError, match="share one length"):
        EpisodeFrames("front", 10, frames.times_s, frames.images, frames.states[:3], frames.actions)
    with pytest.raises(InvalidInputError, match="20 fps; the dataset is 10 fps"):
        writer.add_episode(_episode(4, 0, fps=20), "a task")
    writer.add_episode(_episode(4, 0), "a task")
    bigger = _episode(4, 1)
    bigger = EpisodeFrames(
        "front", 10, bigger.times_s, np.zeros((4, 32, 32, 3), np.uint8), bigger.states,
        bigger.actions,
    )  # fmt: skip
    with pytest.raises(InvalidInputError, match="differ from the dataset"):
        writer.add_episode(bigger, "a task")
    assert load_info(root)["total_episodes"] == 1
    assert len(list((root / "data").glob("*/*.parquet"))) == 1


def test_the_sampler_keeps_the_branch_the_episode_kept_after_a_restore() -> None:
    with SimRobot(SceneSpec((ObjectSpec("can", "can", (0.55, 0.1)),))) as robot:
        sampler = FrameSampler(10)
        sampler.attach(robot)
        home = robot.commanded_pose()
        snapshot = robot.snapshot()
        robot.move_to(home + np.array([0.1, 0.0, -0.1, 0.0, 0.0]), 1.0)  # undone below
        robot.restore(snapshot)
        aside = home + np.array([0.0, 0.1, 0.0, 0.0, 0.0])
        robot.move_to(aside, 0.6)
        frames = sampler.frames()
    assert len(frames) == 7  # 0.0 .. 0.6 s: the undone second of motion left no frame
    np.testing.assert_allclose(frames.times_s, np.arange(7) / 10, atol=1e-9)
    assert np.all(frames.states[:, 0] < home[0] + 0.01), "a frame of the undone move was kept"
    assert frames.states[-1, 1] > home[1] + 0.05
    np.testing.assert_allclose(frames.actions[-1], aside, atol=1e-3)
    assert frames.images.shape == (7, 240, 320, 3)


def test_encoding_leaves_the_scheduling_policy_as_it_was(tmp_path: Path) -> None:
    """SVT-AV1 raises its caller to SCHED_FIFO 99 where it may (as root); every process started
    after that inherited it, and busy-waiting BLAS threads then starved the machine."""
    before = (os.sched_getscheduler(0), os.sched_getparam(0))
    encode_video(np.zeros((3, 32, 48, 3), np.uint8), tmp_path / "clip.mp4", 10)
    assert (os.sched_getscheduler(0), os.sched_getparam(0)) == before
