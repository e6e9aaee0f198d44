"""Whether the gripper can close across an object, and across which side.

Shared by the decomposer (refuse a task whose object does not fit before anything moves) and
the generator (the grasp's yaw). Widths are the perceived footprint; the tool is the robot's.
"""

from __future__ import annotations

import math
from typing import Final

from langmp.angles import wrap_half_turn
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject
from langmp.policy.goal import object_yaw
from langmp.robot import ToolGeometry

ROUND_MARGIN_M: Final = 0.005
"""Opening kept free around a round object (its perceived diameter is less certain)."""
BOX_MARGIN_M: Final = 0.01
"""Opening kept free around a box side."""


def grasp_dyaw(obj: SceneObject, tool: ToolGeometry, current_yaw_rad: float) -> float | None:
    """The yaw offset from the object's yaw to grasp across a side that fits the opening.

    None for a round object (any yaw grasps it). ``PlanningError`` names the object's size and
    the opening when no side fits.
    """
    opening = tool.max_opening_m
    if obj.yaw_rad is None:
        across = float(min(obj.extent_m[0], obj.extent_m[1]))
        if across > opening - ROUND_MARGIN_M:
            raise PlanningError(
                f"{obj.name} is {across:.3f} m across, wider than the gripper's {opening:.3f} m "
                f"opening (less a {ROUND_MARGIN_M * 1000:.0f} mm margin)"
            )
        return None
    across_y = float(obj.extent_m[1]) <= opening - BOX_MARGIN_M  # dyaw 0 closes across it
    across_x = float(obj.extent_m[0]) <= opening - BOX_MARGIN_M  # dyaw pi/2 closes across it
    if across_x and across_y:  # close across whichever side needs the smaller wrist turn
        turns = [
            abs(float(wrap_half_turn(object_yaw(obj) + d - current_yaw_rad)))
            for d in (0.0, math.pi / 2)
        ]
        return 0.0 if turns[0] <= turns[1] else math.pi / 2
    if across_y:
        return 0.0
    if across_x:
        return math.pi / 2
    raise PlanningError(
        f"{obj.name} is {obj.extent_m[0]:.3f} x {obj.extent_m[1]:.3f} m, too large for the "
        f"gripper's {opening:.3f} m opening (less a {BOX_MARGIN_M * 1000:.0f} mm margin)"
    )
