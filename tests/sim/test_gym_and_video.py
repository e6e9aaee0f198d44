"""The Gymnasium environment and video writers work end to end."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import imageio.v3 as iio
import numpy as np

import langmp.sim
from langmp.sim import SceneSpec, SimRobot, VideoRecorder, write_png


def test_tabletop_env_reset_step_render() -> None:
    assert langmp.sim.ENV_ID == "langmp/Tabletop-v0"
    env = gym.make("langmp/Tabletop-v0", render_mode="rgb_array", include_images=True)
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    obs_again, _ = env.reset(seed=3)
    assert np.array_equal(obs["ee_pose"], obs_again["ee_pose"])
    start = obs["ee_pose"].copy()
    for _ in range(10):
        obs, reward, terminated, truncated, _ = env.step(np.array([0.0, 0.0, -0.02, 0.0, 0.0]))
        assert reward == 0.0 and not terminated and not truncated
    assert obs["ee_pose"][2] < start[2] - 0.15
    assert env.render().shape == (240, 320, 3)
    env.close()


def test_video_mp4_gif_png(tmp_path: Path) -> None:
    robot = SimRobot(SceneSpec(objects=()))
    with VideoRecorder(robot, fps=20) as video:
        robot.move_to(robot.commanded_pose() + np.array([0.1, 0.1, -0.1, 0.0, 0.0]), 1.0)
    assert len(video.frames) >= 20
    assert not np.array_equal(video.frames[0], video.frames[-1])
    mp4 = video.save(tmp_path / "run.mp4")
    gif = video.save(tmp_path / "run.gif")
    png = write_png(video.frames[-1], tmp_path / "last.png")
    assert mp4.stat().st_size > 1000 and gif.stat().st_size > 1000
    assert iio.imread(png).shape == (240, 320, 3)
