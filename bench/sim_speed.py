"""Simulator speed: real-time factor of Cartesian tracking without rendering, and time per
rendered 320x240 RGB + depth + segmentation frame. Pinned to one core.

References in the same run: bare ``mj_step`` of the same model with the controls held (what
the physics alone costs), and one bare ``mujoco.Renderer`` RGB render of the same scene. The
ratios say what the controller and the three-image frame add.

Run: ``.venv/bin/python bench/sim_speed.py``. Floors (issue 3): RTF >= 8, frame <= 30 ms.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from langmp.sim import SimRobot, get_scene  # noqa: E402
from langmp.sim.reference import circle_trajectory, sample_at  # noqa: E402

RTF_FLOOR = 8.0
FRAME_FLOOR_MS = 30.0


def main() -> int:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    robot = SimRobot(get_scene("fruits", seed=0))
    trajectory, _ = circle_trajectory((0.45, 0.0, 0.3), 0.08, 0.4, laps=4)
    robot.move_to(trajectory.positions[0], 1.5)
    start = time.perf_counter()
    result = robot.execute(trajectory)
    wall = time.perf_counter() - start
    rtf = trajectory.duration_s / wall
    dt = 1.0 / robot.control_rate_hz
    reference = sample_at(trajectory, dt * np.arange(1, len(result.measured_poses) + 1))
    error = np.linalg.norm(result.measured_poses[:, :3] - reference[:, :3], axis=1)

    robot.render("front")  # warm up the GL context
    n = 50
    start = time.perf_counter()
    for _ in range(n):
        robot.hold(0.02)
        robot.render("front")
    hold_wall = 0.02 * n / rtf
    frame_ms = ((time.perf_counter() - start) - hold_wall) / n * 1e3

    model = robot.world.model
    data = mujoco.MjData(model)
    mujoco.mj_copyData(data, model, robot.world.data)
    steps = round(trajectory.duration_s / model.opt.timestep)
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    bare_rtf = trajectory.duration_s / (time.perf_counter() - start)

    with mujoco.Renderer(model, 240, 320) as renderer:
        renderer.update_scene(data, camera="front")
        renderer.render()
        start = time.perf_counter()
        for _ in range(n):
            renderer.update_scene(data, camera="front")
            renderer.render()
        bare_frame_ms = (time.perf_counter() - start) / n * 1e3

    numbers = {
        "tracking_real_time_factor": round(rtf, 2),
        "tracking_rtf_floor": RTF_FLOOR,
        "circle_mean_error_mm": round(float(error.mean()) * 1e3, 3),
        "circle_max_error_mm": round(float(error.max()) * 1e3, 3),
        "frame_320x240_rgb_depth_seg_ms": round(frame_ms, 2),
        "frame_ms_floor": FRAME_FLOOR_MS,
        "reference_bare_mj_step_rtf": round(bare_rtf, 2),
        "tracking_cost_over_bare_physics": round(bare_rtf / rtf, 2),
        "reference_bare_rgb_render_ms": round(bare_frame_ms, 2),
        "frame_cost_over_bare_rgb_render": round(frame_ms / bare_frame_ms, 2),
        "control_rate_hz": robot.control_rate_hz,
        "physics_timestep_s": robot.world.model.opt.timestep,
    }
    print(json.dumps(numbers, indent=2))
    ok = rtf >= RTF_FLOOR and frame_ms <= FRAME_FLOOR_MS
    print("PASS" if ok else "FAIL: below a floor")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
