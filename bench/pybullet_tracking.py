"""Tracking error of the PyBullet Panda, measured as for the MuJoCo one (``bench/sim_speed.py``):
an 8 cm-radius horizontal circle at 0.4 m/s, 4 laps at z = 0.3 m, measured TCP vs the
reference sampled at each control tick. Both backends run in the same process for comparison,
with the real-time factor of tracking and the time per 320x240 RGB + depth + segmentation frame.
Pinned to one core.

Run: ``.venv/bin/python bench/pybullet_tracking.py`` (needs ``langmp[pybullet]``).
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from langmp.pybullet import PyBulletRobot  # noqa: E402
from langmp.sim import SimRobot, get_scene  # noqa: E402
from langmp.sim.reference import circle_trajectory, sample_at  # noqa: E402


def measure(robot: Any) -> dict[str, float]:
    trajectory, full_speed_s = circle_trajectory((0.45, 0.0, 0.3), 0.08, 0.4, laps=4)
    robot.move_to(trajectory.positions[0], 1.5)
    start = time.perf_counter()
    result = robot.execute(trajectory)
    wall = time.perf_counter() - start
    dt = 1.0 / robot.control_rate_hz
    times = dt * np.arange(1, len(result.measured_poses) + 1)
    reference = sample_at(trajectory, times)
    error = np.linalg.norm(result.measured_poses[:, :3] - reference[:, :3], axis=1)
    steady = error[times >= full_speed_s]
    yaw_error = np.abs(result.measured_poses[:, 3] - reference[:, 3])
    robot.render("front")  # warm up
    n = 20
    start = time.perf_counter()
    for _ in range(n):
        robot.render("front")
    return {
        "control_rate_hz": robot.control_rate_hz,
        "circle_mean_error_mm": round(float(error.mean()) * 1e3, 3),
        "circle_max_error_mm": round(float(error.max()) * 1e3, 3),
        "circle_full_speed_mean_error_mm": round(float(steady.mean()) * 1e3, 3),
        "one_tick_of_reference_motion_mm": round(0.4 * dt * 1e3, 3),
        "circle_max_yaw_error_mrad": round(float(yaw_error.max()) * 1e3, 3),
        "tracking_real_time_factor": round(trajectory.duration_s / wall, 2),
        "frame_320x240_rgb_depth_seg_ms": round((time.perf_counter() - start) / n * 1e3, 2),
    }


def main() -> int:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    scene = get_scene("fruits", seed=0)
    with PyBulletRobot(scene) as pybullet_robot, SimRobot(scene) as mujoco_robot:
        numbers = {"pybullet": measure(pybullet_robot), "mujoco": measure(mujoco_robot)}
    print(json.dumps(numbers, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
