"""From a generator's offsets to the DMP goal: g = (p_x, p_y, p_z + dz, p_yaw + dyaw).

Shared by the agent (which anchors every plan) and the rule-based planner (which fits its paths
to end exactly there). A parallel gripper grips the same way at yaw and yaw + pi, so the goal
yaw is taken modulo pi nearest the current yaw: the wrist never turns further than it must.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from langmp.angles import half_turn_near
from langmp.perception.scene import SceneObject, SceneState

FloatArray = NDArray[np.float64]


def object_yaw(obj: SceneObject) -> float:
    """The object's yaw, 0 for round objects (which have none)."""
    return 0.0 if obj.yaw_rad is None else float(obj.yaw_rad)


def anchor_goal(
    obj: SceneObject, dz_m: float, dyaw_rad: float, current_yaw_rad: float
) -> FloatArray:
    """The absolute goal (x_m, y_m, z_m, yaw_rad) for offsets relative to ``obj``'s pose."""
    yaw = half_turn_near(object_yaw(obj) + dyaw_rad, current_yaw_rad)
    x, y, z = (float(v) for v in obj.position_m[:3])
    return np.array([x, y, z + dz_m, yaw])


def goal_for(scene: SceneState, name: str, dz_m: float, dyaw_rad: float) -> FloatArray:
    """``anchor_goal`` for the scene object ``name``, from the scene's current gripper yaw."""
    return anchor_goal(scene.get(name), dz_m, dyaw_rad, scene.end_effector.yaw_rad)
