"""Simulator speed: real-time factor of Cartesian tracking without rendering, and time per
rendered 320x240 RGB + depth + segmentation frame. Pinned to one core.

References in the same run: bare ``mj_step`` of the same model with the controls held (what
the physics alone costs), mink's own ``build_ik`` solved by ``qpsolvers`` against the
controller's ``SiteIK`` on the same configurations and targets, and one bare
``mujoco.Renderer`` RGB render of the same scene. The ratios say what the controller, the IK
and the three-image frame add. Each timing is the best of ``REPEATS`` (timeit's rule: the
fastest run is the one least disturbed by the rest of the machine).

Run: ``.venv/bin/python bench/sim_speed.py``. Floors:
- tracking cost over bare physics <= 4.65 (issue 27: "20x real time" on the machine where bare
  physics ran at 93x real time; this machine's absolute speed is printed beside it);
- circle tracking error <= 1 mm (issue 27);
- frame cost over one bare RGB render <= 2.5 (issue 27: depth and segmentation in one pass).
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import mink  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import qpsolvers  # noqa: E402

from langmp.sim import SimRobot, get_scene  # noqa: E402
from langmp.sim.assets.panda import HOME_QPOS, TCP_SITE  # noqa: E402
from langmp.sim.controller import (  # noqa: E402
    IK_DAMPING,
    POSTURE_COST,
    _ik_model,
    tcp_ik,
    tcp_target,
)
from langmp.sim.reference import circle_trajectory, sample_at  # noqa: E402

COST_OVER_PHYSICS_FLOOR = 4.65
CIRCLE_ERROR_FLOOR_MM = 1.0
FRAME_COST_FLOOR = 2.5
REPEATS = 3


def best_of(run: Callable[[], object], repeats: int = REPEATS) -> float:
    """The shortest wall time (s) of ``repeats`` calls of ``run``."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def ik_ratio(n: int = 2000) -> tuple[float, float]:
    """Seconds per IK step of mink (build_ik + qpsolvers + DAQP) and of ``SiteIK``, on the
    same configurations and targets."""
    model = _ik_model()
    configuration = mink.Configuration(model)
    limit = mink.ConfigurationLimit(model, 0.95)
    frame = mink.FrameTask(TCP_SITE, "site", position_cost=1.0, orientation_cost=1.0)
    posture = mink.PostureTask(model, cost=POSTURE_COST)
    posture.set_target(HOME_QPOS)
    ours = tcp_ik(configuration)
    configuration.update(HOME_QPOS)
    start = configuration.get_transform_frame_to_world(TCP_SITE, "site").wxyz_xyz[4:]
    targets = [tcp_target(start + np.array([0.0, 0.0005 * k, 0.0]), 0.001 * k) for k in range(n)]
    se3_targets = [mink.SE3(t) for t in targets]

    def run_mink() -> None:
        for target in se3_targets:
            frame.set_target(target)
            problem = mink.build_ik(configuration, [frame, posture], 0.002, IK_DAMPING, [limit])
            qpsolvers.solve_problem(problem, solver="daqp")

    def run_ours() -> None:
        for target in targets:
            ours.velocity(target, 0.002)

    return best_of(run_mink) / n, best_of(run_ours) / n


def main() -> int:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    robot = SimRobot(get_scene("fruits", seed=0))
    trajectory, _ = circle_trajectory((0.45, 0.0, 0.3), 0.08, 0.4, laps=4)
    robot.move_to(trajectory.positions[0], 1.5)
    at_start = robot.snapshot()
    results = []

    def track() -> None:
        robot.restore(at_start)
        results.append(robot.execute(trajectory))

    wall = best_of(track)
    result = results[-1]
    rtf = trajectory.duration_s / wall
    dt = 1.0 / robot.control_rate_hz
    reference = sample_at(trajectory, dt * np.arange(1, len(result.measured_poses) + 1))
    error = np.linalg.norm(result.measured_poses[:, :3] - reference[:, :3], axis=1)

    model = robot.world.model
    data = mujoco.MjData(model)
    steps = round(trajectory.duration_s / model.opt.timestep)

    def bare() -> None:
        mujoco.mj_copyData(data, model, robot.world.data)
        for _ in range(steps):
            mujoco.mj_step(model, data)

    robot.restore(at_start)
    bare_rtf = trajectory.duration_s / best_of(bare)
    mink_s, ours_s = ik_ratio()

    robot.render("front")  # warm up the GL context
    n = 50
    frame_ms = best_of(lambda: [robot.render("front") for _ in range(n)]) / n * 1e3
    with mujoco.Renderer(model, 240, 320) as renderer:
        renderer.update_scene(robot.world.data, camera="front")
        renderer.render()

        def bare_frames() -> None:
            for _ in range(n):
                renderer.update_scene(robot.world.data, camera="front")
                renderer.render()

        bare_frame_ms = best_of(bare_frames) / n * 1e3

    cost = bare_rtf / rtf
    frame_cost = frame_ms / bare_frame_ms
    numbers = {
        "tracking_real_time_factor": round(rtf, 2),
        "reference_bare_mj_step_rtf": round(bare_rtf, 2),
        "tracking_cost_over_bare_physics": round(cost, 2),
        "tracking_cost_floor": COST_OVER_PHYSICS_FLOOR,
        "circle_mean_error_mm": round(float(error.mean()) * 1e3, 3),
        "circle_max_error_mm": round(float(error.max()) * 1e3, 3),
        "reference_mink_ik_step_us": round(mink_s * 1e6, 1),
        "site_ik_step_us": round(ours_s * 1e6, 1),
        "ik_speedup_over_mink": round(mink_s / ours_s, 2),
        "frame_320x240_rgb_depth_seg_ms": round(frame_ms, 2),
        "reference_bare_rgb_render_ms": round(bare_frame_ms, 2),
        "frame_cost_over_bare_rgb_render": round(frame_cost, 2),
        "frame_cost_floor": FRAME_COST_FLOOR,
        "control_rate_hz": robot.control_rate_hz,
        "physics_timestep_s": robot.world.model.opt.timestep,
    }
    print(json.dumps(numbers, indent=2))
    ok = (
        cost <= COST_OVER_PHYSICS_FLOOR
        and error.max() * 1e3 <= CIRCLE_ERROR_FLOOR_MM
        and frame_cost <= FRAME_COST_FLOOR
    )
    print("PASS" if ok else "FAIL: below a floor")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
