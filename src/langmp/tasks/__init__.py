"""Success checkers for the built-in scenes. They are the simulator's checkers: they may read
ground truth (``SimRobot.ground_truth_*``); the policy never does.

``checker_for_scene(name)`` returns the checker of a built-in scene, or None.
"""

from langmp.tasks.base import CheckResult, TaskChecker
from langmp.tasks.on_target import ObjectOnTargetChecker
from langmp.tasks.registry import SCENE_TASKS, SceneTask, checker_for_scene, default_task
from langmp.tasks.wipe import WipeChecker

__all__ = [
    "SCENE_TASKS",
    "CheckResult",
    "ObjectOnTargetChecker",
    "SceneTask",
    "TaskChecker",
    "WipeChecker",
    "checker_for_scene",
    "default_task",
]
