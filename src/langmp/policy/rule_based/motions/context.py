"""What every rule-based motion starts from: the arm as the planner believes it is, the
perceived scene, the judge's correction and the robot, in one ``MotionContext``; the heights
and speeds all motions share; and ``BuiltPath``, the path a motion returns with the object its
DMP goal is anchored to.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from langmp.angles import wrap_half_turn
from langmp.arrays import FloatArray
from langmp.constants import YAW, Z
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.goal import object_yaw
from langmp.policy.rule_based.feedback import Correction
from langmp.policy.rule_based.paths import Obstacle, PathPlan, route_top
from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
from langmp.policy.subtask import Subtask
from langmp.robot import RobotDescription
from langmp.safety import SafetyEnvelope

FIT_FLOOR_MARGIN_M = 0.002
"""How far above the envelope's floor a fitted DMP's rollout must stay: the DMP is executed,
not the path it was fitted to, and the arm tracks it within millimeters."""
PATH_FLOOR_MARGIN_M = FIT_FLOOR_MARGIN_M + 0.002
"""How far above the envelope's floor a planned path stays: another 2 mm for the fit error."""
CLEARANCE_M = 0.06
"""Height kept above the top of anything on the route (plus the held object's hang)."""
MIN_CRUISE_ABOVE_TABLE_M = 0.12
TRAVEL_SPEED_M_S = 0.3
APPROACH_SPEED_M_S = 0.12
RETRY_DEEPER_M = 0.006
RETRY_HIGHER_M = 0.03


def min_safe_height_m(envelope: SafetyEnvelope) -> float:
    """Lowest TCP z (base frame) a fitted DMP's rollout may reach: the floor plus the margin."""
    return envelope.floor_m + FIT_FLOOR_MARGIN_M


def min_path_height_m(envelope: SafetyEnvelope) -> float:
    """Lowest TCP z (base frame) a planned path asks for."""
    return envelope.floor_m + PATH_FLOOR_MARGIN_M


@dataclass(frozen=True)
class Routing:
    """How a path leaves its start for a far target: a vertical rise (``lead_in_fraction`` 0)
    or a rise that already covers that fraction of the way, and the speeds of both legs.

    A DMP with bounded weights cannot hold its start long while its goal is far away, so a long
    carry that rises straight up first is missed by decimeters; leading in is the remedy,
    taken only when nothing on the lead-in's corridor comes near the held object."""

    lead_in_fraction: float = 0.0
    rise_speed_m_s: float = APPROACH_SPEED_M_S * 1.5
    travel_speed_m_s: float = TRAVEL_SPEED_M_S


@dataclass(frozen=True)
class ArmState:
    """Where the arm is and what it holds, as the planner believes: pose (x, y, z, yaw, closure),
    the held object's name and how far its bottom hangs below the tool point (m)."""

    pose: FloatArray
    held: str | None
    hang_m: float


def arm_state(scene: SceneState) -> ArmState:
    """The arm state from perception (the held object's hang from its perceived box)."""
    pose = np.asarray(scene.end_effector.planning_pose, dtype=np.float64)
    if scene.held_object is None:
        return ArmState(pose, None, 0.0)
    held = scene.get(scene.held_object)
    bottom = float(held.position_m[2] - held.extent_m[2] / 2)
    return ArmState(pose, held.name, max(0.0, float(pose[Z]) - bottom))


def bottom_m(obj: SceneObject) -> float:
    return float(obj.position_m[2] - obj.extent_m[2] / 2)


def xy_m(obj: SceneObject) -> FloatArray:
    return np.asarray(obj.position_m[:2], dtype=np.float64)


@dataclass(frozen=True)
class MotionContext:
    """What a motion builds its path from: the subtask, the perceived scene, the arm as the
    planner believes it is, the judge's correction, the robot and how to leave the start."""

    subtask: Subtask
    scene: SceneState
    arm: ArmState
    correction: Correction
    robot: RobotDescription = TABLETOP_DESCRIPTION
    routing: Routing = field(default_factory=Routing)

    @property
    def table_z(self) -> float:
        return self.robot.table_height_m

    @property
    def min_z(self) -> float:
        """Lowest TCP z a path asks for."""
        return min_path_height_m(self.robot.envelope)

    @property
    def finger_m(self) -> float:
        """How far the fingertips reach below the TCP."""
        return self.robot.tool.finger_below_tcp_m

    @property
    def held_radius_m(self) -> float:
        return 0.0 if self.arm.held is None else self.scene.get(self.arm.held).footprint_radius_m

    def obj(self, name: str | None) -> SceneObject:
        if name is None:
            raise PlanningError(f"subtask {self.subtask.text!r} needs an object")
        return self.scene.get(name)

    @property
    def hang_m(self) -> float:
        return self.arm.hang_m

    def obstacles(self, skip: tuple[str, ...] = ()) -> list[Obstacle]:
        return [
            Obstacle(xy_m(o), o.footprint_radius_m, float(o.top_height_m), o.name)
            for o in self.scene.objects
            if o.name != self.arm.held and o.name not in skip
        ]

    def cruise_z(self, a_xy: FloatArray, b_xy: FloatArray, end_top_m: float) -> float:
        top = route_top(a_xy, b_xy, self.obstacles(), self.held_radius_m + 0.05, self.table_z)
        return max(
            self.table_z + MIN_CRUISE_ABOVE_TABLE_M,
            max(top, end_top_m) + self.hang_m + self.clearance_m,
        )

    @property
    def clearance_m(self) -> float:
        """Height kept above obstacle tops, with the feedback's additions."""
        return (
            CLEARANCE_M
            + RETRY_HIGHER_M * self.correction.generic_rounds
            + self.correction.clearance_m
        )

    @property
    def dz_m(self) -> float:
        """Feedback's change of the working height (grasp, release, contact), m."""
        return self.correction.dz_m

    @property
    def shift(self) -> FloatArray:
        """Feedback's shift of the release or contact point in the base frame (x, y), m."""
        return self.correction.shift

    def keep_yaw(self, anchor: SceneObject) -> float:
        """The dyaw that keeps the gripper's current yaw (goal yaw modulo pi)."""
        return float(wrap_half_turn(float(self.arm.pose[YAW]) - object_yaw(anchor)))


@dataclass(frozen=True)
class BuiltPath:
    """A motion's path, the object its DMP goal is anchored to, and a note for the reason."""

    path: PathPlan
    anchor: SceneObject
    note: str


def away_from_base(xy: FloatArray) -> FloatArray:
    """The unit vector from the robot base (the base frame's origin) toward ``xy``."""
    return xy / max(float(np.linalg.norm(xy)), 1e-6)
