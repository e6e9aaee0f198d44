"""The parent's side of the TrajGen API: each validated call a program makes, acted on the robot.

``detect_object`` answers from a fresh look through the same perception LMP uses (the original
detects at call time too). Every motion, waypoints or gripper, goes through
``execute_checked``: the robot's safety envelope before anything moves, its tracking watchdog
while it moves. A refusal or an abort raises ``PlanningError``, which the program sees as an
exception carrying the envelope's or watchdog's report, so it reaches the model as a
traceback.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np

from langmp.agent.execution import (
    CheckedExecution,
    describe_execution,
    execute_checked,
)
from langmp.baselines.trajgen.api import (
    ApiCall,
    CloseGripper,
    DetectObject,
    ExecuteTrajectory,
    OpenGripper,
    TaskCompleted,
    TaskFailed,
    gripper_trajectory,
    waypoint_trajectory,
)
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.robot import Robot
from langmp.trajectory import CartesianTrajectory

MotionListener = Callable[[str, CartesianTrajectory, CheckedExecution], None]
"""Told about every motion a program asked for, refused or not (for the run folder)."""

_WORDS = re.compile(r"[a-z0-9]+")
_FILLER = frozenset({"the", "a", "an", "of", "on", "in", "to", "object", "part", "its"})


def matching_objects(query: str, scene: SceneState) -> tuple[SceneObject, ...]:
    """The objects a ``detect_object`` query names: by name or label, or sharing a word with
    it ("the handle of the mug" finds the mug; object parts are not segmented)."""
    text = query.strip().lower()
    exact = [o for o in scene.objects if text in (o.name.lower(), o.label.lower())]
    if exact:
        return tuple(exact)
    words = set(_WORDS.findall(text)) - _FILLER
    return tuple(
        o
        for o in scene.objects
        if words & (set(_WORDS.findall(o.label.lower())) | set(_WORDS.findall(o.name.lower())))
    )


def detection(obj: SceneObject) -> dict[str, Any]:
    """What ``detect_object`` returns for one object (meters, radians)."""
    return {
        "name": obj.name,
        "label": obj.label,
        "position": [round(float(v), 4) for v in obj.position_m],
        "top_z": round(float(obj.top_height_m), 4),
        "orientation": None if obj.yaw_rad is None else round(float(obj.yaw_rad), 4),
        "dimensions": [round(float(v), 4) for v in obj.extent_m],
    }


def detection_line(found: dict[str, Any]) -> str:
    """What ``detect_object`` prints for one object, as the original prints it."""
    x, y, z = found["position"]
    orientation = found["orientation"]
    turn = "round (no orientation)" if orientation is None else f"{orientation:.3f} rad"
    length, width, height = found["dimensions"]
    return (
        f"{found['name']}: position [{x:.3f}, {y:.3f}, {z:.3f}] m, top at z {found['top_z']:.3f} "
        f"m, orientation {turn}, dimensions [{length:.3f}, {width:.3f}, {height:.3f}] m "
        "(length, width, height)"
    )


class RobotApi:
    """A sandbox ``Handler`` over a robot. ``completed`` / ``failed`` say whether the program
    called ``task_completed`` / ``task_failed``; after either, motions are refused.
    ``executions`` holds one line per motion that ran."""

    def __init__(
        self,
        robot: Robot[Any],
        look: Callable[[str], SceneState],
        rate_hz: float,
        on_motion: MotionListener | None = None,
    ) -> None:
        self.robot = robot
        self.look = look
        self.rate_hz = rate_hz
        self.on_motion = on_motion
        self.completed = False
        self.failed = False
        self.executions: list[str] = []

    def __call__(self, call: ApiCall) -> Any:
        if isinstance(call, DetectObject):
            return self._detect(call.object_or_object_part)
        if isinstance(call, TaskCompleted | TaskFailed):
            self.completed = isinstance(call, TaskCompleted)
            self.failed = not self.completed
            return None
        if self.completed or self.failed:
            raise PlanningError("the task was already marked as ended; the robot stays still")
        start = self.robot.end_effector_state().planning_pose
        if isinstance(call, ExecuteTrajectory):
            points = np.asarray(call.trajectory, dtype=np.float64)
            trajectory = waypoint_trajectory(points, start, self.rate_hz)
            return self._move(f"trajectory of {len(points)} poses", trajectory, start)
        closure = 1.0 if isinstance(call, CloseGripper) else 0.0
        assert isinstance(call, OpenGripper | CloseGripper)
        label = "close gripper" if closure else "open gripper"
        return self._move(label, gripper_trajectory(start, closure, self.rate_hz), start)

    def _detect(self, query: str) -> dict[str, Any]:
        scene = self.look(f"detect_object({query!r})")
        found = [detection(o) for o in matching_objects(query, scene)]
        lines = [detection_line(f) for f in found] or [
            f"no {query!r} detected; the camera sees: "
            + (", ".join(o.name for o in scene.objects) or "nothing")
        ]
        return {"lines": lines, "objects": found}

    def _move(self, label: str, trajectory: CartesianTrajectory, start: np.ndarray) -> str:
        checked = execute_checked(self.robot, trajectory, start)
        if self.on_motion is not None:
            self.on_motion(label, trajectory, checked)
        if checked.unsafe is not None:
            now = self.robot.end_effector_state().planning_pose
            raise PlanningError(
                f"{label} refused or stopped: {checked.unsafe}\nThe end effector is now at "
                f"[{now[0]:.3f}, {now[1]:.3f}, {now[2]:.3f}, {now[3]:.3f}]."
            )
        assert checked.result is not None
        line = f"{label}: {describe_execution(checked.result)}"
        self.executions.append(line)
        return line
