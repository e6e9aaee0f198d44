"""The reply schemas a model fills for the generator, and the ``MotionPlan`` read from a reply.

``dmp_action_schema`` is the pydantic schema of one DMP action (one weight vector per DoF of
length n_basis, each weight inside the DMP's bounds), built for the configured DMP so its sizes
and bounds are always the DMP's own; ``dmp_sequence_schema`` is a whole task of them, each naming
its own goal object (the decomposer-free ablation). With ``GoalForm.EXTENDED`` (beyond the paper)
the schema also asks for an anchor and offsets dx, dy (``langmp.policy.goal``).
"""

from __future__ import annotations

import math
from functools import cache
from typing import Annotated, Any, Final, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, BeforeValidator, Field, create_model

from langmp.constants import CARTESIAN_DOFS, YAW
from langmp.dmp import ORIENTATION_DOFS, CartesianDMP, Orientation
from langmp.policy.generator import MotionPlan, OrientationPlan
from langmp.policy.goal import (
    TARGET_ANCHOR,
    GoalAnchor,
    GoalForm,
    OffsetFrame,
    TablePoint,
    YawBranch,
    goal_anchor_of,
    table_place,
)

DZ_RANGE_M = (-0.30, 0.60)
"""Goal height offsets a generator may ask for, relative to the goal object's center."""
DURATION_RANGE_S = (1.0, 20.0)

DXY_RANGE_M = (-0.50, 0.50)
"""Horizontal goal offsets a generator may ask for in the extended goal form."""

ANGLE_TOLERANCE_RAD: Final = 0.005
"""How far past +-pi an angle may be written (pi rounded up to 3.142) and still be read."""


def pi_rounded(value: Any) -> Any:
    """A number within ``ANGLE_TOLERANCE_RAD`` outside [-pi, pi] as +-pi, the angle it rounds
    (not wrapped by a full turn: with ``yaw_branch`` "as_given" -pi and +pi turn the wrist
    opposite ways); anything else unchanged, for the range check to judge."""
    number = isinstance(value, int | float) and not isinstance(value, bool)
    if number and math.pi < abs(value) <= math.pi + ANGLE_TOLERANCE_RAD:
        return math.copysign(math.pi, value)
    return value


Angle = Annotated[float, Field(ge=-math.pi, le=math.pi), BeforeValidator(pi_rounded)]
"""An angle in [-pi, pi] rad, accepting a rounded +-pi (the JSON schema still says [-pi, pi])."""


def shorter_rotation(rotation: list[float]) -> list[float]:
    """A rotation vector turning up to ``ANGLE_TOLERANCE_RAD`` past pi as the same rotation
    the short way round (norm 2 pi - |r|, the other way); any other unchanged."""
    norm = math.sqrt(sum(v * v for v in rotation))
    if math.pi < norm <= math.pi + ANGLE_TOLERANCE_RAD:
        return [v * (1.0 - 2 * math.pi / norm) for v in rotation]
    return rotation


YAW_BRANCH_TEXT: Final = (
    "which equivalent goal yaw the wrist turns to: 'nearest' (of the goal yaw and it plus or "
    "minus pi, the one nearer the current yaw; a tie turns counter-clockwise) or 'as_given' "
    "(exactly the anchor's yaw plus dyaw_rad)"
)


def _weight_field(n_basis: int, bound: float, description: str) -> Any:
    item = Annotated[float, Field(ge=-bound, le=bound)]
    return (
        Annotated[list[item], Field(min_length=n_basis, max_length=n_basis)],
        Field(description=description),
    )


ANCHOR_FORMS: Final = (
    f"{TARGET_ANCHOR!r} (the subtask's goal object), an object's scene name, "
    + ", ".join(repr(p.text) for p in TablePoint)
    + ", or 'between OBJECT and OBJECT'"
)


def _extended_fields() -> dict[str, Any]:
    return {
        "anchor": (str, Field(description="the point the offsets start from: " + ANCHOR_FORMS)),
        "offset_frame": (
            Literal["base", "anchor"],
            Field(description="axes of dx_m, dy_m: the robot base's, or the anchor's yaw"),
        ),
        "dx_m": (
            float,
            Field(ge=DXY_RANGE_M[0], le=DXY_RANGE_M[1], description="goal x offset, m"),
        ),
        "dy_m": (
            float,
            Field(ge=DXY_RANGE_M[0], le=DXY_RANGE_M[1], description="goal y offset, m"),
        ),
    }


def _action_fields(
    n_basis: int,
    bounds: tuple[float, ...],
    form: GoalForm,
    orientation: Orientation = Orientation.EULER,
    yaw_choice: bool = False,
) -> dict[str, Any]:
    """The fields of one DMP action; ``yaw_choice`` adds ``yaw_branch`` (generator prompts v2
    on), so the model picks the wrist's branch."""
    units = ("m", "m", "m", "rad", "closure steps")
    fields: dict[str, Any] = {}
    for dof, unit, bound in zip(CARTESIAN_DOFS, units, bounds, strict=True):
        if dof == CARTESIAN_DOFS[YAW] and orientation is Orientation.QUATERNION:
            for axis, name in zip("xyz", ORIENTATION_DOFS, strict=True):
                fields[f"{name}_weights"] = _weight_field(
                    n_basis,
                    bound,
                    f"{n_basis} weights in rad rotating the gripper about base {axis}, each "
                    f"within +-{bound:g}",
                )
            continue
        fields[f"{dof}_weights"] = _weight_field(
            n_basis, bound, f"{n_basis} {dof} weights in {unit}, each within +-{bound:g}"
        )
    if form is GoalForm.EXTENDED:
        fields.update(_extended_fields())
    fields["dz_m"] = (
        float,
        Field(
            ge=DZ_RANGE_M[0],
            le=DZ_RANGE_M[1],
            description="goal height relative to the anchor (the goal object's center), m",
        ),
    )
    if orientation is Orientation.QUATERNION:
        angle = Annotated[Angle, Field(allow_inf_nan=False)]
        fields["goal_rotation_rad"] = (
            Annotated[
                list[angle],
                Field(min_length=3, max_length=3),
                AfterValidator(shorter_rotation),
            ],
            Field(
                description="goal orientation: the gripper pointing down at the object's yaw, "
                "rotated by this rotation vector [rx, ry, rz] (rad, base axes; norm <= pi)"
            ),
        )
    else:
        fields["dyaw_rad"] = (
            Angle,
            Field(description="goal yaw relative to the object's yaw, rad"),
        )
        if yaw_choice:
            fields["yaw_branch"] = (
                Literal["nearest", "as_given"],
                Field(default=YawBranch.NEAREST.value, description=YAW_BRANCH_TEXT),
            )
    fields["duration_s"] = (
        float,
        Field(ge=DURATION_RANGE_S[0], le=DURATION_RANGE_S[1], description="T in seconds"),
    )
    return fields


@cache
def dmp_action_schema(
    n_basis: int,
    bounds: tuple[float, ...],
    form: GoalForm = GoalForm.PAPER,
    orientation: Orientation = Orientation.EULER,
    yaw_choice: bool = False,
) -> type[BaseModel]:
    """Pydantic model of one DMP action for ``n_basis`` bases and per-DoF weight bounds; with
    ``Orientation.QUATERNION`` the yaw weights and dyaw_rad become rx, ry, rz weights and
    goal_rotation_rad; ``yaw_choice`` adds ``yaw_branch``."""
    return create_model(
        "DMPAction",
        reasoning=(str, Field(description="short reasoning about the motion, first")),
        **_action_fields(n_basis, bounds, form, orientation, yaw_choice),
    )


@cache
def dmp_sequence_schema(
    n_basis: int,
    bounds: tuple[float, ...],
    form: GoalForm = GoalForm.PAPER,
    orientation: Orientation = Orientation.EULER,
    yaw_choice: bool = False,
) -> type[BaseModel]:
    """Pydantic model of a whole task as DMPs, each with its goal object (D/F ablation)."""
    step = create_model(
        "DMPStep",
        label=(str, Field(description="what this DMP does, e.g. GRASP(sponge)")),
        goal_object=(str, Field(description="scene name of the object anchoring the goal")),
        **_action_fields(n_basis, bounds, form, orientation, yaw_choice),
    )
    return create_model(
        "DMPSequence",
        reasoning=(str, Field(description="short reasoning about the whole task, first")),
        steps=(list[step], Field(min_length=1, max_length=12)),  # type: ignore[valid-type]
    )


def schema_for_dmp(
    dmp: CartesianDMP,
    form: GoalForm = GoalForm.PAPER,
    orientation: Orientation = Orientation.EULER,
    yaw_choice: bool = False,
) -> type[BaseModel]:
    return dmp_action_schema(dmp.n_basis, tuple(dmp.weight_bounds), form, orientation, yaw_choice)


def plan_from_values(
    values: BaseModel,
    goal_object: str,
    label: str,
    reason: str = "",
    anchor: GoalAnchor | None = None,
) -> MotionPlan:
    """A ``MotionPlan`` from a validated ``DMPAction`` (or ``DMPStep``); the extended form's
    offsets are read when the schema has them, its ``anchor`` already parsed. A table place as
    ``goal_object`` without an ``anchor`` anchors at the simulated tabletop's table."""
    if anchor is None and table_place(goal_object) is not None:
        from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION

        anchor = goal_anchor_of(goal_object, TABLETOP_DESCRIPTION)
    data = values.model_dump()
    orientation = None
    if "goal_rotation_rad" in data:
        rotation = [data[f"{name}_weights"] for name in ORIENTATION_DOFS]
        n_basis = len(rotation[0])
        data[f"{CARTESIAN_DOFS[YAW]}_weights"] = [0.0] * n_basis
        data["dyaw_rad"] = 0.0
        orientation = OrientationPlan(np.asarray(rotation), np.asarray(data["goal_rotation_rad"]))
    weights = np.array([data[f"{dof}_weights"] for dof in CARTESIAN_DOFS], dtype=np.float64)
    return MotionPlan(
        weights=weights,
        dz_m=float(data["dz_m"]),
        dyaw_rad=float(data["dyaw_rad"]),
        orientation=orientation,
        duration_s=float(data["duration_s"]),
        goal_object=goal_object,
        reason=reason or str(data.get("reasoning", "")),
        label=label,
        anchor=anchor,
        dx_m=float(data.get("dx_m", 0.0)),
        dy_m=float(data.get("dy_m", 0.0)),
        offset_frame=OffsetFrame(data.get("offset_frame", OffsetFrame.BASE)),
        yaw_branch=YawBranch(data.get("yaw_branch", YawBranch.NEAREST)),
    )


def schema_step(values: BaseModel, index: int) -> BaseModel:
    steps: list[BaseModel] = values.steps  # type: ignore[attr-defined]
    return steps[index]
