"""Expert motions for the task checkers' tests: scripted from ground-truth poses in the real
simulator, the way a person would teleoperate the arm, with no policy in the loop.

``episode(task, seed, motion)`` draws the task's scene, attaches the task's checker, runs the
motion and returns the checker's verdict; a motion gets the robot and the drawn scene.

A motion marks where each of its subtasks starts (``subtask(robot, "GRASP")``). That does
nothing, unless a ``SubtaskListener`` listens (``agreement.py``: the simulator judge judges
each subtask of the motion, to check that it agrees with the task's checker).
"""

from __future__ import annotations

from collections.abc import Callable
from contextvars import ContextVar
from typing import Protocol

import numpy as np

from langmp.angles import half_turn_near
from langmp.checkers.base import CheckResult, TaskChecker
from langmp.sim import SimRobot
from langmp.sim.objects import get_kind
from langmp.sim.scene_spec import SceneSpec
from langmp.tasks.suite import get_task

Motion = Callable[[SimRobot, SceneSpec], None]
OPEN, CLOSED = 0.0, 1.0
TRAVEL_Z_M = 0.22


class SubtaskListener(Protocol):
    """Hears an episode begin, each subtask of its motion start, and the checker's verdict."""

    def begin(
        self, task: str, seed: int, robot: SimRobot, scene: SceneSpec, checker: TaskChecker
    ) -> None: ...

    def start(self, verb: str) -> None: ...

    def end(self, result: CheckResult) -> None: ...


LISTENER: ContextVar[SubtaskListener | None] = ContextVar("subtask_listener", default=None)


def subtask(robot: SimRobot, verb: str) -> None:
    """The motion's next subtask (``GRASP``, ``PLACE``, ``PUSH``, ``WIPE``...) starts here."""
    del robot
    listener = LISTENER.get()
    if listener is not None:
        listener.start(verb)


def episode(task_name: str, seed: int, motion: Motion) -> CheckResult:
    task = get_task(task_name)
    scene = task.scene(seed)
    listener = LISTENER.get()
    with SimRobot(scene) as robot:
        checker = task.make_checker(scene)
        checker.attach(robot)
        if listener is not None:
            listener.begin(task_name, seed, robot, scene, checker)
        motion(robot, scene)
        robot.hold(0.5)
        result = checker.check(robot)
        if listener is not None:
            listener.end(result)
        return result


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
    subtask(robot, "GRASP")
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
    subtask(robot, "PLACE")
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
    subtask(robot, "PUSH")
    (x0, y0), (x1, y1) = (tuple(float(v) for v in p) for p in (start_xy, end_xy))
    go(robot, x0, y0, TRAVEL_Z_M, yaw_rad, grip, 1.5)
    go(robot, x0, y0, z_m, yaw_rad, grip, 1.0)
    distance = float(np.hypot(x1 - x0, y1 - y0))
    go(robot, x1, y1, z_m, yaw_rad, grip, max(distance / speed_m_s, 0.5))
    go(robot, x1, y1, TRAVEL_Z_M, yaw_rad, grip, 1.0)
