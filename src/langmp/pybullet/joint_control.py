"""The PyBullet Panda's joint-level control: inverse kinematics on a kinematic copy of the arm,
and the position motors that track its solution.

Each tick, ``inverse_kinematics`` turns the reference pose into joint targets, seeded with the
previous tick's solution (a smooth kinematic reference, as mink's is for ``SimRobot``), and
``send_motor_commands`` sends them to the joints' position motors with the finite-difference
joint velocity as feed-forward; the fingers follow the closure with the URDF's 20 N.
"""

from __future__ import annotations

from typing import Final

import numpy as np
import pybullet as pb
import pybullet_data

from langmp.arrays import FloatArray
from langmp.constants import YAW
from langmp.pybullet.panda import (
    ARM_FORCES_NM,
    ARM_JOINTS,
    FINGER_FORCE_N,
    FINGER_JOINTS,
    FINGER_TRAVEL_M,
    TCP_LINK,
    URDF,
    tool_quaternion_xyzw,
)

POSITION_GAIN: Final = 0.3
VELOCITY_GAIN: Final = 1.0
"""PyBullet's position-motor gains (its ERP-like formulation, dimensionless)."""
IK_ITERATIONS: Final = 100
IK_RESIDUAL_M: Final = 1e-6


def load_ik_arm() -> tuple[int, int]:
    """A new headless client holding a kinematic copy of the URDF arm: (client, arm)."""
    client = pb.connect(pb.DIRECT)
    pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
    return client, pb.loadURDF(URDF, useFixedBase=True, physicsClientId=client)


def inverse_kinematics(
    ik_client: int, ik_arm: int, q_command: FloatArray, target: FloatArray
) -> FloatArray:
    """Arm joints (7,) for the TCP at ``target``, from the last command ``q_command``.

    PyBullet's IK iterates from the body's current joint state, so it runs on a kinematic
    copy (``ik_arm`` in ``ik_client``) set to the last command: the physics is untouched and the
    solution continues the reference path (0.001 mm residual; the null-space variant misses by
    about 1 mm).
    """
    for j, q in zip(ARM_JOINTS, q_command, strict=True):
        pb.resetJointState(ik_arm, j, q, physicsClientId=ik_client)
    solution = pb.calculateInverseKinematics(
        ik_arm,
        TCP_LINK,
        targetPosition=target[:3].tolist(),
        targetOrientation=tool_quaternion_xyzw(float(target[YAW])),
        maxNumIterations=IK_ITERATIONS,
        residualThreshold=IK_RESIDUAL_M,
        physicsClientId=ik_client,
    )
    return np.asarray(solution[:7], dtype=np.float64)


def send_motor_commands(
    client: int, arm: int, q_command: FloatArray, qd_command: FloatArray, closure: float
) -> None:
    """Set the arm's position motors to ``q_command`` with ``qd_command`` as velocity
    feed-forward, and the fingers to the opening of ``closure`` (0 open, 1 closed)."""
    pb.setJointMotorControlArray(
        arm,
        ARM_JOINTS,
        pb.POSITION_CONTROL,
        targetPositions=q_command.tolist(),
        targetVelocities=qd_command.tolist(),
        forces=ARM_FORCES_NM.tolist(),
        positionGains=[POSITION_GAIN] * 7,
        velocityGains=[VELOCITY_GAIN] * 7,
        physicsClientId=client,
    )
    opening = FINGER_TRAVEL_M * (1.0 - closure)
    pb.setJointMotorControlArray(
        arm,
        FINGER_JOINTS,
        pb.POSITION_CONTROL,
        targetPositions=[opening, opening],
        forces=[FINGER_FORCE_N, FINGER_FORCE_N],
        physicsClientId=client,
    )
