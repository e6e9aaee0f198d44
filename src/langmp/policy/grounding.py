"""The task-invariant grounding prompt s_G, with every number measured from the DMP itself.

The paper's generator learns what a weight does from a hand-written prompt. Here the numbers
(basis timing and gain, gripper step timing, the convergence error at the bounds, worked
examples) come from ``langmp.dmp`` for the configured DMP, so they stay true when the number of
bases, alpha or gamma change. ``grounding_facts`` computes them; ``render_grounding`` fills the
template ``prompts/grounding.v1.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from langmp.angles import HALF_TURN_TIE_RAD, min_jerk_blend
from langmp.arrays import FloatArray
from langmp.constants import CARTESIAN_DOFS, DOF_UNITS, GRIPPER, N_CARTESIAN_DOFS, YAW, Z
from langmp.dmp import (
    BasisEffect,
    CartesianDMP,
    DMPParameters,
    Orientation,
    StepEffect,
    SuperpositionTable,
    basis_centers,
    basis_effects,
    cartesian_rollout,
    constant_weight_gain,
    fit_weights,
    step_effects,
    superposition_table,
    worst_case_final_error,
)
from langmp.dmp.facts import OrientationFacts, orientation_facts
from langmp.policy.templates import GROUNDING_PROMPT_VERSION, load_prompt
from langmp.robot import RobotDescription

EXAMPLE_DURATION_S = 4.0
EXAMPLE_PHASES = (0.0, 0.25, 0.5, 0.75, 1.0, 1.5)
"""Fractions of T at which the worked examples report the end effector."""


@dataclass(frozen=True)
class WorkedExample:
    """One DMP rolled out by the DMP module: its parameters and where it went."""

    title: str
    start_pose: FloatArray = field(repr=False)
    parameters: DMPParameters
    phases: tuple[float, ...]
    poses: FloatArray = field(repr=False)
    """(len(phases), 5) poses at ``phases`` * T."""
    note: str


@dataclass(frozen=True)
class GroundingFacts:
    """Everything the grounding prompt states, for one DMP configuration."""

    n_basis: int
    alpha: float
    beta: float
    gamma: float
    settle_fraction: float
    centers: tuple[float, ...]
    basis: tuple[BasisEffect, ...]
    superposition: SuperpositionTable
    steps: tuple[StepEffect, ...]
    constant_gain: float
    weight_bounds: tuple[float, float, float, float, float]
    worst_case_error: tuple[float, float, float, float]
    """Largest distance from the goal at the end of the horizon for x, y, z (m) and yaw (rad)."""
    examples: tuple[WorkedExample, ...]


def _sample(parameters: DMPParameters, start: FloatArray, dmp: CartesianDMP) -> FloatArray:
    trajectory = cartesian_rollout(parameters, start, dmp, n_samples=1501)
    times = np.asarray(EXAMPLE_PHASES) * parameters.duration_s
    return np.stack(
        [np.interp(times, trajectory.times_s, trajectory.positions[:, d]) for d in range(5)],
        axis=1,
    )


def _examples(dmp: CartesianDMP) -> tuple[WorkedExample, ...]:
    n = dmp.n_basis
    centers = basis_centers(dmp.config)
    start = np.array([0.40, 0.00, 0.30, 0.0, 0.0])
    goal = np.array([0.55, 0.10, 0.05, 0.0])
    examples = []

    zero = np.zeros((N_CARTESIAN_DOFS, n))
    plain = DMPParameters(zero, goal, EXAMPLE_DURATION_S)
    examples.append(
        WorkedExample(
            "all weights zero: a straight, fast reach",
            start,
            plain,
            EXAMPLE_PHASES,
            _sample(plain, start, dmp),
            "With zero weights the end effector moves almost straight to the goal and is nearly "
            "there by half of T.",
        )
    )

    lifted = zero.copy()
    early = centers <= 0.6 + 1e-9
    lifted[Z, early] = 0.2
    high = DMPParameters(lifted, goal, EXAMPLE_DURATION_S)
    examples.append(
        WorkedExample(
            "z weights +0.2 m on the bases centered at or before 0.6: stay high, then descend",
            start,
            high,
            EXAMPLE_PHASES,
            _sample(high, start, dmp),
            "Positive z weights lift the path while their bases are active; it still ends at the "
            "goal.",
        )
    )

    gripper = zero.copy()
    close_at = int(np.argmin(np.abs(centers - 0.8)))
    gripper[GRIPPER, close_at] = 1.0
    grasp = DMPParameters(gripper, goal, EXAMPLE_DURATION_S)
    examples.append(
        WorkedExample(
            f"gripper step +1 on basis {close_at} (center {centers[close_at]:.2f}): close late",
            start,
            grasp,
            EXAMPLE_PHASES,
            _sample(grasp, start, dmp),
            "The gripper stays open, then closes from that basis center on.",
        )
    )

    approach = _fitted_approach(dmp, start, goal)
    examples.append(
        WorkedExample(
            "fitted top-down approach: rise to z 0.30 m, travel, descend, close at the end",
            start,
            approach,
            EXAMPLE_PHASES,
            _sample(approach, start, dmp),
            "Weights fitted to a path that travels high and descends vertically above the goal; "
            "note the large z weights on early and middle bases, needed because late bases have "
            "little effect.",
        )
    )
    return tuple(examples)


def _fitted_approach(dmp: CartesianDMP, start: FloatArray, goal: FloatArray) -> DMPParameters:
    tt = np.linspace(0.0, 1.0, 201)
    hover = np.array([goal[0], goal[1], start[Z], goal[YAW]])
    path = np.empty((tt.size, 4))
    travel = np.clip(tt / 0.6, 0.0, 1.0)
    descent = np.clip((tt - 0.6) / 0.3, 0.0, 1.0)
    smooth_travel, _, _ = min_jerk_blend(travel)
    smooth_descent, _, _ = min_jerk_blend(descent)
    path[:] = start[:4] + (hover - start[:4]) * smooth_travel[:, None]
    path[:, Z] = hover[Z] + (goal[Z] - hover[Z]) * smooth_descent
    fit = fit_weights(
        path, dmp.config, weight_bound=np.asarray(dmp.weight_bounds[:GRIPPER]), regularization=1e-3
    )
    weights = np.zeros((N_CARTESIAN_DOFS, dmp.n_basis))
    weights[:GRIPPER] = fit.weights
    weights[GRIPPER, -1] = 1.0
    return DMPParameters(weights, goal, EXAMPLE_DURATION_S)


def grounding_facts(dmp: CartesianDMP = CartesianDMP()) -> GroundingFacts:
    """Measure every number the grounding prompt quotes."""
    config = dmp.config
    errors = tuple(worst_case_final_error(config, bound) for bound in dmp.weight_bounds[:GRIPPER])
    return GroundingFacts(
        n_basis=config.n_basis,
        alpha=config.alpha,
        beta=config.beta_value,
        gamma=config.gamma,
        settle_fraction=config.settle_fraction,
        centers=tuple(float(c) for c in basis_centers(config)),
        basis=basis_effects(config),
        superposition=superposition_table(config),
        steps=step_effects(dmp.gripper_config),
        constant_gain=constant_weight_gain(config),
        weight_bounds=dmp.weight_bounds,
        worst_case_error=(errors[0], errors[1], errors[2], errors[3]),
        examples=_examples(dmp),
    )


def _basis_table(facts: GroundingFacts) -> str:
    lines = [
        "| basis | center (of T) | peak displacement per unit weight | peak at (of T) | "
        "active from-until (of T) |",
        "|---|---|---|---|---|",
    ]
    for effect in facts.basis:
        lines.append(
            f"| {effect.index} | {effect.center_phase:.2f} | {effect.peak_gain:.3f} | "
            f"{effect.peak_phase:.2f} | {effect.active_from_phase:.2f}-"
            f"{effect.active_until_phase:.2f} |"
        )
    return "\n".join(lines)


SUPERPOSITION_DIGITS = 4
"""Decimals of the superposition table: enough that a sum over every basis at the weight bounds
stays within a millimeter of the rollout."""


def _superposition_table(facts: GroundingFacts) -> str:
    table = facts.superposition
    bases = range(facts.n_basis)
    lines = [
        "| t (of T) | reach | " + " | ".join(f"b{i}" for i in bases) + " |",
        "|---" * (facts.n_basis + 2) + "|",
    ]
    for phase, reach, row in zip(table.phases, table.reach, table.displacement, strict=True):
        cells = " | ".join(f"{v:.{SUPERPOSITION_DIGITS}f}" for v in row)
        lines.append(f"| {phase:.1f} | {reach:.{SUPERPOSITION_DIGITS}f} | {cells} |")
    return "\n".join(lines)


def _step_table(facts: GroundingFacts) -> str:
    lines = ["| basis | switches at (of T) | 90 % there at (of T) |", "|---|---|---|"]
    for effect in facts.steps:
        lines.append(f"| {effect.index} | {effect.center_phase:.2f} | {effect.settled_phase:.2f} |")
    return "\n".join(lines)


def _bounds_text(facts: GroundingFacts) -> str:
    return ", ".join(
        f"{dof} |w| <= {bound:.3f} {unit}"
        for dof, unit, bound in zip(CARTESIAN_DOFS, DOF_UNITS, facts.weight_bounds, strict=True)
    )


def _vector(values: FloatArray, digits: int = 3) -> str:
    return "[" + ", ".join(f"{v:.{digits}f}" for v in values) + "]"


def _example_text(example: WorkedExample) -> str:
    p = example.parameters
    lines = [f"### {example.title}", ""]
    lines.append(
        f"start (x, y, z, yaw, gripper) = {_vector(example.start_pose, 2)}, goal (x, y, z, yaw) "
        f"= {_vector(p.goal, 2)}, duration_s = {p.duration_s:.1f}"
    )
    for dof, name in enumerate(CARTESIAN_DOFS):
        if np.any(p.weights[dof] != 0):
            lines.append(f"- {name}_weights = {_vector(p.weights[dof])}")
    lines.append("- all other weights are 0")
    lines.append("")
    lines.append("| t (of T) | x m | y m | z m | yaw rad | gripper |")
    lines.append("|---|---|---|---|---|---|")
    for phase, pose in zip(example.phases, example.poses, strict=True):
        lines.append(
            f"| {phase:.2f} | {pose[0]:.3f} | {pose[1]:.3f} | {pose[2]:.3f} | {pose[3]:.3f} | "
            f"{pose[4]:.2f} |"
        )
    lines.append("")
    lines.append(example.note)
    return "\n".join(lines)


GROUNDING_CLEARANCE_M = 0.005
"""Margin the prompt asks for above the envelope's floor."""


def _orientation_basis_table(facts: OrientationFacts) -> str:
    lines = [
        "| basis | largest angle from the goal per rad of weight | at (of T) |",
        "|---|---|---|",
    ]
    for index, (gain, phase) in enumerate(
        zip(facts.peak_angle_per_rad, facts.peak_phase, strict=True)
    ):
        lines.append(f"| {index} | {gain:.3f} | {phase:.2f} |")
    return "\n".join(lines)


def _remaining_table(facts: OrientationFacts) -> str:
    shown = [(p, r) for p, r in zip(facts.phases, facts.remaining, strict=True) if p <= 1.0]
    return "\n".join(
        [
            "| t (of T) | " + " | ".join(f"{p:.1f}" for p, _ in shown) + " |",
            "|---" * (len(shown) + 1) + "|",
            "| rotation left | " + " | ".join(f"{r:.3f}" for _, r in shown) + " |",
        ]
    )


def _composed_table(facts: OrientationFacts) -> str:
    lines = [
        "  | goal_rotation_rad | tilt from down (rad) | heading (rad) | fingertips point along |",
        "  |---|---|---|---|",
    ]
    for rotation, tilt, heading, axis in facts.composed:
        lines.append(
            f"  | {_vector(np.asarray(rotation), 2)} | {tilt:.3f} | {heading:.3f} | "
            f"{_vector(np.asarray(axis), 3)} |"
        )
    return "\n".join(lines)


def render_orientation_grounding(
    dmp: CartesianDMP = CartesianDMP(),
    version: str = GROUNDING_PROMPT_VERSION,
    description: RobotDescription | None = None,
) -> str:
    """The quaternion option's section of s_G: every number measured from the orientation DMP
    (``langmp.dmp.facts.orientation_facts``) and the robot's envelope."""
    from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION

    robot = description or TABLETOP_DESCRIPTION
    bound = dmp.weight_bounds[YAW]
    facts = orientation_facts(dmp.config, bound)
    envelope = robot.envelope
    return load_prompt("grounding_orientation", version).render(
        composed_table=_composed_table(facts),
        max_tilt_rad=f"{envelope.max_tilt_rad:g}",
        max_angular_speed=f"{envelope.max_angular_speed_rad_s:g}",
        weight_bound=f"{bound:.3f}",
        worst_case_final_rad=f"{facts.worst_case_final_rad:.4f}",
        orientation_basis_table=_orientation_basis_table(facts),
        remaining_table=_remaining_table(facts),
    )


def _cm(value_m: float) -> str:
    return f"{value_m * 100:.1f}".removesuffix(".0")


def _trailing_links(robot: RobotDescription) -> str:
    if not robot.trailing_links:
        return "  - (this robot describes none)"
    above = robot.tool.finger_below_tcp_m
    return "\n".join(
        f"  - {link.name}: {_cm(2 * link.radius_m)} cm thick, "
        + (
            f"{_cm(link.behind_m)} cm behind the end effector"
            if link.behind_m > 0
            else "right above the end effector"
        )
        + f", its underside {_cm(link.underside_above_tcp_m + above)} cm above the fingertips"
        for link in robot.trailing_links
    )


def _wrist_range(robot: RobotDescription) -> str:
    limits = robot.envelope.yaw_from_azimuth_range_rad
    if limits is None:
        return "The robot's description gives no range for the wrist's yaw."
    low, high = limits
    return (
        f"The wrist turns the hand only so far: at a point (x, y) the yaw must stay within "
        f"[a + {low:.2f}, a + {high:.2f}] rad, where a = atan2(y, x) is the direction from the "
        f"robot's base to the point (the yaw counts whole turns: it is not wrapped). Straight "
        f"ahead (y = 0) that is yaw {low:.2f} to {high:.2f} rad; the safety envelope refuses a "
        "motion that leaves it."
    )


def _yaw_branch() -> str:
    return (
        "- The goal yaw: of the goal yaw and it plus or minus 180 degrees, the wrist turns to the "
        "one nearer its current yaw; when both are equally near (within "
        f"{HALF_TURN_TIE_RAD:g} rad: a quarter turn either way), it turns counter-clockwise, to "
        "the current yaw + 90 degrees."
    )


def _table_places(robot: RobotDescription) -> str:
    from langmp.policy.goal import TablePoint, table_anchor

    places = []
    for point in TablePoint:
        x, y, _ = table_anchor(point, robot).point_m or (0.0, 0.0, 0.0)
        places.append(f'"{point.text}" (x {x:.3f}, y {y:.3f})')
    (x_low, x_high), (y_low, y_high) = robot.envelope.x_range_m, robot.envelope.y_range_m
    return (
        ", ".join(places)
        + f". The safety envelope keeps the end effector within x {x_low:g} to {x_high:g} m and "
        f"y {y_low:g} to {y_high:g} m: a place outside that cannot be reached"
    )


def render_grounding(
    dmp: CartesianDMP = CartesianDMP(),
    version: str = GROUNDING_PROMPT_VERSION,
    description: RobotDescription | None = None,
    orientation: Orientation = Orientation.EULER,
) -> str:
    """The grounding prompt s_G for ``dmp`` on the robot ``description`` (default: the
    simulated tabletop's): its table height and tool geometry are quoted, not assumed. With
    ``Orientation.QUATERNION`` the orientation section (``render_orientation_grounding``)
    follows."""
    from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION

    robot = description or TABLETOP_DESCRIPTION
    if orientation is Orientation.QUATERNION:
        euler = render_grounding(dmp, version, robot)
        return euler + "\n\n" + render_orientation_grounding(dmp, version, robot)
    return _render(dmp, version, robot)


def _robot_facts(robot: RobotDescription) -> dict[str, str]:
    """The grounding v2 facts about the hand, the arm, the wrist and the table."""
    tool = robot.tool
    return {
        "hand_width_cm": _cm(tool.hand_width_m),
        "hand_half_width_cm": _cm(tool.hand_width_m / 2),
        "hand_depth_cm": _cm(tool.hand_depth_m),
        "hand_height_cm": _cm(tool.hand_height_m),
        "hand_above_fingertips_cm": _cm(tool.palm_above_tcp_m + tool.finger_below_tcp_m),
        "finger_thickness_cm": _cm(tool.finger_thickness_m),
        "finger_width_cm": _cm(tool.finger_width_m),
        "max_opening_cm": _cm(tool.max_opening_m),
        "outer_width_cm": _cm(tool.outer_width_m),
        "trailing_links": _trailing_links(robot),
        "wrist_range": _wrist_range(robot),
        "yaw_branch": _yaw_branch(),
        "drawing_z_m": f"{robot.envelope.floor_m:.3f}",
        "drawing_gap_mm": f"{robot.drawing_gap_m * 1000:.0f}",
        "table_places": _table_places(robot),
    }


def _render(dmp: CartesianDMP, version: str, robot: RobotDescription) -> str:
    facts = grounding_facts(dmp)
    template = load_prompt("grounding", version)
    extra = _robot_facts(robot) if version != "v1" else {}
    return template.render(
        **extra,
        table_z=f"{robot.table_height_m:g}",
        finger_drop_cm=f"{robot.tool.finger_below_tcp_m * 100:.0f}",
        min_clearance_m=f"{robot.envelope.min_height_m + GROUNDING_CLEARANCE_M:.3g}",
        n_basis=facts.n_basis,
        alpha=f"{facts.alpha:g}",
        beta=f"{facts.beta:g}",
        gamma=f"{facts.gamma:g}",
        horizon=f"{1.0 + facts.settle_fraction:g}",
        centers=_vector(np.asarray(facts.centers), 2),
        basis_table=_basis_table(facts),
        superposition_table=_superposition_table(facts),
        step_table=_step_table(facts),
        constant_gain=f"{facts.constant_gain:.3f}",
        weight_bounds=_bounds_text(facts),
        worst_case_error_m=f"{max(facts.worst_case_error[:3]):.4f}",
        worst_case_error_rad=f"{facts.worst_case_error[3]:.4f}",
        first_basis=0,
        last_basis=facts.n_basis - 1,
        examples="\n\n".join(_example_text(e) for e in facts.examples),
    )
