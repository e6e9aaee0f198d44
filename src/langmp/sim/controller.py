"""Cartesian control of the Panda: mink differential IK, then joint impedance.

Each control tick turns an end-effector target (x, y, z, yaw, gripper) into joint commands:

1. ``mink``'s differential-IK step (``langmp.sim.ik.SiteIK``: the same QP, assembled directly)
   is solved on a kinematic copy of the arm for the target pose
   (gripper pointing down, rotated by yaw about base z; with the quaternion option a target
   of 9 numbers, whose last four are the full tool orientation (w, x, y, z), which then
   replaces "down, turned by yaw"), starting from the *commanded* joint
   configuration, not the measured one. The IK configuration is therefore an exact kinematic
   reference trajectory, and its velocity ``v`` is the joint velocity feed-forward.
2. The arm's position actuators implement joint impedance
   ``tau = Kp (q_ik - q) + Kd (v - qdot) + M(q) a`` where the velocity feed-forward ``Kd v`` and
   the inertial feed-forward ``M a`` (``a`` = finite difference of ``v``) enter as a set-point
   offset, so the torque limit clamps the whole command. Gravity is compensated through the
   actuators (``actgravcomp``), as the Franka firmware does; MuJoCo integrates damping implicitly.

Without the velocity feed-forward the arm lags the reference by centimetres at 0.4 m/s.
See https://github.com/kevinzakka/mink and MuJoCo's ``implicitfast`` integrator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Final

import mink
import mujoco
import numpy as np

from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, YAW
from langmp.sim.assets.panda import (
    ARM_ACTUATORS,
    ARM_JOINTS,
    FINGER_JOINTS,
    GRIPPER_ACTUATOR,
    HOME_QPOS,
    MAX_GRIPPER_WIDTH_M,
    TCP_SITE,
    add_panda,
)
from langmp.sim.ik import HingeConfigurationLimit, SiteIK, consecutive

ORIENTED_TARGET_START: Final = 5
"""Where a 9-number control target's orientation (w, x, y, z) begins."""

DOWN: Final = np.diag([1.0, -1.0, -1.0])
"""TCP orientation at yaw 0: tool z points down, fingers close along base y."""


def tcp_rotation(yaw_rad: float) -> FloatArray:
    """Rotation (3, 3) of a downward-pointing gripper turned by ``yaw_rad`` about base z."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return rz @ DOWN


def yaw_from_rotation(rotation: FloatArray) -> float:
    """Yaw (rad, in (-pi, pi]) of a TCP rotation; exact when the gripper points down."""
    return math.atan2(rotation[1, 0], rotation[0, 0])


HOME_Q7_RAD: Final = float(HOME_QPOS[6])


def wrist_yaw_rad(xy_m: FloatArray, q7_rad: float) -> float:
    """The yaw that joint 7 at ``q7_rad`` gives a downward gripper at ``xy_m``, on the branch
    the arm turns through: ``yaw - atan2(y, x) = q7_home - q7`` (to about 0.02 rad over the
    workspace). The wrapped yaw is unwrapped near it."""
    return HOME_Q7_RAD - q7_rad + math.atan2(xy_m[1], xy_m[0])


def tcp_target(position_m: FloatArray, yaw_rad: float, out: FloatArray | None = None) -> FloatArray:
    """The TCP pose (w, x, y, z, x, y, z) at ``position_m`` turned like ``tcp_rotation(yaw_rad)``,
    built from its quaternion (0, cos(yaw / 2), sin(yaw / 2), 0): no matrix-to-quaternion
    conversion every control tick. Written into ``out`` (7,) when given."""
    pose = np.empty(7) if out is None else out
    half = 0.5 * yaw_rad
    pose[0], pose[1], pose[2], pose[3] = 0.0, math.cos(half), math.sin(half), 0.0
    pose[4:] = position_m[:3]
    return pose


def gripper_width_m(closure: float) -> float:
    """Finger opening for a closure in [0, 1] (0 = fully open)."""
    return MAX_GRIPPER_WIDTH_M * (1.0 - min(max(float(closure), 0.0), 1.0))


@dataclass(frozen=True)
class ImpedanceGains:
    """Joint stiffness (N m / rad) and damping (N m s / rad) for joints 1..7."""

    stiffness: FloatArray = field(
        default_factory=lambda: np.array([3000.0, 3000.0, 3000.0, 3000.0, 1200.0, 1200.0, 600.0])
    )
    damping: FloatArray = field(
        default_factory=lambda: np.array([120.0, 120.0, 120.0, 120.0, 40.0, 40.0, 20.0])
    )


@dataclass(frozen=True)
class ControllerState:
    """The controller's memory: commanded IK joint configuration and velocity (7 arm joints)."""

    q_ik: FloatArray
    velocity: FloatArray


POSTURE_COST: Final = 1e-3
"""The posture task's cost (home configuration), against 1 for the TCP's position and
orientation: it only picks among the arm's null-space motions."""
IK_DAMPING: Final = 1e-6
"""Levenberg-Marquardt damping of the IK step."""


def tcp_ik(configuration: mink.Configuration) -> SiteIK:
    """The controller's IK step on ``configuration`` (of ``_ik_model()``): the TCP frame task
    (position and orientation cost 1), the posture task towards home and the joint limits."""
    model = configuration.model
    return SiteIK(
        configuration,
        model.site(TCP_SITE).id,
        HOME_QPOS,
        HingeConfigurationLimit(model),
        position_cost=1.0,
        orientation_cost=1.0,
        posture_cost=POSTURE_COST,
        damping=IK_DAMPING,
    )


def _ik_model() -> mujoco.MjModel:
    spec = mujoco.MjSpec()
    add_panda(spec, kinematic_only=True)
    return spec.compile()


class CartesianController:
    """Turns Cartesian targets into actuator commands for the Panda in ``model``."""

    def __init__(
        self,
        model: mujoco.MjModel,
        control_dt_s: float,
        gains: ImpedanceGains | None = None,
    ) -> None:
        self.control_dt_s = control_dt_s
        self.gains = gains or ImpedanceGains()
        self._qadr = consecutive(np.array([model.joint(j).qposadr[0] for j in ARM_JOINTS]))
        self._model = model
        self._dadr = consecutive(np.array([model.joint(j).dofadr[0] for j in ARM_JOINTS]))
        self._qacc = np.zeros(model.nv)
        """Zero but for the arm's joint accelerations, which ``command`` writes."""
        self._torque = np.zeros(model.nv)
        self._pose = np.empty(7)
        self._fadr = np.array([model.joint(j).qposadr[0] for j in FINGER_JOINTS])
        act = np.array([model.actuator(a).id for a in ARM_ACTUATORS])
        self._act = consecutive(act)
        self._grip = model.actuator(GRIPPER_ACTUATOR).id
        for i, actuator in enumerate(act):
            kp, kd = float(self.gains.stiffness[i]), float(self.gains.damping[i])
            model.actuator_gainprm[actuator, 0] = kp
            model.actuator_biasprm[actuator, 1] = -kp
            model.actuator_biasprm[actuator, 2] = -kd
        ik_model = _ik_model()
        self._config = mink.Configuration(ik_model)
        self._ik = tcp_ik(self._config)
        self._velocity = np.zeros(ik_model.nv)
        self.reset(HOME_QPOS)

    def reset(self, arm_qpos_rad: FloatArray) -> None:
        """Make the commanded configuration equal to ``arm_qpos_rad`` (7,)."""
        self._config.update(np.array(arm_qpos_rad, dtype=np.float64))
        self._velocity[:] = 0.0

    @property
    def state(self) -> ControllerState:
        return ControllerState(q_ik=self._config.q.copy(), velocity=self._velocity.copy())

    def set_state(self, state: ControllerState) -> None:
        self._config.update(state.q_ik.copy())
        self._velocity = state.velocity.copy()

    def commanded_pose(self) -> FloatArray:
        """The pose (x, y, z, yaw) that the commanded configuration reaches."""
        t = self._config.get_transform_frame_to_world(TCP_SITE, "site").as_matrix()
        return np.array([*t[:3, 3], yaw_from_rotation(t[:3, :3])])

    def commanded_orientation(self) -> FloatArray:
        """The TCP orientation (w, x, y, z) that the commanded configuration reaches."""
        transform = self._config.get_transform_frame_to_world(TCP_SITE, "site")
        return np.array(transform.wxyz_xyz[:4], dtype=np.float64)

    def arm_qpos(self, data: mujoco.MjData) -> FloatArray:
        return np.array(data.qpos[self._qadr])

    def command(self, data: mujoco.MjData, target: FloatArray) -> None:
        """Set ``data.ctrl`` and the feed-forward for the tick that ends at pose ``target`` (5,),
        or (9,) with the tool orientation (w, x, y, z) last (the quaternion option)."""
        if len(target) > ORIENTED_TARGET_START:
            orientation = target[ORIENTED_TARGET_START : ORIENTED_TARGET_START + 4]
            pose = self._pose
            pose[:4] = orientation
            pose[4:] = target[:3]
        else:
            pose = tcp_target(target, float(target[YAW]), out=self._pose)
        velocity = self._ik.velocity(pose, self.control_dt_s)
        self._config.integrate_inplace(velocity, self.control_dt_s)
        acceleration = (velocity[:7] - self._velocity[:7]) / self.control_dt_s
        self._velocity = velocity
        # mj_mulM has the same signature in MuJoCo 3.x and 4.x (mj_fullM does not).
        self._qacc[self._dadr] = acceleration
        mujoco.mj_mulM(self._model, data, self._torque, self._qacc)
        inertial = self._torque[self._dadr]
        # Feed-forward folded into the set-point so the torque limit clamps the whole command:
        # kp (q_ik + (kd v + M a) / kp - q) - kd qdot = kp (q_ik - q) + kd (v - qdot) + M a.
        data.ctrl[self._act] = (
            self._config.data.qpos[:7]
            + (self.gains.damping * velocity[:7] + inertial) / self.gains.stiffness
        )
        data.ctrl[self._grip] = gripper_width_m(float(target[GRIPPER])) / 2.0

    def hold(self, data: mujoco.MjData, gripper_closure: float) -> None:
        """Hold the commanded configuration (no IK step), e.g. while waiting or after an abort.

        The reference is at rest, so the velocity feed-forward is zeroed: the next ``command``
        then feeds forward the acceleration from rest, not from a stale velocity.
        """
        self._velocity[:] = 0.0
        data.ctrl[self._act] = self._config.q[:7]
        data.ctrl[self._grip] = gripper_width_m(gripper_closure) / 2.0
