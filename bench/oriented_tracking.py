"""The quaternion option's tracking: one DMP motion (a reach that turns the wrist by 1 rad)
executed as a yaw trajectory and as the same motion in the quaternion action space, and a
second one that also tilts the tool by 0.35 rad. Pinned to one core.

Reference in the same run: the yaw (Euler) execution of the same motion. Reported: the
wall-time ratio quaternion / Euler (best of 5 interleaved runs each: what the full orientation
target costs per tick), and for
each execution the position error and the orientation error against the reference at every
control tick.

Run: ``.venv/bin/python bench/oriented_tracking.py``.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from langmp.dmp import (  # noqa: E402
    CartesianDMP,
    DMPParameters,
    OrientationParameters,
    cartesian_rollout,
    oriented_rollout,
)
from langmp.orientation import (  # noqa: E402
    angle_between_rad,
    quaternion_exp,
    quaternion_multiply,
    tool_quaternion,
)
from langmp.sim import SceneSpec, SimRobot  # noqa: E402
from langmp.sim.reference import sample_oriented_at  # noqa: E402
from langmp.trajectory import CartesianTrajectory  # noqa: E402

REPEATS = 5


def _once(trajectory: CartesianTrajectory) -> tuple[float, float, float, float]:
    """Wall time of one execution from home, and its errors: mean and max position (m) against
    the reference at each tick, and the final orientation's angle from the last sample (rad)."""
    robot = SimRobot(SceneSpec(objects=()))
    start = time.perf_counter()
    result = robot.execute(trajectory)
    wall = time.perf_counter() - start
    assert result.completed, result.aborted_reason
    dt = 1.0 / robot.control_rate_hz
    reference = sample_oriented_at(trajectory, dt * np.arange(1, len(result.measured_poses) + 1))
    error = np.linalg.norm(result.measured_poses[:, :3] - reference[:, :3], axis=1)
    final = robot.end_effector_state().orientation_wxyz
    robot.close()
    target = (
        trajectory.orientations[-1]
        if trajectory.orientations is not None
        else tool_quaternion(float(trajectory.positions[-1, 3]))
    )
    return wall, float(error.mean()), float(error.max()), float(angle_between_rad(final, target))


def main() -> int:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    dmp = CartesianDMP()
    home = SimRobot(SceneSpec(objects=()))
    start, start_q = home.commanded_pose(), home.commanded_orientation()
    home.close()
    yaw_goal = float(start[3]) + 1.0
    weights = np.zeros((5, dmp.n_basis))
    weights[2, 2:6] = 0.15
    goal = np.array([0.55, 0.15, 0.2, yaw_goal])
    euler = cartesian_rollout(DMPParameters(weights, goal, 3.0), start, dmp, dt_s=0.01)
    plain = weights.copy()
    plain[3] = 0.0
    same = oriented_rollout(
        DMPParameters(plain, goal, 3.0),
        OrientationParameters(np.zeros((3, dmp.n_basis)), tool_quaternion(yaw_goal)),
        start,
        start_q,
        dmp,
        dt_s=0.01,
    )
    tilt = quaternion_multiply(
        quaternion_exp(np.array([0.0, 0.35, 0.0])), tool_quaternion(yaw_goal)
    )
    tilted = oriented_rollout(
        DMPParameters(plain, goal, 3.0),
        OrientationParameters(np.zeros((3, dmp.n_basis)), tilt),
        start,
        start_q,
        dmp,
        dt_s=0.01,
    )
    motions = {"euler": euler, "quaternion": same, "quaternion_tilted": tilted}
    rows: dict[str, tuple[float, float, float, float]] = {}
    for _ in range(REPEATS):  # interleaved, so that a busy machine slows every variant alike
        for name, motion in motions.items():
            run = _once(motion)
            rows[name] = run if name not in rows or run[0] < rows[name][0] else rows[name]
    numbers: dict[str, float] = {"motion_s": round(euler.duration_s, 2)}
    for name, (wall, mean, worst, turn) in rows.items():
        numbers[f"{name}_wall_s"] = round(wall, 3)
        numbers[f"{name}_mean_error_mm"] = round(mean * 1e3, 3)
        numbers[f"{name}_max_error_mm"] = round(worst * 1e3, 3)
        numbers[f"{name}_final_orientation_error_mrad"] = round(turn * 1e3, 2)
    numbers["quaternion_over_euler_wall"] = round(rows["quaternion"][0] / rows["euler"][0], 3)
    numbers["tilted_over_euler_wall"] = round(rows["quaternion_tilted"][0] / rows["euler"][0], 3)
    print(json.dumps(numbers, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
