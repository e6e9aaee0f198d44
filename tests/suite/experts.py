"""Expert motions for the task checkers' tests: scripted from ground-truth poses in the real
simulator, the way a person would teleoperate the arm, with no policy in the loop.

``episode(task, seed, motion)`` draws the task's scene, attaches the task's checker, runs the
motion and returns the checker's verdict; a motion gets the robot and the drawn scene.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from langmp.angles import half_turn_near
from langmp.checkers.base import CheckResult
from langmp.sim import SimRobot
from langmp.sim.objects import get_kind
from langmp.sim.scene_spec import SceneSpec
from langmp.tasks.suite import get_task

Motion = Callable[[SimRobot, SceneSpec], None]
OPEN, CLOSED = 0.0, 1.0
TRAVEL_Z_M = 0.22


def episode(task_name: str, seed: int, motion: Motion) -> CheckResult:
    task = get_task(task_name)
    scene = task.scene(seed)
    with SimRobot(scene) as robot:
        checker = task.make_checker(scene)
        checker.attach(robot)
        motion(robot, scene)
        robot.hold(0.5)
        return checker.check(robot)


def xy(robot: SimRobot, name: str) -> np.ndarray:
    return np.asarray(robot.ground_truth_object_poses()[name].position_m[:2], dtype=np.float64)


def yaw(robot: SimRobot, name: str) -> float:
    return robot.ground_truth_object_poses()[name].yaw_rad


def height_m(scene: SceneSpec, name: str) -> float:
    spec = next(o for o in scene.objects if o.name == name)
    return spec.size_m[2] if spec.size_m is not None else get_kind(spec.kind).size_m[2]


def across_yaw(robot: SimRobot, name: str, turn_rad: float = 0.0) -> float:
    """The gripper yaw that closes the fingers across the object's width (its y axis, or that
    turned by ``turn_rad``): the fingers open along the gripper's y, so the gripper turns with
    the object, by the half turn that keeps the wrist inside its range (about the azimuth)."""
    x, y = xy(robot, name)
    return half_turn_near(yaw(robot, name) + turn_rad, float(np.arctan2(y, x)))


def go(
    robot: SimRobot, x: float, y: float, z: float, yaw_rad: float, grip: float, s: float
) -> None:
    robot.move_to(np.array([x, y, z, yaw_rad, grip]), s)


def pick(
    robot: SimRobot, at_xy: np.ndarray, z_m: float, yaw_rad: float, lift_to_m: float = TRAVEL_Z_M
) -> None:
    """Open above, descend, close, lift."""
    x, y = (float(v) for v in at_xy)
    go(robot, x, y, lift_to_m, yaw_rad, OPEN, 1.5)
    go(robot, x, y, z_m, yaw_rad, OPEN, 1.0)
    go(robot, x, y, z_m, yaw_rad, CLOSED, 0.5)
    robot.hold(0.3)
    go(robot, x, y, lift_to_m, yaw_rad, CLOSED, 1.2)


def place(
    robot: SimRobot,
    at_xy: np.ndarray,
    z_m: float,
    yaw_rad: float,
    via_z_m: float = TRAVEL_Z_M,
) -> None:
    """Carry what is held at ``via_z_m``, lower it to ``z_m``, open and back off upwards."""
    x, y = (float(v) for v in at_xy)
    go(robot, x, y, via_z_m, yaw_rad, CLOSED, 2.0)
    go(robot, x, y, z_m, yaw_rad, CLOSED, 1.0)
    go(robot, x, y, z_m, yaw_rad, OPEN, 0.5)
    go(robot, x, y, via_z_m, yaw_rad, OPEN, 1.0)


def push(
    robot: SimRobot,
    start_xy: np.ndarray,
    end_xy: np.ndarray,
    z_m: float,
    yaw_rad: float,
    speed_m_s: float = 0.05,
    grip: float = CLOSED,
) -> None:
    """Lower the closed fingers at ``start_xy``, slide them to ``end_xy`` at ``z_m``, lift."""
    (x0, y0), (x1, y1) = (tuple(float(v) for v in p) for p in (start_xy, end_xy))
    go(robot, x0, y0, TRAVEL_Z_M, yaw_rad, grip, 1.5)
    go(robot, x0, y0, z_m, yaw_rad, grip, 1.0)
    distance = float(np.hypot(x1 - x0, y1 - y0))
    go(robot, x1, y1, z_m, yaw_rad, grip, max(distance / speed_m_s, 0.5))
    go(robot, x1, y1, TRAVEL_Z_M, yaw_rad, grip, 1.0)
