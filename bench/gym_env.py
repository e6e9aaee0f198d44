"""Gymnasium env: time per ``reset`` (in place, compiled once; drawing the scene from the seed
timed apart) against building a new ``SimRobot`` per reset as before, and time per ``step``
with and without the success checker. Pinned to one core.

Run: ``.venv/bin/python bench/gym_env.py``.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import json  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402

from langmp.sim import SimRobot, TabletopEnv, get_scene  # noqa: E402

RESETS = 20
STEPS = 40


def _per_call_ms(run: Callable[[int], object]) -> float:
    start = time.perf_counter()
    for seed in range(1, RESETS + 1):
        run(seed)
    return (time.perf_counter() - start) / RESETS * 1e3


def _reset_results(scene: str, obs_mode: str) -> dict[str, float]:
    """``env.reset`` in all, and its robot part against a new ``SimRobot`` (compile, settle,
    first frame: what reset did before) on the same pre-drawn scenes."""
    env = TabletopEnv(scene, obs_mode=obs_mode)
    env.reset(seed=0)  # compiles and opens the GL context
    scenes = {seed: get_scene(scene, seed) for seed in range(1, RESETS + 1)}
    robot = env.robot
    assert robot is not None
    camera = env.camera_names[0]

    def in_place(seed: int) -> None:
        robot.reset(scenes[seed])
        if obs_mode != "state":
            robot.render(camera)

    def rebuilt(seed: int) -> None:
        with SimRobot(scenes[seed], config=env.config) as new:
            if obs_mode != "state":
                new.render(camera)

    tag = f"[{scene}, {obs_mode}]"
    results = {
        f"env_reset_ms{tag}": _per_call_ms(lambda seed: env.reset(seed=seed)),
        f"get_scene_ms{tag}": _per_call_ms(lambda seed: get_scene(scene, seed)),
        f"robot_reset_in_place_ms{tag}": _per_call_ms(in_place),
        f"new_simrobot_ms{tag}": _per_call_ms(rebuilt),
    }
    env.close()
    return results


def _step_ms(env: TabletopEnv) -> float:
    env.reset(seed=0)
    action = np.array([0.0, 0.0, -0.005, 0.0, 0.0], np.float32)
    start = time.perf_counter()
    for _ in range(STEPS):
        env.step(action)
    return (time.perf_counter() - start) / STEPS * 1e3


def main() -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    results: dict[str, float] = {}
    for obs_mode in ("state", "rgbd+segmentation"):
        results.update(_reset_results("pick-and-place", obs_mode))
    for check in (False, True):
        env = TabletopEnv("banana-plate-obstacle", check_success=check)
        results[f"step_ms[check_success={check}]"] = _step_ms(env)
        env.close()
    print(json.dumps({k: round(v, 2) for k, v in results.items()}, indent=2))


if __name__ == "__main__":
    main()
