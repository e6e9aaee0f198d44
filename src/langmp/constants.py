"""Project-wide constants: the Cartesian degrees of freedom and their units."""

from __future__ import annotations

from typing import Final

CARTESIAN_DOFS: Final = ("x", "y", "z", "yaw", "gripper")
"""The five DoFs the generator sets weights for, in this order everywhere."""

DOF_UNITS: Final = ("m", "m", "m", "rad", "closure")
"""Units per DoF. Gripper closure is 0 (fully open) to 1 (fully closed)."""

N_CARTESIAN_DOFS: Final = len(CARTESIAN_DOFS)
X, Y, Z, YAW, GRIPPER = range(N_CARTESIAN_DOFS)

GRIPPER_MAX_OPENING_M: Final = 0.08
"""Franka Hand finger opening at closure 0; objects wider than this cannot be grasped across."""

TCP_MIN_HEIGHT_M: Final = 0.01
"""Lowest TCP height above the table top (z = 0) the safety envelope allows (the fingertips sit
about 9 mm below the TCP); planners keep their own margins above it. At this floor the closed
pads are about 1 mm up: the world counts that as touching for ink (``PAD_INK_TOLERANCE_M`` in
``langmp.sim.world``), so drawing with the closed gripper needs no lower floor."""
