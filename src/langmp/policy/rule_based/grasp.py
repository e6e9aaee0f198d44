"""Whether the gripper can close across an object, across which side, or on which part (a wide
container's rim); and how to turn what it holds to a fixture (a slot).

Shared by the decomposer (refuse a task whose object does not fit before anything moves) and
the generator (the grasp's yaw). Widths are the perceived footprint; the tool is the robot's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

import numpy as np

from langmp.angles import half_turn_near, wrap_half_turn
from langmp.arrays import FloatArray
from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject
from langmp.policy.goal import object_yaw
from langmp.robot import ToolGeometry

ROUND_MARGIN_M: Final = 0.005
"""Opening kept free around a round object (its perceived diameter is less certain)."""
BOX_MARGIN_M: Final = 0.01
"""Opening kept free around a box side."""


SEAM_WORDS: Final = frozenset({"bag", "pouch", "packet", "sachet", "wrapper"})
"""Labels of soft packages: too wide to close across, they are pinched by the sealed seam along
their top, as a person picks up a bag of chips."""
SEAM_BELOW_TOP_M: Final = 0.002
"""TCP height below a seamed package's top: the pads close on the seam, above the body."""


def seam_pinch(obj: SceneObject, tool: ToolGeometry) -> bool:
    """Whether ``obj`` is a soft package too wide for the opening, to be pinched by its seam."""
    too_wide = float(min(obj.extent_m[0], obj.extent_m[1])) > tool.max_opening_m - BOX_MARGIN_M
    return too_wide and bool(set(obj.label.lower().split()) & SEAM_WORDS)


def grasp_dyaw(obj: SceneObject, tool: ToolGeometry, current_yaw_rad: float) -> float | None:
    """The yaw offset from the object's yaw to grasp across a side that fits the opening, or
    across a soft package's seam (``seam_pinch``: the seam runs along its length).

    None for a round object (any yaw grasps it). ``PlanningError`` names the object's size and
    the opening when no side fits.
    """
    if obj.yaw_rad is not None and seam_pinch(obj, tool):
        return 0.0 if float(obj.extent_m[0]) >= float(obj.extent_m[1]) else math.pi / 2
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


RIM_INSET_M: Final = 0.004
"""How far inside a container's outline the fingers straddle its rim: about half a wall."""
RIM_BELOW_TOP_M: Final = 0.01
"""TCP height below a rim's top: the fingertips reach about 2 cm down the band."""
MIN_RIM_HEIGHT_M: Final = 0.03
"""A container lower than this (a plate) has no rim band to pinch."""
HOLLOW_LABELS: Final = frozenset({"bowl", "cup", "mug", "pot", "basket", "bin", "jar", "pan"})
"""Labels of open containers whose wall can be pinched when the whole is too wide to grasp."""


@dataclass(frozen=True)
class RimGrasp:
    """A pinch of a wide container's wall: the TCP over the rim point nearest the robot, the
    fingers closing radially (one inside, one outside)."""

    xy_m: FloatArray
    z_m: float
    yaw_rad: float


def rim_grasp(
    obj: SceneObject, tool: ToolGeometry, base_xy_m: FloatArray, current_yaw_rad: float
) -> RimGrasp | None:
    """The rim pinch of ``obj`` when it is an open container too wide to close across, else
    None. The rim point nearest ``base_xy_m`` keeps the reach short and the hand away from the
    container's far wall; of the two half turns, the one nearer the current yaw."""
    across = float(min(obj.extent_m[0], obj.extent_m[1]))
    height = float(obj.extent_m[2])
    if (
        obj.label not in HOLLOW_LABELS
        or across <= tool.max_opening_m - ROUND_MARGIN_M
        or height < MIN_RIM_HEIGHT_M
    ):
        return None
    center = np.asarray(obj.position_m[:2], dtype=np.float64)
    toward = np.asarray(base_xy_m, dtype=np.float64) - center
    toward = toward / max(float(np.linalg.norm(toward)), 1e-6)
    point = center + toward * (across / 2 - RIM_INSET_M)
    radial = float(np.arctan2(toward[1], toward[0]))
    yaw = half_turn_near(radial + math.pi / 2, current_yaw_rad)  # fingers open along the radius
    return RimGrasp(point, float(obj.top_height_m) - RIM_BELOW_TOP_M, yaw)


def fixture_yaw(held: SceneObject, fixture: SceneObject, gripper_yaw_rad: float) -> float:
    """The gripper yaw that turns ``held`` (as the fingers hold it now) so its length lies along
    ``fixture``'s (a slice along a toaster's slot); the current yaw when either is round.

    Only the held object's yaw relative to the fingers matters, so a grasp across its width or
    its length both work; of the two half turns, the one nearer the current yaw.
    """
    if held.yaw_rad is None or fixture.yaw_rad is None:
        return gripper_yaw_rad
    held_in_hand = float(held.yaw_rad) - gripper_yaw_rad
    return half_turn_near(float(fixture.yaw_rad) - held_in_hand, gripper_yaw_rad)


HANG_REFUSAL: Final = (
    "the rule-based planner cannot hang things: perception reports each object's box, not the "
    "hook or loop it hangs by, nor the bar of what it would hang on"
)


ROUND_GRASP_CLEARANCE_M: Final = 0.02
"""Gap the hand keeps from a tall neighbour when it comes down on a round object; below it the
grasp turns to the yaw that keeps the hand farthest from its neighbours."""
ROUND_GRASP_YAWS: Final = 24
"""Candidate yaws over a half turn for a round object's grasp."""


def hand_gap_m(
    center_xy_m: FloatArray, yaw_rad: float, tool: ToolGeometry, neighbour: SceneObject
) -> float:
    """Gap (m, < 0: overlap) in the plane between the hand's footprint at ``center_xy_m`` and
    ``yaw_rad`` (``hand_width_m`` along the closing direction, base y at yaw 0, by
    ``hand_depth_m``) and ``neighbour``'s footprint disk."""
    offset = np.asarray(neighbour.position_m[:2], dtype=np.float64) - center_xy_m
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    across = abs(-s * offset[0] + c * offset[1]) - tool.hand_width_m / 2
    along = abs(c * offset[0] + s * offset[1]) - tool.hand_depth_m / 2
    outside = (
        math.hypot(max(across, 0.0), max(along, 0.0))
        if max(across, along) > 0
        else max(across, along)
    )
    radius = neighbour.footprint_radius_m
    return outside - radius


def round_grasp_yaw(
    obj: SceneObject,
    neighbours: tuple[SceneObject, ...],
    tool: ToolGeometry,
    current_yaw_rad: float,
    hand_bottom_z_m: float,
) -> float:
    """The yaw to come down on a round object with: the current one while the hand keeps
    ``ROUND_GRASP_CLEARANCE_M`` from every neighbour whose top reaches ``hand_bottom_z_m``;
    else, of ``ROUND_GRASP_YAWS`` over a half turn, the one farthest from them (ties: the
    smaller wrist turn), on the half turn nearer the current yaw."""
    tall = [n for n in neighbours if n.name != obj.name and n.top_height_m > hand_bottom_z_m]
    center = np.asarray(obj.position_m[:2], dtype=np.float64)

    def gap(yaw: float) -> float:
        return min((hand_gap_m(center, yaw, tool, n) for n in tall), default=math.inf)

    if gap(current_yaw_rad) >= ROUND_GRASP_CLEARANCE_M:
        return current_yaw_rad
    candidates = [
        half_turn_near(current_yaw_rad + math.pi * i / ROUND_GRASP_YAWS, current_yaw_rad)
        for i in range(ROUND_GRASP_YAWS)
    ]
    return max(candidates, key=lambda y: (round(gap(y), 4), -abs(y - current_yaw_rad)))
