"""The rule-based planner's generator: geometric paths fitted to DMP weights.

For each subtask it builds a path from what perception reports (object centers, top heights,
sizes, yaws, the gripper's pose and what it holds): approach from above, lift over whatever lies
on the way, descend; circles for wiping and stirring; strokes for drawing; pushes from behind.
The path ends exactly at the DMP goal anchored at the subtask's goal object, and
``langmp.dmp.fit_weights`` turns it into the weights W. Nothing here reads simulator state.

On a retry it applies what ``feedback.interpret_feedback`` understood of the judge's words
(lower, higher, shift left/right/forward/back, more clearance after a collision); feedback it
does not understand gets the generic retry: grasp a little lower, clear obstacles a little
higher, the two corrections a judge most often asks for.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Final

import numpy as np
from numpy.typing import NDArray

from langmp import desk_geometry
from langmp.angles import half_turn_near, wrap_half_turn
from langmp.constants import GRIPPER, N_CARTESIAN_DOFS, YAW, Z
from langmp.dmp import (
    CartesianDMP,
    DMPParameters,
    FitResult,
    Orientation,
    basis_centers,
    cartesian_rollout,
    fit_weights,
)
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.calls import CallListener, PolicyCall, notify
from langmp.policy.generator import GenerationRequest, MotionPlan, SequenceRequest, plan_summary
from langmp.policy.goal import anchor_goal, object_yaw
from langmp.policy.rule_based import desk
from langmp.policy.rule_based.decomposer import compile_task
from langmp.policy.rule_based.feedback import NO_CORRECTION, Correction, interpret_feedback
from langmp.policy.rule_based.fit_check import (
    APPROACH_TOLERANCE_M,
    WORK_TOLERANCE_M,
    FitCheck,
    check_fit,
)
from langmp.policy.rule_based.grasp import (
    HANG_REFUSAL,
    SEAM_BELOW_TOP_M,
    RimGrasp,
    fixture_yaw,
    grasp_dyaw,
    rim_grasp,
    seam_pinch,
)
from langmp.policy.rule_based.orientation_fit import in_quaternion_space
from langmp.policy.rule_based.paths import (
    Obstacle,
    PathBuilder,
    PathPlan,
    route_top,
    sample_path,
    settle_gripper_events,
    shape_outline,
    smooth_loop_samples,
)
from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
from langmp.policy.subtask import TABLE, Action, Direction, Relation, Shape, Subtask, UnknownVerb
from langmp.robot import RobotDescription
from langmp.safety import SafetyEnvelope

FloatArray = NDArray[np.float64]

FIT_FLOOR_MARGIN_M = 0.002
"""How far above the envelope's floor a fitted DMP's rollout must stay: the DMP is executed,
not the path it was fitted to, and the arm tracks it within millimeters."""
PATH_FLOOR_MARGIN_M = FIT_FLOOR_MARGIN_M + 0.002
"""How far above the envelope's floor a planned path stays: another 2 mm for the fit error."""
CLEARANCE_M = 0.06
"""Height kept above the top of anything on the route (plus the held object's hang)."""
MIN_CRUISE_ABOVE_TABLE_M = 0.12
BESIDE_RELEASE_ABOVE_TABLE_M = 0.012
"""Where a held object's bottom is let go when placed beside something, above the table."""
TRAVEL_SPEED_M_S = 0.3
APPROACH_SPEED_M_S = 0.12
WIPE_SPEED_M_S: Final = 0.1
"""Path speed of a wipe or stir stroke (the tool, pressed 4 mm on the surface, lags about 5 mm)."""
RIM_RAISE_M: Final = 0.05
"""How far a container pinched by its rim is raised before the hand comes over its center:
clear of the table, though it hangs tilted from the pinch."""
FIXTURE_GAP_M: Final = 0.012
"""Least height of the fingertips above a fixture the held object is lowered into (they do
not fit down a slot beside it), with room for the fitted DMP's few millimeters of error."""
FINGERTIP_GAP_M: Final = 0.003
"""Least height of the fingertips above a surface a held tool is wiped over."""
PUSH_FINGERTIP_GAP_M: Final = 0.01
"""A push runs its fingertips this high over the table: as low as it safely can, because an
object pushed above its radius over its friction coefficient (a can: 3.3 cm / 0.35, 9.4 cm)
tips instead of sliding, and the palm, 5 cm above the TCP, pushes too."""
WRIST_ABOVE_TCP_M: Final = 0.09
"""Where the wrist's round bottom (the Panda's link 7, a 6.4 cm capsule ending 8.5 cm above the
TCP) is, above the TCP, over the edge of an object the palm pushes."""
WRIST_ROUND_M: Final = 0.06
"""Above this much over ``WRIST_ABOVE_TCP_M`` the wrist meets an object's side, not its edge."""
WRIST_CLEARANCE_M: Final = 0.02
MAX_PUSH_TCP_M: Final = 0.05
"""Highest TCP of a push above the object's bottom: the palm (from 3.6 cm above the TCP) stays
under where a can or bottle (6.6 cm wide, friction 0.35) starts to tip, 9.4 cm."""
MAX_HOMEWARD_COS: Final = -0.5
"""A push more than 120 degrees from straight away from the base runs toward the base."""
PALM_LEAD_M: Final = 0.025
"""How far the palm's front is ahead of the TCP when the hand's narrow side faces a push."""
PUSH_SPEED_M_S: Final = 0.05
PUSH_TRAVEL_M: Final = 0.15
"""How far a push in a direction ("towards the right") moves the object."""
PUSH_STOP_SHORT_M: Final = 0.025
"""A push to an object stops this short of touching it, so it is not shoved along."""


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


ROUTINGS: Final = (
    Routing(),
    Routing(0.2, 0.3, 0.15),
    Routing(0.35, 0.3, 0.15),
)
"""Tried in turn until the rolled-out DMP follows its path (``fit_check``)."""
LEAD_IN_GAP_M: Final = 0.02
"""Lowest gap under the held object's bottom over anything on a lead-in's corridor."""
RETRY_DEEPER_M = 0.006
RETRY_HIGHER_M = 0.03
FIT_REGULARIZATION = 1e-3
GOOD_FIT_M = 0.004
TAIL_FRACTIONS = (0.0, 0.25, 0.5, 0.8, 1.2)
"""Extra time at the goal, in fractions of the path's duration, tried in turn until the fit is
within ``GOOD_FIT_M``."""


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


def _radius(obj: SceneObject) -> float:
    return float(np.hypot(obj.extent_m[0], obj.extent_m[1]) / 2)


def _bottom(obj: SceneObject) -> float:
    return float(obj.position_m[2] - obj.extent_m[2] / 2)


def _xy(obj: SceneObject) -> FloatArray:
    return np.asarray(obj.position_m[:2], dtype=np.float64)


@dataclass(frozen=True)
class _Context:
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
        return 0.0 if self.arm.held is None else _radius(self.scene.get(self.arm.held))

    def obj(self, name: str | None) -> SceneObject:
        if name is None:
            raise PlanningError(f"subtask {self.subtask.text!r} needs an object")
        return self.scene.get(name)

    @property
    def hang_m(self) -> float:
        return self.arm.hang_m

    def obstacles(self, skip: tuple[str, ...] = ()) -> list[Obstacle]:
        return [
            Obstacle(_xy(o), _radius(o), float(o.top_height_m), o.name)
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


def _travel(
    builder: PathBuilder, ctx: _Context, target_xy: FloatArray, yaw: float, end_top_m: float
) -> float:
    """Rise to a safe height if needed, then travel (descending if high) above ``target_xy``
    while turning to ``yaw``; return the height reached."""
    here = builder.current
    if float(np.linalg.norm(here[:2] - target_xy)) < 0.02:  # already above it
        builder.move_to([here[0], here[1], here[Z], yaw])
        return float(here[Z])
    cruise = ctx.cruise_z(here[:2], target_xy, end_top_m)
    routing = ctx.routing
    if here[Z] < cruise - 1e-3:
        rise_xy = here[:2] + routing.lead_in_fraction * (target_xy - here[:2])
        lead_top = route_top(
            here[:2], rise_xy, ctx.obstacles(), ctx.held_radius_m + 0.05, ctx.table_z
        )
        if lead_top + ctx.hang_m + LEAD_IN_GAP_M > here[Z]:
            rise_xy = here[:2]
        builder.move_to([*rise_xy, cruise, here[YAW]], speed_m_s=routing.rise_speed_m_s)
    builder.move_to([target_xy[0], target_xy[1], cruise, yaw], speed_m_s=routing.travel_speed_m_s)
    builder.mark("the approach at cruise height", APPROACH_TOLERANCE_M)
    return cruise


# --- one builder per kind of subtask ----------------------------------------------------------


@dataclass(frozen=True)
class _Built:
    path: PathPlan
    anchor: SceneObject
    note: str


def _grasp(ctx: _Context) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    builder = PathBuilder(start)
    if start[GRIPPER] > 0.05:
        builder.gripper(0.0)
    rim = rim_grasp(obj, ctx.robot.tool, np.zeros(2), float(start[YAW]))
    if rim is not None:
        return _grasp_rim(ctx, obj, builder, rim)
    fitted = grasp_dyaw(obj, ctx.robot.tool, float(start[YAW]))
    dyaw = ctx.keep_yaw(obj) if fitted is None else fitted
    grasp_z = max(float(obj.top_height_m) - 0.03, float(obj.position_m[2]), ctx.min_z + 0.001)
    if seam_pinch(obj, ctx.robot.tool):
        grasp_z = float(obj.top_height_m) - SEAM_BELOW_TOP_M
    grasp_z = max(
        ctx.min_z,
        grasp_z - RETRY_DEEPER_M * ctx.correction.generic_rounds + ctx.dz_m,
    )
    goal = anchor_goal(obj, grasp_z - float(obj.position_m[2]), dyaw, float(start[YAW]))
    _travel(builder, ctx, _xy(obj), float(goal[YAW]), float(obj.top_height_m))
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S).mark(
        f"the grasp pose on the {obj.name}", WORK_TOLERANCE_M
    )
    builder.gripper(1.0)
    return _Built(builder.build(), obj, f"grasp at z {grasp_z:.3f} m")


def _grasp_rim(ctx: _Context, obj: SceneObject, builder: PathBuilder, rim: RimGrasp) -> _Built:
    """Pinch a wide container's rim, then raise it a little and come over its center, where the
    subtask's goal is anchored (the container hangs from the pinch, clear of the table)."""
    grasp_z = max(ctx.min_z, rim.z_m - RETRY_DEEPER_M * ctx.correction.generic_rounds + ctx.dz_m)
    at_xy = rim.xy_m + ctx.shift
    _travel(builder, ctx, at_xy, rim.yaw_rad, float(obj.top_height_m))
    builder.move_to([*at_xy, grasp_z, rim.yaw_rad], speed_m_s=APPROACH_SPEED_M_S).mark(
        f"the grasp pose on the {obj.name}'s rim", WORK_TOLERANCE_M
    )
    builder.gripper(1.0)
    end_z = grasp_z + RIM_RAISE_M
    builder.move_to([*at_xy, end_z, rim.yaw_rad], speed_m_s=APPROACH_SPEED_M_S / 2)
    dyaw = float(wrap_half_turn(rim.yaw_rad - object_yaw(obj)))
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), dyaw, rim.yaw_rad)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S / 2)
    return _Built(builder.build(), obj, f"pinch the rim at z {grasp_z:.3f} m")


def _lift(ctx: _Context) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    target_z = float(start[Z]) + 0.12 + RETRY_HIGHER_M * ctx.correction.generic_rounds + ctx.dz_m
    dz = target_z - float(obj.position_m[2])
    goal = anchor_goal(obj, dz, ctx.keep_yaw(obj), float(start[YAW]))
    builder = PathBuilder(start)
    builder.move_to([start[0], start[1], target_z, start[YAW]], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    builder.dwell(0.3)
    return _Built(builder.build(), obj, f"lift to z {target_z:.3f} m")


def _place(ctx: _Context) -> _Built:
    """PLACE / PUT / MOVE / DROP / INSERT / HANG / CARRY (CARRY keeps holding) of object TO
    target; with a relation, beside the target on the table."""
    if ctx.subtask.target == TABLE:
        return _place_on_table(ctx)
    action = ctx.subtask.action
    relation = ctx.subtask.relation
    held = ctx.obj(ctx.subtask.object)
    target = ctx.obj(ctx.subtask.target or ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    release_xy = _xy(target)
    bottom = float(target.top_height_m) + 0.01
    if target.label == desk.DRAWER:  # over the open tray, clear of its front panel
        release_xy = desk.drop_xy_m(target)
        bottom = max(bottom, desk_geometry.DRAWER_FRONT_M + 0.02)
    if relation is not None:
        release_xy = _beside_xy(ctx, held, target, relation.side)
        bottom = ctx.table_z + BESIDE_RELEASE_ABOVE_TABLE_M
    elif action is Action.DROP:
        bottom = float(target.top_height_m) + 0.06
    elif action is Action.INSERT:
        bottom = float(target.top_height_m) - 0.3 * float(target.extent_m[2])
    elif action is Action.CARRY:
        bottom = float(target.top_height_m) + 0.03
    release_xy = release_xy + ctx.shift
    release_z = max(ctx.min_z, bottom + ctx.hang_m + ctx.dz_m)
    if action in (Action.INSERT, Action.HANG):
        yaw, release_z = _to_fixture(ctx, held, target, yaw, release_z)
    elif desk.is_block(held) and desk.is_block(target):  # stacked along, not across the base
        yaw = fixture_yaw(held, target, yaw)
    builder = PathBuilder(start)
    _travel(builder, ctx, release_xy, yaw, float(target.top_height_m))
    builder.move_to([release_xy[0], release_xy[1], release_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.mark(f"the release pose at the {target.name}", WORK_TOLERANCE_M)
    if action is Action.CARRY:
        end_z = release_z
    else:
        builder.gripper(0.0)
        end_z = max(release_z + 0.08, float(target.top_height_m) + 0.05)
        builder.move_to([release_xy[0], release_xy[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    end_yaw = yaw if action is Action.CARRY else _end_yaw(ctx, release_xy, yaw)
    dyaw = float(wrap_half_turn(end_yaw - object_yaw(target)))
    current = yaw if end_yaw == yaw else float(start[YAW])
    goal = anchor_goal(target, end_z - float(target.position_m[2]), dyaw, current)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), target, f"release at z {release_z:.3f} m")


def _to_fixture(
    ctx: _Context, held: SceneObject, fixture: SceneObject, yaw: float, release_z: float
) -> tuple[float, float]:
    """The yaw and release height for putting ``held`` into ``fixture`` (INSERT): turned so its
    length lies along the fixture's, let go with the fingertips just above the fixture's top
    so it drops the rest of the way in. HANG is refused (``HANG_REFUSAL``)."""
    if ctx.subtask.action is Action.HANG:
        raise PlanningError(HANG_REFUSAL)
    above = float(fixture.top_height_m) + ctx.finger_m + FIXTURE_GAP_M + ctx.dz_m
    return fixture_yaw(held, fixture, yaw), max(release_z, above)


def _away_from(ctx: _Context, target: SceneObject) -> FloatArray:
    """For "near": the side of the target facing the gripper, so the arm does not reach over."""
    offset = ctx.arm.pose[:2] - _xy(target)
    norm = float(np.linalg.norm(offset))
    return offset / norm if norm > 1e-6 else np.array([-1.0, 0.0])


BESIDE_GAP_M: Final = 0.03
"""Free table left between a placed object's footprint and the one it is set beside."""
NEAR_TURNS_RAD: Final = tuple(
    sign * k * np.pi / 6 for k in range(7) for sign in ((1.0,) if k in (0, 6) else (1.0, -1.0))
)
"""Sides tried for "near", from the one facing the gripper round to the far one."""


def _half_width_m(obj: SceneObject, direction: FloatArray) -> float:
    """How far ``obj``'s footprint reaches from its center along the unit ``direction``."""
    if obj.yaw_rad is None:
        return float(max(obj.extent_m[0], obj.extent_m[1]) / 2)
    c, s = np.cos(obj.yaw_rad), np.sin(obj.yaw_rad)
    along_x = abs(float(direction @ np.array([c, s])))
    along_y = abs(float(direction @ np.array([-s, c])))
    return float(along_x * obj.extent_m[0] / 2 + along_y * obj.extent_m[1] / 2)


def _beside_xy(
    ctx: _Context, held: SceneObject, target: SceneObject, side: Direction | None
) -> FloatArray:
    """Where ``held`` is let go beside ``target``, ``BESIDE_GAP_M`` between their footprints:
    on ``side``, or for "near" the side facing the gripper, turned until ``held`` lands clear
    of every other object (a bottle standing on the way there)."""
    facing = _away_from(ctx, target)
    turns = (0.0,) if side is not None else NEAR_TURNS_RAD
    others = ctx.obstacles(skip=(held.name, target.name))
    spots = []
    for turn in turns:
        c, s = np.cos(turn), np.sin(turn)
        way = side.unit_xy if side is not None else np.array([[c, -s], [s, c]]) @ facing
        reach = _half_width_m(target, way) + _half_width_m(held, way) + BESIDE_GAP_M
        spots.append(_xy(target) + way * reach)
    for spot in spots:
        if _hand_clear(ctx, spot) and all(
            float(np.linalg.norm(spot - o.center_xy)) >= o.radius_m + _radius(held) for o in others
        ):
            return spot
    return spots[0]


HAND_HALF_DEPTH_M: Final = 0.03
"""Half the hand's thickness across its long (closing) axis."""


def _hand_clear(ctx: _Context, spot: FloatArray) -> bool:
    """Whether the hand, long across the fingers, misses everything taller than its palm when
    the held object is let go at ``spot`` with the gripper's current yaw."""
    tool = ctx.robot.tool
    palm_z = ctx.table_z + BESIDE_RELEASE_ABOVE_TABLE_M + ctx.hang_m + tool.palm_above_tcp_m
    yaw = float(ctx.arm.pose[YAW])
    half = 0.5 * tool.hand_width_m * np.array([-np.sin(yaw), np.cos(yaw)])
    for o in ctx.obstacles():
        if o.top_m <= palm_z:
            continue
        along = float(np.clip((o.center_xy - spot) @ half / (half @ half), -1.0, 1.0))
        if (
            float(np.linalg.norm(o.center_xy - spot - along * half))
            < o.radius_m + HAND_HALF_DEPTH_M
        ):
            return False
    return True


TABLE_SIDE_FRACTION: Final = 0.25
"""A side of the table ("the left of the table") is this fraction of its size off its center."""


def _table_xy(robot: RobotDescription, relation: Relation | None) -> FloatArray:
    """The table's center, or the middle of the half that ``relation`` names."""
    center = np.asarray(robot.table_center_xy_m, dtype=np.float64)
    side = relation.side if relation is not None else None
    if side is None:
        return center
    return center + side.unit_xy * np.asarray(robot.table_size_xy_m) * TABLE_SIDE_FRACTION


def _place_on_table(ctx: _Context) -> _Built:
    """PLACE(x) TO (table): set the held object down on a part of the table, which has no pose
    to anchor the goal to; the path ends back above where the object was picked up, so the
    goal is anchored to the held object as perceived in the hand at the start."""
    held = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    release_xy = _table_xy(ctx.robot, ctx.subtask.relation) + ctx.shift
    bottom = ctx.table_z + BESIDE_RELEASE_ABOVE_TABLE_M
    release_z = max(ctx.min_z, bottom + ctx.hang_m + ctx.dz_m)
    builder = PathBuilder(start)
    _travel(builder, ctx, release_xy, yaw, ctx.table_z)
    builder.move_to([release_xy[0], release_xy[1], release_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.mark("the release pose on the table", WORK_TOLERANCE_M)
    builder.gripper(0.0)
    builder.move_to(
        [release_xy[0], release_xy[1], release_z + 0.08, yaw], speed_m_s=APPROACH_SPEED_M_S
    )
    back_z = _travel(builder, ctx, _xy(held), yaw, ctx.table_z)
    goal = anchor_goal(held, back_z - float(held.position_m[2]), ctx.keep_yaw(held), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), held, f"release on the table at z {release_z:.3f} m")


def _circles(ctx: _Context, *, stir: bool) -> _Built:
    surface = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    builder = PathBuilder(start)
    held_surface = surface.name == ctx.arm.held
    if ctx.arm.held is None:
        builder.gripper(1.0, settle_s=0.4)
    hang = ctx.hang_m if ctx.arm.held is not None else ctx.finger_m
    if held_surface:  # "wipe the table" with the held tool: circle where the tool is
        center = start[:2].copy()
        contact = hang - 0.004
        radius = 0.06
    elif stir:
        center = _xy(surface)
        contact = _bottom(surface) + 0.03 + hang
        radius = max(0.008, 0.2 * float(min(surface.extent_m[:2])) / 2)
    else:
        center = _xy(surface)
        # Press the tool 4 mm, but keep the fingertips off the surface: high-friction pads
        # dragged over it stop the hand (a sponge grasped low leaves them below its bottom).
        top = float(surface.top_height_m)
        contact = max(top + hang - 0.004, top + ctx.finger_m + FINGERTIP_GAP_M)
        radius = max(0.015, 0.4 * float(min(surface.extent_m[:2])) / 2)
    contact = max(ctx.min_z, contact + ctx.dz_m)
    center = center + ctx.shift
    if not held_surface:
        _travel(builder, ctx, center, yaw, float(surface.top_height_m))
    builder.move_to([center[0], center[1], contact + 0.02, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([center[0] + radius, center[1], contact, yaw], speed_m_s=0.06)
    loop = smooth_loop_samples(center, radius, 1.5 if not stir else 2.0, 31)
    points = np.column_stack((loop, np.full(len(loop), contact), np.full(len(loop), yaw)))
    builder.curve(points, speed_m_s=WIPE_SPEED_M_S)
    end_z = contact + 0.03
    goal = anchor_goal(surface, end_z - float(surface.position_m[2]), ctx.keep_yaw(surface), yaw)
    builder.move_to(goal, speed_m_s=0.06)
    return _Built(builder.build(), surface, f"{'stir' if stir else 'wipe'} radius {radius:.3f} m")


def _half_extent_along(obj: SceneObject, direction: FloatArray) -> float:
    """Half the object's footprint along ``direction`` (its oriented box; round: its radius)."""
    relative = float(np.arctan2(direction[1], direction[0])) - object_yaw(obj)
    return float(
        abs(obj.extent_m[0] / 2 * np.cos(relative)) + abs(obj.extent_m[1] / 2 * np.sin(relative))
    )


def _push_yaw(direction: FloatArray, current_yaw_rad: float) -> float:
    """The hand's narrow side (its x) faces the push, so its 20 cm width across the fingers
    does not sweep over the object; the half turn nearest the current yaw, as a DMP goal's yaw
    is taken (``anchor_goal``)."""
    return half_turn_near(float(np.arctan2(direction[1], direction[0])), current_yaw_rad)


def _push_height(ctx: _Context, obj: SceneObject) -> float:
    """The TCP height of a push: fingertips just over the table, unless the object's top would
    meet the wrist's rounded bottom, which presses its edge down and tips it; then just high
    enough to pass over it, the palm still low enough to slide the object upright."""
    bottom, top = _bottom(obj), float(obj.top_height_m)
    contact = max(ctx.min_z + 0.005, min(bottom + ctx.finger_m + PUSH_FINGERTIP_GAP_M, top - 0.01))
    wrist_m = contact + WRIST_ABOVE_TCP_M
    if wrist_m - WRIST_CLEARANCE_M < top < wrist_m + WRIST_ROUND_M:
        contact = min(top - WRIST_ABOVE_TCP_M + WRIST_CLEARANCE_M, bottom + MAX_PUSH_TCP_M)
    return contact


def _refuse_tall_push_home(ctx: _Context, obj: SceneObject, direction: FloatArray) -> None:
    """A low push toward the base puts the forearm's wrist over the object: refuse it for an
    object tall enough to meet the wrist's side, rather than run into it."""
    radial = _away_from_base(_xy(obj))
    reaches_wrist = float(obj.top_height_m) > (
        _push_height(ctx, obj) + WRIST_ABOVE_TCP_M + WRIST_ROUND_M
    )
    if reaches_wrist and float(direction @ radial) < MAX_HOMEWARD_COS:
        raise PlanningError(
            f"cannot push the {obj.name} toward the robot: it stands "
            f"{float(obj.top_height_m) - _bottom(obj):.2f} m tall and the wrist, which trails "
            "the hand toward the base, would hit it; push it sideways or away instead"
        )


def _push(ctx: _Context, *, slide: bool) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    center = _xy(obj)
    target = ctx.scene.get(ctx.subtask.target) if ctx.subtask.target else None
    if target is not None:
        offset = _xy(target) - center
        distance = float(np.linalg.norm(offset))
        direction = offset / max(distance, 1e-6)
        reach = _half_extent_along(obj, direction) + _half_extent_along(target, -direction)
        travel = max(0.02, distance - reach - PUSH_STOP_SHORT_M)
    else:
        direction = (ctx.subtask.direction or Direction.FORWARD).unit_xy
        travel = desk.PUSH_TRAVEL_M.get(obj.label, PUSH_TRAVEL_M)
    radius = _half_extent_along(obj, direction)
    if not slide:
        _refuse_tall_push_home(ctx, obj, direction)
    yaw_reference = _mid_wrist_yaw(ctx, center) if desk.is_desk(ctx.scene) else float(start[YAW])
    yaw = float(start[YAW]) if slide else _push_yaw(direction, yaw_reference)
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    if slide:
        contact = max(ctx.min_z, float(obj.top_height_m) + ctx.finger_m - 0.006)
        begin = center
        finish = center + direction * travel
    else:
        contact = _push_height(ctx, obj)
        begin = center - direction * (radius + PALM_LEAD_M + 0.02)
        finish = center + direction * (travel - radius - PALM_LEAD_M)
    contact = max(ctx.min_z, contact + ctx.dz_m)
    begin, finish = begin + ctx.shift, finish + ctx.shift
    cruise = _travel(builder, ctx, begin, float(start[YAW]), float(obj.top_height_m))
    builder.move_to([begin[0], begin[1], cruise, yaw])  # turn where nothing is under the hand
    builder.move_to([begin[0], begin[1], contact, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([finish[0], finish[1], contact, yaw], speed_m_s=PUSH_SPEED_M_S)
    anchor = target if target is not None else obj
    end_z = max(float(anchor.top_height_m), float(obj.top_height_m)) + 0.08
    builder.move_to([finish[0], finish[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    end_yaw = _end_yaw(ctx, finish, yaw)
    dyaw = float(wrap_half_turn(end_yaw - object_yaw(anchor)))
    current = yaw if end_yaw == yaw else float(start[YAW])
    goal = anchor_goal(anchor, end_z - float(anchor.position_m[2]), dyaw, current)
    builder.move_to(goal, speed_m_s=TRAVEL_SPEED_M_S)
    return _Built(builder.build(), anchor, f"push {travel:.3f} m")


def _away_from_base(xy: FloatArray) -> FloatArray:
    """The unit vector from the robot base (the base frame's origin) toward ``xy``."""
    return xy / max(float(np.linalg.norm(xy)), 1e-6)


def _knock_over(ctx: _Context) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    center = _xy(obj)
    direction = _away_from_base(center)  # topple it away from the robot
    radius = float(max(obj.extent_m[0], obj.extent_m[1]) / 2)
    height = float(obj.top_height_m) - _bottom(obj)
    contact = max(ctx.min_z + 0.01, float(obj.top_height_m) - 0.25 * height + ctx.dz_m)
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    begin = center - direction * (radius + 0.05)
    finish = center + direction * (radius + 0.02)
    _travel(builder, ctx, begin, yaw, float(obj.top_height_m))
    builder.move_to([begin[0], begin[1], contact, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([finish[0], finish[1], contact, yaw], speed_m_s=0.15)
    end_z = float(obj.top_height_m) + 0.1
    builder.move_to([finish[0], finish[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), ctx.keep_yaw(obj), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), obj, "knock over")


def _press(ctx: _Context) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    hover = float(obj.top_height_m) + 0.06
    _travel(builder, ctx, _xy(obj), yaw, float(obj.top_height_m))
    depth = desk.PRESS_BELOW_TOP_M if obj.label == desk.BUTTON else 0.01
    press_z = max(ctx.min_z, float(obj.top_height_m) + ctx.finger_m - depth + ctx.dz_m)
    builder.move_to([*(_xy(obj) + ctx.shift), press_z, yaw], speed_m_s=0.05)
    builder.dwell(0.3)
    dyaw = float(wrap_half_turn(_end_yaw(ctx, _xy(obj), yaw) - object_yaw(obj)))
    goal = anchor_goal(obj, hover - float(obj.position_m[2]), dyaw, yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), obj, f"press to z {press_z:.3f} m")


PULL_OUT_M: Final = 0.06
"""How far a held part is pulled up to open it: a plug out of its socket (2 to 3 cm deep), a lid
off its rim."""
SCREWED_SHUT: Final = ("bottle", "jar", "cap")
"""Label words of things opened by unscrewing a cap, not by pulling."""


def _open_close(ctx: _Context, *, open_: bool) -> _Built:
    """Open: the held handle or plug is pulled straight up and let go; a bottle or a jar would
    need its cap unscrewed, which one DMP cannot do. Close: pushed shut from its near side."""
    obj = ctx.obj(ctx.subtask.object)
    if obj.label == desk.DRAWER:
        return _drawer(ctx, obj, open_=open_)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    radial = _away_from_base(_xy(obj))
    builder = PathBuilder(start)
    if open_ and set(obj.label.lower().split()) & set(SCREWED_SHUT):
        raise PlanningError(
            f"opening the {obj.name} means unscrewing its cap, about a full turn by "
            "regrasping (the wrist turns less than a turn); one DMP ends within a half turn of "
            "the yaw it starts at, and its bounded yaw weights cannot swing the wrist back and "
            "forth between regrasps, so the rule-based planner cannot unscrew a cap in one OPEN "
            "subtask"
        )
    if open_:  # holding the handle or plug: pull it straight up, let go, back off upward
        here = builder.current
        builder.move_by(dz=PULL_OUT_M, speed_m_s=0.04)
        builder.gripper(0.0)
        end_z = float(here[Z]) + PULL_OUT_M + 0.08
        builder.move_by(dz=0.08, speed_m_s=APPROACH_SPEED_M_S)
    else:  # push it away from the robot from its near side
        builder.gripper(1.0, settle_s=0.4)
        radius = _radius(obj)
        begin = _xy(obj) - radial * (radius + 0.04)
        contact = max(ctx.min_z + 0.005, float(obj.position_m[2]))
        _travel(builder, ctx, begin, yaw, float(obj.top_height_m))
        builder.move_to([begin[0], begin[1], contact, yaw], speed_m_s=APPROACH_SPEED_M_S)
        finish = begin + radial * 0.1
        builder.move_to([finish[0], finish[1], contact, yaw], speed_m_s=0.06)
        end_z = float(obj.top_height_m) + 0.08
        builder.move_by(dz=end_z - contact, speed_m_s=APPROACH_SPEED_M_S)
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), ctx.keep_yaw(obj), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), obj, "open" if open_ else "close")


def _mid_wrist_yaw(ctx: _Context, xy: FloatArray) -> float:
    """The yaw at ``xy`` in the middle of what the wrist turns through there (the envelope's
    ``yaw_from_azimuth_range_rad``), or the current yaw when the robot states no such range: a
    hand that works a handle turned from there does not run the wrist into its stop."""
    turn = ctx.robot.envelope.yaw_from_azimuth_range_rad
    if turn is None:
        return float(ctx.arm.pose[YAW])
    return float(np.arctan2(xy[1], xy[0]) + (turn[0] + turn[1]) / 2)


YAW_GOAL_MARGIN_RAD: Final = 0.15


def _within_half_turn(yaw_rad: float, start_yaw_rad: float) -> float:
    """``yaw_rad``, or the yaw on the way back from it to the start that is a quarter turn (less
    a margin) from the start: a DMP's goal yaw is the half turn of its anchored yaw nearest the
    start yaw (``anchor_goal``), so a path must end within a quarter turn of where it began."""
    limit = np.pi / 2 - YAW_GOAL_MARGIN_RAD
    offset = yaw_rad - start_yaw_rad
    return yaw_rad if abs(offset) <= limit else start_yaw_rad + float(np.sign(offset)) * limit


def _end_yaw(ctx: _Context, xy: FloatArray, work_yaw_rad: float) -> float:
    """The yaw a path ends at: its working yaw, except on the desk, where a chain's next task
    starts where this one ends: there it turns back toward the middle of the wrist's range (as
    far as a path may end from its start yaw), so that the wrist does not creep to its stop
    task by task."""
    if not desk.is_desk(ctx.scene):
        return work_yaw_rad
    return _within_half_turn(_mid_wrist_yaw(ctx, xy), float(ctx.arm.pose[YAW]))


def _drawer(ctx: _Context, drawer: SceneObject, *, open_: bool) -> _Built:
    """The desk's drawer by its handle, the gripper closed and its narrow side along the slide:
    to open, down into the gap behind the bar and pulled toward the robot; to close, down in
    front of the bar and pushed in to the housing's front (``langmp.policy.rule_based.desk``)."""
    start = ctx.arm.pose
    pull = np.array([-1.0, 0.0])
    yaw = _push_yaw(pull, _mid_wrist_yaw(ctx, _xy(drawer)))
    builder = PathBuilder(start)
    builder.gripper(1.0, settle_s=0.4)
    front = desk.handle_front_x_m(drawer)
    hand_z = max(ctx.min_z, desk_geometry.DRAWER_HANDLE_Z_M + ctx.dz_m)
    y = float(drawer.position_m[1])
    if open_:
        begin = desk.hook_xy_m(drawer) + ctx.shift
        finish = begin + pull * desk.DRAWER_PULL_M
    else:
        closed = desk.closed_handle_front_x_m(ctx.obj(desk.HOUSING))
        begin = np.array([front - PALM_LEAD_M - 0.01, y]) + ctx.shift
        finish = begin + np.array([closed - front + desk.DRAWER_OVERPUSH_M, 0.0])
    top = max(float(drawer.top_height_m), desk_geometry.DRAWER_FRONT_M)
    cruise = _travel(builder, ctx, begin, yaw, top)
    builder.move_to([begin[0], begin[1], cruise, yaw])
    builder.move_to([begin[0], begin[1], hand_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.mark("the hand at the drawer's handle", WORK_TOLERANCE_M)
    builder.move_to([finish[0], finish[1], hand_z, yaw], speed_m_s=PUSH_SPEED_M_S)
    end_z = top + 0.08
    builder.move_to([finish[0], finish[1], end_z, yaw], speed_m_s=APPROACH_SPEED_M_S)
    end_yaw = _end_yaw(ctx, finish, yaw)
    dyaw = float(wrap_half_turn(end_yaw - object_yaw(drawer)))
    goal = anchor_goal(drawer, end_z - float(drawer.position_m[2]), dyaw, float(start[YAW]))
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    moved = float(np.linalg.norm(finish - begin))
    return _Built(
        builder.build(), drawer, f"{'pull' if open_ else 'push'} the handle {moved:.3f} m"
    )


ROTATE_GRASP_BELOW_TOP_M: Final = 0.02
"""How far below a block's top the fingers pinch it to turn it: high enough that the fitted
DMP's dip under its path keeps the fingertips off the table."""


def _rotate(ctx: _Context) -> _Built:
    """Turn a block about z where it stands, set it down and let go (left is counter-clockwise
    seen from above). Not yet held, it is first grasped at the one of its grasp yaws (half turns
    apart) from which the wrist can make the turn: the yaw midway through the turn nearest the
    middle of the wrist's range (a separate GRASP would take the one nearest the hand's yaw, from
    which the turn may run the wrist into its stop)."""
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    turn = desk.ROTATE_TURN_RAD * (-1.0 if ctx.subtask.direction is Direction.RIGHT else 1.0)
    builder = PathBuilder(start)
    if ctx.arm.held != obj.name:
        if start[GRIPPER] > 0.05:
            builder.gripper(0.0)
        middle = _mid_wrist_yaw(ctx, _xy(obj))
        side = grasp_dyaw(obj, ctx.robot.tool, middle - turn / 2)
        first = object_yaw(obj) + (0.0 if side is None else side)
        grip_yaw = min(
            (first + k * np.pi for k in range(-3, 4)), key=lambda g: abs(g + turn / 2 - middle)
        )
        grasp_z = max(ctx.min_z, float(obj.top_height_m) - ROTATE_GRASP_BELOW_TOP_M)
        grasp_z += ctx.dz_m - RETRY_DEEPER_M * ctx.correction.generic_rounds
        _travel(builder, ctx, _xy(obj), grip_yaw, float(obj.top_height_m))
        builder.move_to(
            [*_xy(obj), max(ctx.min_z, grasp_z), grip_yaw], speed_m_s=APPROACH_SPEED_M_S
        )
        builder.mark(f"the grasp pose on the {obj.name}", WORK_TOLERANCE_M)
        builder.gripper(1.0)
    builder.move_by(dz=0.01, speed_m_s=0.04)
    here = builder.current
    turned = float(here[YAW]) + turn
    builder.move_to([here[0], here[1], here[Z], turned], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_by(dz=-0.01, speed_m_s=0.04)
    builder.mark(f"the {obj.name} turned", WORK_TOLERANCE_M)
    builder.gripper(0.0)
    end_z = float(builder.current[Z]) + 0.08
    builder.move_by(dz=0.08, speed_m_s=APPROACH_SPEED_M_S)
    dyaw = float(wrap_half_turn(_end_yaw(ctx, _xy(obj), turned) - object_yaw(obj)))
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), dyaw, float(start[YAW]))
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), obj, f"turn {np.degrees(turn):.0f} deg")


def _draw(ctx: _Context) -> _Built:
    surface = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    yaw = float(start[YAW])
    shape = ctx.subtask.shape or Shape.CIRCLE
    on_table = surface.name == ctx.arm.held
    center = start[:2].copy() if on_table else _xy(surface)
    surface_top = ctx.table_z if on_table else float(surface.top_height_m)
    hang = ctx.hang_m if ctx.arm.held is not None else ctx.finger_m
    contact = max(ctx.min_z, surface_top + hang - 0.003 + ctx.dz_m)
    size = 0.08 if on_table else min(0.08, 0.6 * float(min(surface.extent_m[:2])))
    outline = shape_outline(shape, center + ctx.shift, size)
    builder = PathBuilder(start)
    hover = contact + 0.03
    if not on_table:
        _travel(builder, ctx, outline[0], yaw, surface_top)
    builder.move_to([outline[0][0], outline[0][1], hover, yaw], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to([outline[0][0], outline[0][1], contact, yaw], speed_m_s=0.05)
    points = np.column_stack((outline, np.full(len(outline), contact), np.full(len(outline), yaw)))
    builder.curve(points, speed_m_s=0.06)
    builder.move_by(dz=0.04, speed_m_s=0.05)
    end_z = float(builder.current[Z])
    goal = anchor_goal(surface, end_z - float(surface.position_m[2]), ctx.keep_yaw(surface), yaw)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), surface, f"draw a {shape.lower()}, {size:.2f} m")


def _release(ctx: _Context) -> _Built:
    obj = ctx.obj(ctx.subtask.object)
    start = ctx.arm.pose
    builder = PathBuilder(start)
    builder.gripper(0.0)
    end_z = float(start[Z]) + 0.06
    goal = anchor_goal(obj, end_z - float(obj.position_m[2]), ctx.keep_yaw(obj), float(start[YAW]))
    builder.move_to([start[0], start[1], end_z, start[YAW]], speed_m_s=APPROACH_SPEED_M_S)
    builder.move_to(goal, speed_m_s=APPROACH_SPEED_M_S)
    return _Built(builder.build(), obj, "release")


Builder = Callable[[_Context], _Built]
ACTION_BUILDERS: dict[Action, Builder] = {
    Action.GRASP: _grasp,
    Action.PICK: _grasp,
    Action.LIFT: _lift,
    Action.PLACE: _place,
    Action.PUT: _place,
    Action.MOVE: _place,
    Action.CARRY: _place,
    Action.DROP: _place,
    Action.INSERT: _place,
    Action.HANG: _place,
    Action.WIPE: lambda ctx: _circles(ctx, stir=False),
    Action.STIR: lambda ctx: _circles(ctx, stir=True),
    Action.PUSH: lambda ctx: _push(ctx, slide=False),
    Action.SLIDE: lambda ctx: _push(ctx, slide=True),
    Action.KNOCK_OVER: _knock_over,
    Action.PRESS: _press,
    Action.OPEN: lambda ctx: _open_close(ctx, open_=True),
    Action.CLOSE: lambda ctx: _open_close(ctx, open_=False),
    Action.DRAW: _draw,
    Action.RELEASE: _release,
    Action.ROTATE: _rotate,
}
GRASPS: Final = frozenset({Action.GRASP, Action.PICK})


def builder_for(action: Action | UnknownVerb) -> Builder:
    """The path builder for an action; ``PlanningError`` listing the known ones otherwise."""
    if isinstance(action, Action) and action in ACTION_BUILDERS:
        return ACTION_BUILDERS[action]
    raise PlanningError(
        f"the rule-based planner has no motion for action {str(action)!r}; it knows "
        + ", ".join(sorted(ACTION_BUILDERS))
    )


@dataclass(frozen=True)
class FittedMotion:
    """A fitted plan, the path it was fitted to, the fit's worst error (m, time-aligned) and
    how its rollout follows the path (``check``)."""

    plan: MotionPlan
    path: PathPlan
    residual_max_m: float
    end_state: ArmState
    check: FitCheck


def _fit(path: PathPlan, dmp: CartesianDMP) -> FitResult:
    return fit_weights(
        sample_path(path, 201),
        dmp.config,
        weight_bound=np.asarray(dmp.weight_bounds[:GRIPPER]),
        regularization=FIT_REGULARIZATION,
    )


def _fit_with_tail(
    raw: PathPlan, dmp: CartesianDMP, ctx: _Context
) -> tuple[PathPlan, FitResult, FitCheck]:
    """Fit, holding still at the end for longer until the rollout follows the path closely.

    Late bases barely move the DMP (its forcing fades out so it reaches the goal), so a path
    whose shape lasts until T cannot be matched within the weight bounds; waiting at the goal
    for a while moves the shape to earlier bases. Candidates are scored by whether the rolled
    out DMP passes ``fit_check``, then by how far it misses, then by the worst fit error.
    """
    start = ctx.arm.pose
    skip = tuple(n for n in (ctx.subtask.object, ctx.subtask.target) if n is not None)
    obstacles = ctx.obstacles(skip)
    best: tuple[tuple[bool, float, float], PathPlan, FitResult, FitCheck] | None = None
    for tail in TAIL_FRACTIONS:
        candidate = raw if tail == 0 else _with_tail(raw, tail * raw.duration_s)
        path = settle_gripper_events(candidate, dmp.n_basis)
        fit = _fit(path, dmp)
        error = float(fit.residual_max[:3].max())
        weights = np.zeros((N_CARTESIAN_DOFS, dmp.n_basis))
        weights[:GRIPPER] = fit.weights
        rolled = cartesian_rollout(
            DMPParameters(weights, fit.goal, max(1.0, path.duration_s)),
            np.array([*fit.start, float(start[GRIPPER])]),
            dmp,
            n_samples=601,
        )
        check = check_fit(
            rolled.positions[:, :3],
            path,
            sample_path(path, 601)[:, :3],
            obstacles,
            hang_m=ctx.hang_m,
            held_radius_m=ctx.held_radius_m,
            clearance_m=ctx.clearance_m,
            floor_m=ctx.robot.envelope.floor_m,
        )
        score = (not check.ok, check.badness_m, error)
        if best is None or score < best[0]:
            best = (score, path, fit, check)
        if check.ok and error <= GOOD_FIT_M:
            break
    assert best is not None
    return best[1], best[2], best[3]


def _with_tail(path: PathPlan, tail_s: float) -> PathPlan:
    linear = None if path.linear is None else np.append(path.linear, False)
    return PathPlan(
        np.append(path.times_s, path.times_s[-1] + tail_s),
        np.vstack((path.poses, path.poses[-1])),
        path.events,
        linear,
        path.marks,
    )


def fit_motion(
    subtask: Subtask,
    scene: SceneState,
    arm: ArmState,
    dmp: CartesianDMP,
    correction: Correction = NO_CORRECTION,
    robot: RobotDescription = TABLETOP_DESCRIPTION,
    orientation: Orientation = Orientation.EULER,
) -> FittedMotion:
    """Build the subtask's path from ``arm`` (with the feedback's ``correction``) and fit it.

    Each of ``ROUTINGS`` is tried until the rolled-out DMP follows the path (``fit_check``);
    ``PlanningError`` says where the best one still misses. With ``Orientation.QUATERNION`` the
    path's orientation is fitted by the orientation DMP instead of yaw (``orientation_fit``).
    """
    build = builder_for(subtask.action)
    tried: list[tuple[FitCheck, _Built, PathPlan, FitResult]] = []
    for routing in ROUTINGS:
        ctx = _Context(subtask, scene, arm, correction, robot, routing)
        built = build(ctx)
        path, fit, check = _fit_with_tail(built.path, dmp, ctx)
        tried.append((check, built, path, fit))
        if check.ok:
            break
    check, built, path, fit = min(tried, key=lambda t: t[0].badness_m)
    if not check.ok:
        raise PlanningError(
            f"the DMP fitted for {subtask.text} misses its path: {check.describe()}, after "
            f"{len(tried)} routings and {len(TAIL_FRACTIONS)} durations each"
        )
    duration = max(1.0, path.duration_s)
    weights = np.zeros((N_CARTESIAN_DOFS, dmp.n_basis))
    weights[:GRIPPER] = fit.weights
    centers = basis_centers(dmp.config)
    closure = float(arm.pose[GRIPPER])
    for event in path.events:
        phase = event.time_s / path.duration_s
        index = min(len(centers) - 1, int(np.searchsorted(centers, phase - 1e-9)))
        weights[GRIPPER, index] += event.closure - closure
        closure = event.closure
    np.clip(
        weights[GRIPPER],
        -dmp.weight_bounds[GRIPPER],
        dmp.weight_bounds[GRIPPER],
        out=weights[GRIPPER],
    )
    anchor = built.anchor
    end = path.end
    dz = float(end[Z] - anchor.position_m[2])
    dyaw = float(wrap_half_turn(float(end[YAW]) - object_yaw(anchor)))
    goal = anchor_goal(anchor, dz, dyaw, float(arm.pose[YAW]))
    if not np.allclose(goal, end, atol=1e-6):
        raise PlanningError(f"internal: path for {subtask.text} ends at {end}, goal is {goal}")
    residual = float(fit.residual_max[:3].max())
    plan = MotionPlan(
        weights=weights,
        dz_m=dz,
        dyaw_rad=dyaw,
        duration_s=duration,
        goal_object=anchor.name,
        reason=f"{built.note}; fitted to a {path.duration_s:.1f} s path, worst fit error "
        f"{residual * 1000:.1f} mm, passes its waypoints within "
        f"{check.waypoint_miss_m * 1000:.1f} mm"
        + (f"; feedback: {correction.note()}" if correction.note() else ""),
        label=subtask.text,
    )
    if orientation is Orientation.QUATERNION:
        anchor_yaw = float(anchor_goal(anchor, dz, 0.0, float(arm.pose[YAW]))[YAW])
        plan, turn_error = in_quaternion_space(plan, sample_path(path, 201), anchor_yaw, dmp)
        plan = replace(
            plan, reason=f"{plan.reason}; orientation fit error {turn_error * 1000:.1f} mrad"
        )
    held = arm.held
    hang = arm.hang_m
    if any(e.closure > 0.5 for e in path.events) and subtask.action in GRASPS:
        held = subtask.object
        obj = scene.get(subtask.object or "")
        hang = max(0.0, float(end[Z]) - _bottom(obj))
    elif path.events and path.events[-1].closure < 0.5:
        held, hang = None, 0.0
    end_pose = np.array([*end, closure])
    return FittedMotion(plan, path, residual, ArmState(end_pose, held, hang), check)


class RuleBasedGenerator:
    """The rule-based planner's pi_G: no model, no key, only the scene perception reports and
    the robot's description (table height, tool geometry, envelope floor)."""

    def __init__(
        self,
        dmp: CartesianDMP = CartesianDMP(),
        *,
        description: RobotDescription = TABLETOP_DESCRIPTION,
        on_call: CallListener | None = None,
        orientation: Orientation = Orientation.EULER,
    ) -> None:
        self.dmp = dmp
        self.description = description
        self.on_call = on_call
        self.orientation = orientation

    @property
    def name(self) -> str:
        return "rule-based planner"

    def generate(self, request: GenerationRequest) -> MotionPlan:
        subtask = request.subtask
        if subtask.done:
            raise PlanningError("cannot generate a motion for 'done'")
        motion = fit_motion(
            subtask,
            request.scene,
            arm_state(request.scene),
            self.dmp,
            interpret_feedback(request.feedback),
            self.description,
            self.orientation,
        )
        notify(
            self.on_call,
            PolicyCall("generator", self.name, f"{subtask.text}: {plan_summary(motion.plan)}"),
        )
        return motion.plan

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]:
        """Decomposer-free: compile the task and chain the motions from the first scene only."""
        subtasks = compile_task(request.task, request.scene)
        arm = arm_state(request.scene)
        correction = interpret_feedback(request.feedback)
        plans = []
        for subtask in subtasks:
            motion = fit_motion(
                subtask,
                request.scene,
                arm,
                self.dmp,
                correction,
                self.description,
                self.orientation,
            )
            plans.append(motion.plan)
            arm = motion.end_state
        notify(
            self.on_call,
            PolicyCall(
                "generator", self.name, f"{len(plans)} DMPs: " + ", ".join(p.label for p in plans)
            ),
        )
        return tuple(plans)
