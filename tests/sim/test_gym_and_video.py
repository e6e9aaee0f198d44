"""The Gymnasium environment and video writers work end to end; robots release their GL contexts."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import imageio.v3 as iio
import numpy as np
import pytest

import langmp.sim
from langmp.errors import RendererClosedError
from langmp.safety import wrist_reach_m
from langmp.sim import SceneSpec, SimRobot, TabletopEnv, VideoRecorder, write_png
from langmp.sim.assets.panda import PANDA_ARM_REACH


def _object_positions(env: gym.Env) -> dict[str, np.ndarray]:
    robot = env.unwrapped.robot  # type: ignore[attr-defined]
    return {n: p.position_m for n, p in robot.ground_truth_object_poses().items()}


def test_tabletop_env_reset_step_render() -> None:
    assert langmp.sim.ENV_ID == "langmp/Tabletop-v0"
    env = gym.make("langmp/Tabletop-v0", render_mode="rgb_array", include_images=True)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    objects = _object_positions(env)
    obs_again, info_again = env.reset(seed=3)
    assert info_again["scene_seed"] == info["scene_seed"]
    assert np.array_equal(obs["rgb"], obs_again["rgb"])
    again = _object_positions(env)
    assert all(np.array_equal(objects[n], again[n]) for n in objects)
    env.reset(seed=4)
    other = _object_positions(env)
    assert set(other) == set(objects)
    assert min(np.linalg.norm(objects[n][:2] - other[n][:2]) for n in objects) > 1e-3
    start = obs_again["ee_pose"].copy()
    for _ in range(10):
        obs, reward, terminated, truncated, _ = env.step(np.array([0.0, 0.0, -0.02, 0.0, 0.0]))
        assert reward == 0.0 and not terminated and not truncated
    assert obs["ee_pose"][2] < start[2] - 0.15
    assert env.render().shape == (240, 320, 3)
    env.close()


def test_absolute_yaw_turns_the_short_way() -> None:
    env = TabletopEnv("pick-and-place", action_mode="absolute")
    env.reset(seed=0)
    assert env.robot is not None
    pose = env.robot.commanded_pose()
    for yaw in (1.5, 3.1):  # get there in turns the envelope allows
        obs, *_ = env.step(np.array([*pose[:3], yaw, 0.0]))
    assert obs["ee_pose"][3] == pytest.approx(3.1, abs=0.01)
    yaws: list[float] = []
    env.robot.add_tick_listener(lambda r: yaws.append(float(r.end_effector_state().pose[3])), 0.002)
    obs, _, _, _, info = env.step(np.array([*pose[:3], -3.1, 0.0]))
    assert info["commanded_target"][3] == pytest.approx(2 * np.pi - 3.1)
    assert len(yaws) > 10
    assert np.ptp(yaws) < 0.15  # 0.08 rad round the back, not 6.2 rad through zero
    assert np.cos(obs["ee_pose"][3] - (-3.1)) > np.cos(0.01)
    env.close()


def test_env_clips_targets_into_the_workspace() -> None:
    env = TabletopEnv("pick-and-place", action_mode="absolute")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.85, 0.0, 0.75, 0.0, 0.0]))  # box corner, out of reach
    target = info["commanded_target"]
    assert wrist_reach_m(target[None], PANDA_ARM_REACH)[0] <= PANDA_ARM_REACH.max_wrist_reach_m
    assert env.robot is not None
    assert np.linalg.norm(env.robot.commanded_pose()[:3] - target[:3]) < 0.005
    env.close()


def test_env_closes_the_robots_it_drops() -> None:
    env = TabletopEnv("pick-and-place", include_images=True)
    env.reset(seed=0)
    first = env.robot
    assert first is not None
    env.reset(seed=1)
    with pytest.raises(RendererClosedError):
        first.render("front")
    second = env.robot
    assert second is not None and second is not first
    second.render("front")
    env.close()
    assert env.robot is None
    with pytest.raises(RendererClosedError):
        second.render("front")


def test_robot_close_is_idempotent_and_a_context_manager() -> None:
    with SimRobot(SceneSpec(objects=())) as robot:
        assert robot.render("front").rgb.shape == (240, 320, 3)
    with pytest.raises(RendererClosedError, match="closed"):
        robot.render("front")
    robot.close()  # again: nothing to do
    robot.hold(0.1)  # physics still runs without cameras


def test_video_mp4_gif_png(tmp_path: Path) -> None:
    robot = SimRobot(SceneSpec(objects=()))
    with VideoRecorder(robot, fps=20) as video:
        robot.move_to(robot.commanded_pose() + np.array([0.1, 0.1, -0.1, 0.0, 0.0]), 1.0)
    assert len(video.frames) >= 20
    assert not np.array_equal(video.frames[0], video.frames[-1])
    recorded = len(video.frames)
    robot.move_to(robot.commanded_pose() + np.array([-0.1, 0.0, 0.1, 0.0, 0.0]), 1.0)
    assert len(video.frames) == recorded  # detached on exit
    mp4 = video.save(tmp_path / "run.mp4")
    gif = video.save(tmp_path / "run.gif")
    png = write_png(video.frames[-1], tmp_path / "last.png")
    assert mp4.stat().st_size > 1000 and gif.stat().st_size > 1000
    assert iio.imread(png).shape == (240, 320, 3)
