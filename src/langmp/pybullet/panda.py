"""The Franka Panda of ``pybullet_data`` (``franka_panda/panda.urdf``): link indices, home pose,
tool geometry and envelope.

The URDF's kinematics are Franka's modified-DH chain, the same as ``langmp.sim.assets.panda``;
its tool frame ``panda_grasptarget`` sits 0.105 m below the hand (the MuJoCo model's TCP is
0.1034 m), so the wrist reach is the MuJoCo Panda's with that lift. At the home pose the hand's y
axis (the fingers' travel) points along -base y, so yaw 0 is ``Rz(yaw) Rx(pi)`` and the yaw of a
tool rotation is the MuJoCo backend's ``yaw_from_rotation``. Geometry below is read off the
URDF and its collision meshes (``meshes/collision/finger.obj``, ``hand.obj``).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Final

import numpy as np

from langmp.robot import ToolGeometry
from langmp.sim.assets.panda import (
    FLANGE_OFFSET_M,
    HOME_QPOS,
    PANDA_ARM_REACH,
    PANDA_TABLETOP_ENVELOPE,
    WRIST_YAW_MARGIN_RAD,
)

URDF: Final = "franka_panda/panda.urdf"
ARM_JOINTS: Final = tuple(range(7))
FINGER_JOINTS: Final = (9, 10)
TCP_LINK: Final = 11
"""``panda_grasptarget``, the point between the finger pads."""
BASE_LINK: Final = "panda_link0"
"""Fixed on the table: its contact with the table is not a collision."""
HAND_LINKS: Final = ("panda_link7", "panda_hand")
"""May touch objects, not the table: the hand and the wrist flange that carries it (the
contract in ``langmp.robot``)."""
FINGER_LINKS: Final = ("panda_leftfinger", "panda_rightfinger")
"""May touch anything."""
HOME_JOINTS_RAD: Final = HOME_QPOS
FINGER_TRAVEL_M: Final = 0.04
"""Each finger's prismatic joint range (URDF ``panda_finger_joint1/2``)."""
FINGER_FORCE_N: Final = 20.0
"""The URDF's finger effort limit."""
ARM_FORCES_NM: Final = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
"""The URDF's joint effort limits."""

TCP_BELOW_HAND_M: Final = 0.105
FINGER_BELOW_TCP_M: Final = 0.0584 + 0.0538 - TCP_BELOW_HAND_M
"""Finger joint origin (0.0584 m below the hand) plus the finger mesh's length, less the TCP."""
PALM_ABOVE_TCP_M: Final = TCP_BELOW_HAND_M - 0.066
"""The hand mesh ends 0.066 m below the hand frame."""
HAND_WIDTH_M: Final = 0.204
"""The hand mesh spans +-0.102 m along the fingers' travel."""

JOINT_7_LIMIT_RAD: Final = 2.9671
"""The URDF's ``panda_joint7`` range is +-2.9671 rad (the MuJoCo Panda's is +-2.8973)."""
PYBULLET_WRIST_YAW_RANGE_RAD: Final = (
    float(HOME_QPOS[6] - JOINT_7_LIMIT_RAD + WRIST_YAW_MARGIN_RAD),
    float(HOME_QPOS[6] + JOINT_7_LIMIT_RAD - WRIST_YAW_MARGIN_RAD),
)
"""``yaw - atan2(y, x)`` joint 7's limits allow, with the MuJoCo Panda's margin: about
(-2.03, 3.60) rad. PyBullet's IK also turns joints 1, 3 and 5, so the hand turns a little
further before joint 7 stops it: slow turns over the workspace (x 0.3 to 0.7 m, |y| <= 0.35 m,
z 0.05 and 0.35 m) lost the yaw (by 0.05 rad) at -2.22 rad or below and 3.80 rad or above."""

PYBULLET_PANDA_TOOL: Final = ToolGeometry(
    max_opening_m=2 * FINGER_TRAVEL_M,
    finger_below_tcp_m=FINGER_BELOW_TCP_M,
    continuous_gripper=True,
    palm_above_tcp_m=PALM_ABOVE_TCP_M,
    hand_width_m=HAND_WIDTH_M,
)
PYBULLET_PANDA_ENVELOPE: Final = replace(
    PANDA_TABLETOP_ENVELOPE,
    arm_reach=replace(PANDA_ARM_REACH, wrist_lift_m=TCP_BELOW_HAND_M + FLANGE_OFFSET_M),
    yaw_from_azimuth_range_rad=PYBULLET_WRIST_YAW_RANGE_RAD,
)
"""The MuJoCo tabletop's envelope with this URDF's wrist lift and joint-7 range: the base stands
on the table."""


def tool_quaternion_xyzw(yaw_rad: float) -> tuple[float, float, float, float]:
    """Orientation (x, y, z, w) of the tool frame pointing down at ``yaw_rad``: Rz(yaw) Rx(pi)."""
    return (float(np.cos(yaw_rad / 2)), float(np.sin(yaw_rad / 2)), 0.0, 0.0)
