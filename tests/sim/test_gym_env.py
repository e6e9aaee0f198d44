"""The Gymnasium environment: check_env in every obs_mode, reset without recompiling (bit for bit),
images of the requested size with matching intrinsics, the task in ``info``, success from the
scene's checker, and GL contexts released on close."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import langmp.sim
from langmp.checkers import default_task
from langmp.errors import InvalidInputError, RendererClosedError, UnknownNameError
from langmp.safety import wrist_reach_m
from langmp.sim import SceneSpec, SimRobot, TabletopEnv, get_scene
from langmp.sim.assets.panda import PANDA_ARM_REACH
from langmp.sim.camera import intrinsics_from_fovy
from langmp.sim.gym_env import CAMERAS, OBS_MODES


def _object_positions(env: gym.Env) -> dict[str, np.ndarray]:
    robot = env.unwrapped.robot  # type: ignore[attr-defined]
    return {n: p.position_m for n, p in robot.ground_truth_object_poses().items()}


def _leaves(obs: dict, prefix: str = "") -> dict[str, np.ndarray]:
    """Every array of a (nested) observation by its path, e.g. ``images/front/rgb``."""
    out: dict[str, np.ndarray] = {}
    for key, value in obs.items():
        if isinstance(value, dict):
            out.update(_leaves(value, f"{prefix}{key}/"))
        else:
            out[prefix + key] = value
    return out


def _assert_same_obs(a: dict, b: dict) -> None:
    left, right = _leaves(a), _leaves(b)
    assert left.keys() == right.keys()
    for key in left:
        assert left[key].dtype == right[key].dtype, key
        assert np.array_equal(left[key], right[key]), key


def test_tabletop_env_reset_step_render() -> None:
    assert langmp.sim.ENV_ID == "langmp/Tabletop-v0"
    env = gym.make("langmp/Tabletop-v0", render_mode="rgb_array", obs_mode="rgbd")
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    objects = _object_positions(env)
    obs_again, info_again = env.reset(seed=3)
    assert info_again["seed"] == info["seed"] == 3
    _assert_same_obs(obs, obs_again)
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


@pytest.mark.parametrize("obs_mode", list(OBS_MODES))
def test_check_env_passes_in_every_obs_mode(obs_mode: str) -> None:
    env = TabletopEnv(
        obs_mode=obs_mode,
        camera_names=("front", "wrist"),
        image_size=(48, 64),
        render_mode="rgb_array",
    )
    check_env(env)
    obs, _ = env.reset(seed=1)
    channels = {str(c) for c in OBS_MODES[obs_mode]}
    expected = {"ee_pose", "joints", "gripper"} | {
        f"images/{cam}/{c}" for cam in ("front", "wrist") for c in channels
    }
    leaves = _leaves(obs)
    assert set(leaves) == expected
    shapes = {"rgb": (48, 64, 3), "depth": (48, 64), "segmentation": (48, 64)}
    dtypes = {"rgb": np.uint8, "depth": np.float32, "segmentation": np.int32}
    for key, value in leaves.items():
        channel = key.rsplit("/", 1)[-1]
        if channel in shapes:
            assert value.shape == shapes[channel] and value.dtype == dtypes[channel], key
    if "segmentation" in channels:  # both objects of the scene are in the front view
        assert set(np.unique(leaves["images/front/segmentation"])) == {-1, 0, 1}
    assert env.render().shape == (48, 64, 3)
    env.close()


def test_make_by_module_path_with_obs_mode_and_image_size() -> None:
    env = gym.make("langmp.sim:langmp/Tabletop-v0", obs_mode="rgb", image_size=(60, 80))
    obs, _ = env.reset(seed=0)
    assert obs["images"]["front"]["rgb"].shape == (60, 80, 3)
    assert env.observation_space["images"]["front"]["rgb"].shape == (60, 80, 3)
    env.close()


@pytest.mark.parametrize("scene", ["bottle-cap", "shirt-hanger"])  # a hinge; a fixed stand
def test_reset_reuses_the_model_and_gives_the_same_obs_bit_for_bit(scene: str) -> None:
    fresh = TabletopEnv(scene, obs_mode="rgbd+segmentation")
    used = TabletopEnv(scene, obs_mode="rgbd+segmentation")
    used.reset(seed=100)
    robot = used.robot
    assert robot is not None
    model = robot.world.model
    rng = np.random.default_rng(0)
    for seed in range(10):
        used.reset(seed=seed)
        for _ in range(2):
            used.step(np.array([*rng.uniform(-0.03, 0.03, 3), 0.2, 1.0], np.float32))
    obs_used, info_used = used.reset(seed=42)
    assert used.robot is robot and robot.world.model is model  # compiled once
    obs_fresh, info_fresh = fresh.reset(seed=42)
    assert info_used == info_fresh
    _assert_same_obs(obs_fresh, obs_used)
    action = np.array([0.02, -0.01, -0.03, 0.1, 0.5], dtype=np.float32)
    for _ in range(5):
        step_fresh, step_used = fresh.step(action), used.step(action)
        _assert_same_obs(step_fresh[0], step_used[0])
        assert step_fresh[4]["contacts"] == step_used[4]["contacts"]
    fresh.close()
    used.close()


def test_image_size_sets_the_resolution_and_the_intrinsics_follow() -> None:
    env = TabletopEnv(obs_mode="depth", camera_names=("wrist", "front"), image_size=(120, 200))
    obs, _ = env.reset(seed=0)
    assert env.robot is not None
    for name in ("wrist", "front"):
        assert obs["images"][name]["depth"].shape == (120, 200)
        intrinsics = env.robot.render(name).camera.intrinsics
        assert intrinsics == intrinsics_from_fovy(CAMERAS[name].fovy_deg, 200, 120)
        assert (intrinsics.width_px, intrinsics.height_px) == (200, 120)
    # the table in front of the robot is about 1.1 m from the front camera along its axis
    front = obs["images"]["front"]["depth"]
    assert 0.8 < float(front[60, 100]) < 1.5
    env.close()


def test_info_carries_the_instruction_scene_and_seed() -> None:
    env = TabletopEnv("wipe-plate")
    _, info = env.reset(seed=7)
    assert info == {"instruction": default_task("wipe-plate"), "scene": "wipe-plate", "seed": 7}
    assert info["instruction"] == "wipe the plate with the sponge"
    drawn = {o.name: o.xy_m for o in get_scene("wipe-plate", 7).objects}
    for name, position in _object_positions(env).items():
        assert np.linalg.norm(position[:2] - drawn[name]) < 0.005
    *_, step_info = env.step(np.zeros(5, np.float32))
    assert step_info["instruction"] == info["instruction"] and step_info["seed"] == 7
    _, unseeded = env.reset()
    assert isinstance(unseeded["seed"], int)
    env.close()
    told = TabletopEnv("fruits", instruction="pick the fruit in the middle")
    assert told.reset(seed=0)[1]["instruction"] == "pick the fruit in the middle"
    assert TabletopEnv("fruits").reset(seed=0)[1]["instruction"] is None
    custom = SceneSpec(get_scene("fruits", 0).objects[:2], name="two fruits")
    env = TabletopEnv(custom, instruction="touch the banana")
    _, info = env.reset(seed=5)
    assert info["scene"] == "two fruits" and info["instruction"] == "touch the banana"
    first = _object_positions(env)
    env.reset(seed=6)
    assert np.linalg.norm(first["banana"][:2] - _object_positions(env)["banana"][:2]) > 1e-3
    env.close()
    told.close()


def _go(env: TabletopEnv, pose: list[float], steps: int) -> tuple[float, bool, dict]:
    reward, terminated, info = 0.0, False, {}
    for _ in range(steps):
        _, reward, terminated, _, info = env.step(np.array(pose, np.float32))
        if terminated:
            break
    return float(reward), terminated, info


def test_success_from_the_scene_checker_ends_the_episode_with_a_sparse_reward() -> None:
    env = TabletopEnv(
        "pick-and-place", action_mode="absolute", step_s=0.1, check_success=True, sparse_reward=True
    )
    for seed in (0, 1):  # the second episode's checker starts afresh on the reused robot
        env.reset(seed=seed)
        assert env.robot is not None
        poses = env.robot.ground_truth_object_poses()
        cube, plate = poses["cube"], poses["plate"]
        x, y = cube.position_m[:2]
        yaw = (cube.yaw_rad + np.pi / 4) % (np.pi / 2) - np.pi / 4
        px, py = plate.position_m[:2]
        reward, done, info = _go(env, [x, y, 0.15, yaw, 0.0], 20)
        assert info["success"] is False and reward == 0.0 and not done
        _go(env, [x, y, 0.025, yaw, 0.0], 15)
        _go(env, [x, y, 0.025, yaw, 1.0], 6)
        _go(env, [x, y, 0.15, yaw, 1.0], 15)
        reward, done, info = _go(env, [px, py, 0.15, yaw, 1.0], 20)
        assert not done  # carried over the plate, not resting on it
        _go(env, [px, py, 0.07, yaw, 1.0], 10)
        reward, done, info = _go(env, [px, py, 0.07, yaw, 0.0], 10)
        if not done:
            reward, done, info = _go(env, [px, py, 0.15, yaw, 0.0], 10)
        assert done and reward == 1.0 and info["success"] is True, info.get("check")
    env.close()


def test_bad_arguments_are_refused_with_the_valid_choices() -> None:
    with pytest.raises(UnknownNameError, match="rgbd"):
        TabletopEnv(obs_mode="pointcloud")
    with pytest.raises(UnknownNameError, match="front, wrist"):
        TabletopEnv(camera_names=("top",))
    with pytest.raises(InvalidInputError, match=r"\(height, width\)"):
        TabletopEnv(image_size=(240,))
    with pytest.raises(InvalidInputError, match="positive"):
        TabletopEnv(image_size=(0, 320))
    with pytest.raises(InvalidInputError, match="check_success"):
        TabletopEnv(sparse_reward=True)
    with pytest.raises(InvalidInputError, match="no checker"):
        TabletopEnv("fruits", check_success=True)
    with pytest.raises(UnknownNameError, match="pick-and-place"):
        TabletopEnv("no such scene")
    with pytest.raises(InvalidInputError, match="rgb_array"):
        TabletopEnv(render_mode="human")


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
    assert -np.pi <= obs["ee_pose"][3] < np.pi  # observed wrapped, so it is a function of state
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


def test_env_keeps_its_robot_across_resets_and_closes_it() -> None:
    env = TabletopEnv("pick-and-place", obs_mode="rgb")
    env.reset(seed=0)
    first = env.robot
    assert first is not None
    env.reset(seed=1)
    assert env.robot is first
    first.render("front")
    env.close()
    assert env.robot is None
    with pytest.raises(RendererClosedError):
        first.render("front")
    obs, _ = env.reset(seed=1)  # a new robot after close
    assert env.robot is not None and env.robot is not first
    assert obs["images"]["front"]["rgb"].shape == (240, 320, 3)
    env.close()


@pytest.mark.parametrize("scene", ["bottle-cap", "shirt-hanger", "fruits"])
def test_robot_reset_equals_a_fresh_robot_in_the_whole_physics_state(scene: str) -> None:
    fresh = SimRobot(get_scene(scene, 7))
    reused = SimRobot(get_scene(scene, 1))
    for seed in (2, 3):
        reused.move_to(reused.commanded_pose() + np.array([0.05, 0.05, -0.1, 0.3, 1.0]), 0.5)
        reused.reset(get_scene(scene, seed))
    reused.reset(get_scene(scene, 7))
    assert np.array_equal(fresh.snapshot().world.physics, reused.snapshot().world.physics)
    assert fresh.ground_truth_contacts() == reused.ground_truth_contacts()
    move = np.array([0.05, 0.0, -0.1, 0.0, 0.0])
    first = fresh.move_to(fresh.commanded_pose() + move, 0.5)
    second = reused.move_to(reused.commanded_pose() + move, 0.5)
    assert np.array_equal(first.measured_poses, second.measured_poses)
    assert first.contacts == second.contacts
    with pytest.raises(InvalidInputError, match="only poses may change"):
        reused.reset(get_scene("pick-and-place", 0))
    fresh.close()
    reused.close()
