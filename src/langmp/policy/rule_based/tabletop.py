"""The robot the rule-based planner assumes when none is given: the MuJoCo Panda tabletop.

The same table, tool and envelope as ``langmp.sim.robot.SimRobot().description``, built
without importing MuJoCo. The planner does not use the arm's reach, so ``arm_reach`` is unset.
"""

from __future__ import annotations

from typing import Final

from langmp.robot import RobotDescription, ToolGeometry
from langmp.safety import SafetyEnvelope

TABLETOP_DESCRIPTION: Final = RobotDescription(
    name="MuJoCo Franka Panda tabletop",
    envelope=SafetyEnvelope(),
    tool=ToolGeometry(),
    table_height_m=0.0,
    table_center_xy_m=(0.4, 0.0),
    table_size_xy_m=(1.2, 1.5),
)
