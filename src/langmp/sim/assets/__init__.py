"""Robot models built in code with ``mujoco.MjSpec``; nothing is read from disk or downloaded."""

from langmp.sim.assets.panda import (
    ARM_JOINTS,
    FINGER_JOINTS,
    HOME_QPOS,
    MAX_GRIPPER_WIDTH_M,
    TCP_SITE,
    add_panda,
)

__all__ = [
    "ARM_JOINTS",
    "FINGER_JOINTS",
    "HOME_QPOS",
    "MAX_GRIPPER_WIDTH_M",
    "TCP_SITE",
    "add_panda",
]
