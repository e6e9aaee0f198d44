"""Success checkers for the built-in scenes. They are the simulator's checkers: they may read
ground truth through any ``langmp.ground_truth.GroundTruthRobot``; the policy never does.

``checker_for_scene(name)`` returns the checker of a built-in scene, or None.
"""

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind, TaskChecker
from langmp.checkers.on_target import ObjectOnTargetChecker
from langmp.checkers.registry import SCENE_TASKS, SceneTask, checker_for_scene, default_task
from langmp.checkers.wipe import WipeChecker

__all__ = [
    "SCENE_TASKS",
    "CheckProblem",
    "CheckResult",
    "ObjectOnTargetChecker",
    "ProblemKind",
    "SceneTask",
    "TaskChecker",
    "WipeChecker",
    "checker_for_scene",
    "default_task",
]
