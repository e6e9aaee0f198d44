"""A Franka Emika Panda written from its published kinematics, with primitive collision geometry.

Fidelity:
- Kinematics are exact: the modified-DH chain of the Franka documentation (d1 = 0.333,
  d3 = 0.316, a4 = 0.0825, a5 = -0.0825, d5 = 0.384, a7 = 0.088, flange 0.107) with the real
  joint limits. The tool center point (``TCP_SITE``) sits 0.1034 m below the flange, as on the
  real Franka Hand.
- Link masses and centres of mass follow Franka's published dynamic identification (the values
  MuJoCo Menagerie uses); inertias are diagonal approximations of the same order.
- Collision shapes are capsules and boxes that cover the real links loosely; links never collide
  with each other (only with the world), so self-collision is not simulated.
- The gripper is the Franka Hand: two fingers on slide joints, 0 to 4 cm each, mechanically
  coupled by an equality constraint and driven by one force-limited position actuator. Finger
  length is the real 5.4 cm; pads use high friction with torsional friction (condim 4).
- Joint armature and damping are small values typical of a torque-controlled arm; the arm is
  driven by joint position actuators whose gains the controller sets (joint impedance), with
  gravity compensated through the actuators (``actgravcomp``) as the Franka firmware does.
"""

from __future__ import annotations

from typing import Final

import mujoco
import numpy as np

from langmp.constants import GRIPPER_MAX_OPENING_M
from langmp.safety import ArmReach, SafetyEnvelope

ARM_JOINTS: Final = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS: Final = ("panda_finger_joint1", "panda_finger_joint2")
ARM_ACTUATORS: Final = tuple(f"panda_act{i}" for i in range(1, 8))
GRIPPER_ACTUATOR: Final = "panda_gripper"
TCP_SITE: Final = "panda_tcp"
HAND_BODY: Final = "panda_hand"
LINK_PREFIX: Final = "panda_"
HOME_QPOS: Final = np.array([0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398])
"""Franka's ready pose: gripper pointing down about 0.48 m above the table."""
MAX_GRIPPER_WIDTH_M: Final = GRIPPER_MAX_OPENING_M
GRIPPER_FORCE_N: Final = 20.0
"""Force limit of the gripper actuator (the real hand holds 70 N continuous)."""

JOINT_LIMITS_RAD: Final = np.array(
    [
        [-2.8973, 2.8973],
        [-1.7628, 1.7628],
        [-2.8973, 2.8973],
        [-3.0718, -0.0698],
        [-2.8973, 2.8973],
        [-0.0175, 3.7525],
        [-2.8973, 2.8973],
    ]
)
TORQUE_LIMITS_NM: Final = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])

SHOULDER_HEIGHT_M: Final = 0.333
"""Height of the shoulder (joint 2 axis) above the base (DH d1)."""
WRIST_OFFSET_M: Final = 0.088
"""Horizontal offset of the wrist centre (joints 5/6) from the joint-7 axis (DH a7)."""
FLANGE_OFFSET_M: Final = 0.107
"""Flange distance along the joint-7 axis from the link-7 frame."""
TCP_OFFSET_M: Final = 0.1034
"""TCP (between the finger pads) distance below the flange along the tool axis."""
MAX_WRIST_DISTANCE_M: Final = 0.7194
"""Largest shoulder-to-wrist-centre distance the chain allows (fully stretched, q4 ~ -0.47)."""
FINGER_BELOW_TCP_M: Final = 0.009
"""The fingertips sit about 9 mm below the TCP (8.6 mm measured in the model)."""

PANDA_ARM_REACH: Final = ArmReach(
    shoulder_height_m=SHOULDER_HEIGHT_M,
    wrist_lift_m=TCP_OFFSET_M + FLANGE_OFFSET_M,
    wrist_offset_m=WRIST_OFFSET_M,
    max_wrist_reach_m=0.70,
)
"""The Panda's wrist reach: 0.70 m keeps 2 cm off the stretched singularity
(``MAX_WRIST_DISTANCE_M``), where differential IK stops tracking (measured after slow 3 s moves:
0.719 m reached to 0.4 mm, 0.734 m missed by 17 mm, 0.80 m by 0.65 m). In TCP terms at y = 0:
x <= 0.78 m on the table, x <= 0.76 m at z = 0.3 m, x <= 0.40 m at z = 0.75 m."""

WRIST_YAW_MARGIN_RAD: Final = 0.15
"""Kept off joint 7's limits: ``yaw - atan2(y, x) = q7_home - q7`` holds to about 0.04 rad over
the workspace, and the IK needs room to turn."""

PANDA_WRIST_YAW_RANGE_RAD: Final = (
    float(HOME_QPOS[6] - JOINT_LIMITS_RAD[6, 1] + WRIST_YAW_MARGIN_RAD),
    float(HOME_QPOS[6] - JOINT_LIMITS_RAD[6, 0] - WRIST_YAW_MARGIN_RAD),
)
"""``yaw - atan2(y, x)`` the Panda's joint 7 can turn through, about (-1.96, 3.53) rad: at yaw
-2.8 rad straight ahead, joint 7 would need 3.6 rad, past its 2.90 rad limit; the IK then
swings the shoulder instead and the hand leaves the reference by up to metres."""

PANDA_TABLETOP_ENVELOPE: Final = SafetyEnvelope(
    arm_reach=PANDA_ARM_REACH, yaw_from_azimuth_range_rad=PANDA_WRIST_YAW_RANGE_RAD
)
"""The simulated tabletop's envelope: the base stands on the table top (z = 0)."""

# Body frames of the modified-DH chain as (pos, quat) relative to the parent.
_S = float(np.sqrt(0.5))
_CHAIN: Final = (
    ((0.0, 0.0, SHOULDER_HEIGHT_M), (1.0, 0.0, 0.0, 0.0)),
    ((0.0, 0.0, 0.0), (_S, -_S, 0.0, 0.0)),
    ((0.0, -0.316, 0.0), (_S, _S, 0.0, 0.0)),
    ((0.0825, 0.0, 0.0), (_S, _S, 0.0, 0.0)),
    ((-0.0825, 0.384, 0.0), (_S, -_S, 0.0, 0.0)),
    ((0.0, 0.0, 0.0), (_S, _S, 0.0, 0.0)),
    ((WRIST_OFFSET_M, 0.0, 0.0), (_S, _S, 0.0, 0.0)),
)
# mass (kg), centre of mass (m), diagonal inertia (kg m^2) per link 1..7.
_INERTIALS: Final = (
    (4.970684, (0.003875, 0.002081, -0.04762), (0.0703, 0.0706, 0.0091)),
    (0.646926, (-0.003141, -0.02872, 0.003495), (0.0080, 0.0281, 0.0260)),
    (3.228604, (0.027518, 0.039252, -0.066502), (0.0372, 0.0362, 0.0108)),
    (3.587895, (-0.05317, 0.104419, 0.027454), (0.0259, 0.0196, 0.0283)),
    (1.225946, (-0.011953, 0.041065, -0.038437), (0.0355, 0.0295, 0.0086)),
    (1.666555, (0.060149, -0.014117, -0.010517), (0.0020, 0.0044, 0.0054)),
    (0.735522, (0.010517, -0.004252, 0.061597), (0.0125, 0.0100, 0.0048)),
)
# Capsules (radius, from, to) covering each link 1..7 in its own frame.
_CAPSULES: Final = (
    ((0.06, (0, 0, -0.19), (0, 0, -0.02)),),
    ((0.06, (0, 0, -0.06), (0, 0, 0.06)), (0.06, (0, 0, 0), (0, -0.20, 0))),
    ((0.055, (0, 0, -0.15), (0, 0, -0.02)), (0.055, (0.0825, 0, -0.05), (0.0825, 0, 0.05))),
    ((0.055, (0, 0, -0.05), (0, 0, 0.05)), (0.055, (-0.0825, 0.0, 0), (-0.0825, 0.25, 0))),
    ((0.05, (0, 0, -0.26), (0, 0, -0.05)), (0.045, (0, 0.08, -0.22), (0, 0.08, -0.10))),
    ((0.05, (0, 0, -0.04), (0, 0, 0.02)), (0.045, (0, 0, 0), (0.088, 0, 0))),
    ((0.045, (0, 0, -0.01), (0, 0, 0.08)),),
)
_ARM_DAMPING: Final = (1.0, 1.0, 1.0, 1.0, 0.5, 0.5, 0.5)
_ARM_ARMATURE: Final = (0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05)
_ROBOT_RGBA: Final = (0.92, 0.92, 0.94, 1.0)
_DARK_RGBA: Final = (0.2, 0.2, 0.22, 1.0)

ROBOT_CONTYPE: Final = 2
"""Robot geoms collide with the world and objects (contype 1) but never with each other."""
ROBOT_CONAFFINITY: Final = 1


def _capsule(body: mujoco.MjsBody, radius: float, a: tuple, b: tuple, rgba: tuple) -> None:
    body.add_geom(
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[radius, 0.0, 0.0],
        fromto=[*a, *b],
        rgba=list(rgba),
        contype=ROBOT_CONTYPE,
        conaffinity=ROBOT_CONAFFINITY,
    )


def _add_finger(
    hand: mujoco.MjsBody, name: str, joint: str, quat: tuple, with_joint: bool = True
) -> None:
    finger = hand.add_body(name=name, pos=[0.0, 0.0, 0.0584], quat=list(quat))
    finger.explicitinertial = True
    finger.mass = 0.05
    finger.ipos = [0.0, 0.01, 0.027]
    finger.inertia = [1.5e-5, 1.5e-5, 5e-6]
    if with_joint:
        finger.add_joint(
            name=joint,
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[0.0, 1.0, 0.0],
            range=[0.0, MAX_GRIPPER_WIDTH_M / 2],
            damping=5.0,
            armature=0.1,
        )
    # The finger body (no contact) and its rubber pad (contact) whose inner face is at y = 0.
    finger.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.01, 0.008, 0.014],
        pos=[0.0, 0.016, 0.014],
        rgba=list(_ROBOT_RGBA),
        contype=0,
        conaffinity=0,
    )
    finger.add_geom(
        name=f"{name}_pad",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.011, 0.006, 0.0135],
        pos=[0.0, 0.006, 0.0405],
        rgba=list(_DARK_RGBA),
        contype=ROBOT_CONTYPE,
        conaffinity=ROBOT_CONAFFINITY,
        friction=[1.5, 0.02, 0.002],
        condim=4,
        solref=[0.01, 1.0],
        solimp=[0.95, 0.99, 0.001, 0.5, 2.0],
    )


def _make_position(act: mujoco.MjsActuator, kp: float, kv: float) -> None:
    """A position servo ``kp (ctrl - q) - kv qdot`` (``set_to_position`` is not in MuJoCo 3.3)."""
    act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    gain = np.zeros(len(act.gainprm))
    gain[0] = kp
    bias = np.zeros(len(act.biasprm))
    bias[1], bias[2] = -kp, -kv
    act.gainprm = gain
    act.biasprm = bias


def add_panda(
    spec: mujoco.MjSpec,
    base_pos_m: tuple[float, float, float] = (0, 0, 0),
    kinematic_only: bool = False,
) -> None:
    """Add the Panda with its hand to ``spec`` with its base at ``base_pos_m`` in the world.

    ``kinematic_only`` leaves out finger joints, the coupling constraint and the actuators: the
    7-DoF arm that differential IK works on.
    """
    # MjSpec reads joint ranges in degrees unless told otherwise.
    angle_scale = 180.0 / np.pi if spec.compiler.degree else 1.0
    base = spec.worldbody.add_body(name=f"{LINK_PREFIX}link0", pos=list(base_pos_m))
    base.explicitinertial = True
    base.mass = 0.629769
    base.ipos = [-0.041018, -0.00014, 0.049974]
    base.inertia = [0.00315, 0.00388, 0.004285]
    base.add_geom(
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.075, 0.07, 0.0],
        pos=[-0.02, 0.0, 0.07],
        rgba=list(_ROBOT_RGBA),
        contype=0,
        conaffinity=0,
    )
    parent = base
    for i, ((pos, quat), (mass, com, inertia), capsules) in enumerate(
        zip(_CHAIN, _INERTIALS, _CAPSULES, strict=True)
    ):
        link = parent.add_body(name=f"{LINK_PREFIX}link{i + 1}", pos=list(pos), quat=list(quat))
        link.explicitinertial = True
        link.mass = mass
        link.ipos = list(com)
        link.inertia = list(inertia)
        link.gravcomp = 1.0
        link.add_joint(
            name=ARM_JOINTS[i],
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0.0, 0.0, 1.0],
            range=list(JOINT_LIMITS_RAD[i] * angle_scale),
            damping=_ARM_DAMPING[i],
            armature=_ARM_ARMATURE[i],
            actgravcomp=True,
        )
        for radius, a, b in capsules:
            _capsule(link, radius, a, b, _DARK_RGBA if i == 6 else _ROBOT_RGBA)
        parent = link
    hand_quat = [0.9238795, 0.0, 0.0, -0.3826834]
    hand = parent.add_body(name=HAND_BODY, pos=[0.0, 0.0, FLANGE_OFFSET_M], quat=hand_quat)
    hand.explicitinertial = True
    hand.mass = 0.73
    hand.ipos = [-0.01, 0.0, 0.03]
    hand.inertia = [0.001, 0.0025, 0.0017]
    hand.gravcomp = 1.0
    hand.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.025, 0.1, 0.03],
        pos=[0.0, 0.0, 0.028],
        rgba=list(_ROBOT_RGBA),
        contype=ROBOT_CONTYPE,
        conaffinity=ROBOT_CONAFFINITY,
    )
    hand.add_site(
        name=TCP_SITE, pos=[0.0, 0.0, TCP_OFFSET_M], size=[0.005, 0.0, 0.0], rgba=[1, 0, 0, 0]
    )
    joints = not kinematic_only
    _add_finger(hand, f"{LINK_PREFIX}left_finger", FINGER_JOINTS[0], (1, 0, 0, 0), joints)
    _add_finger(hand, f"{LINK_PREFIX}right_finger", FINGER_JOINTS[1], (0, 0, 0, 1), joints)
    if kinematic_only:
        return
    coupling = spec.add_equality(
        type=mujoco.mjtEq.mjEQ_JOINT,
        name1=FINGER_JOINTS[0],
        name2=FINGER_JOINTS[1],
        solref=[0.005, 1.0],
    )
    # q2 = 0 + 1 * q1; the length of ``data`` differs between MuJoCo 3.3 and 4.x.
    coefficients = np.zeros(len(coupling.data))
    coefficients[1] = 1.0
    coupling.data = coefficients
    for i, joint in enumerate(ARM_JOINTS):
        act = spec.add_actuator(name=ARM_ACTUATORS[i], target=joint)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        _make_position(act, kp=1000.0, kv=50.0)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-TORQUE_LIMITS_NM[i], TORQUE_LIMITS_NM[i]]
    grip = spec.add_actuator(name=GRIPPER_ACTUATOR, target=FINGER_JOINTS[0])
    grip.trntype = mujoco.mjtTrn.mjTRN_JOINT
    _make_position(grip, kp=1000.0, kv=20.0)
    grip.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    grip.forcerange = [-GRIPPER_FORCE_N, GRIPPER_FORCE_N]
    grip.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    grip.ctrlrange = [0.0, MAX_GRIPPER_WIDTH_M / 2]
