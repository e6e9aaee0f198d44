"""The generator pi_G: from a subtask to DMP weights W and goal offsets (dz, dyaw).

``MotionPlan`` is what any generator returns; ``dmp_action_schema`` is the pydantic schema a
model must fill (one weight vector per DoF of length n_basis, each weight inside the DMP's
bounds), built for the configured DMP so its sizes and bounds are always the DMP's own.
``VLMGenerator`` asks a vision-language model, offering it tools where configured (the
``rollout`` tool, ``rollout_tool.py``); the rule-based planner lives in ``rule_based``.
In the decomposer-free ablation a generator plans the whole task as a sequence of plans, each
naming its own goal object. With ``GoalForm.EXTENDED`` (beyond the paper) the schema also asks
for an anchor and offsets dx, dy (``langmp.policy.goal``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cache
from typing import Annotated, Any, Final, Literal, Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, Field, create_model

from langmp.camera import CameraModel
from langmp.constants import CARTESIAN_DOFS, YAW
from langmp.dmp import ORIENTATION_DOFS, CartesianDMP, DMPParameters, Orientation
from langmp.errors import InvalidInputError, PlanningError, UnknownObjectError
from langmp.models import ImagePart, ModelRequest, TextPart, Tool, VisionLanguageModel
from langmp.perception.scene import SceneState
from langmp.policy.calls import CallListener, call_from_reply, notify
from langmp.policy.goal import (
    TARGET_ANCHOR,
    GoalAnchor,
    GoalForm,
    OffsetFrame,
    TablePoint,
    parse_anchor,
    table_anchor,
)
from langmp.policy.image_view import ImageView, describe_camera_axes, prepare_image
from langmp.policy.names import describe_names
from langmp.policy.subtask import Subtask, resolve_name
from langmp.policy.templates import DEFAULT_VERSION, load_prompt
from langmp.robot import RobotDescription

FloatArray = NDArray[np.float64]

DZ_RANGE_M = (-0.30, 0.60)
"""Goal height offsets a generator may ask for, relative to the goal object's center."""
DURATION_RANGE_S = (1.0, 20.0)
DEFAULT_MAX_TOOL_CALLS = 4
"""Tool calls a generator's model may make per subtask (``--max-tool-calls``)."""

DXY_RANGE_M = (-0.50, 0.50)
"""Horizontal goal offsets a generator may ask for in the extended goal form."""


GOAL_ROTATION_MAX_RAD: Final = math.pi
"""Largest |goal_rotation_rad|: every orientation is a rotation by at most pi."""


@dataclass(frozen=True)
class OrientationPlan:
    """The orientation of a plan in the quaternion action space (``Orientation.QUATERNION``).

    ``weights_rad`` (3, n_basis) shape the rotation vector about base x, y and z (``rx, ry,
    rz``); ``goal_rotation_rad`` (3,) is the goal orientation: the tool pointing down at the goal
    object's yaw (the Euler goal with dyaw 0), rotated by this rotation vector (base frame). A
    rotation vector rather than a quaternion, because a model can write any three numbers and
    each is an angle about a named axis; its norm is at most pi.
    """

    weights_rad: FloatArray = field(repr=False)
    goal_rotation_rad: FloatArray

    def __post_init__(self) -> None:
        weights = np.asarray(self.weights_rad, dtype=np.float64)
        rotation = np.asarray(self.goal_rotation_rad, dtype=np.float64)
        if weights.ndim != 2 or weights.shape[0] != len(ORIENTATION_DOFS):
            raise InvalidInputError(
                f"orientation weights must have shape (3, n_basis) for {ORIENTATION_DOFS}, got "
                f"{weights.shape}"
            )
        if rotation.shape != (3,):
            raise InvalidInputError(
                f"goal_rotation_rad must be 3 numbers (rx, ry, rz), got shape {rotation.shape}"
            )
        for name, array in (("orientation weights", weights), ("goal_rotation_rad", rotation)):
            if not np.all(np.isfinite(array)):
                raise InvalidInputError(f"{name} contain NaN or inf: {array.tolist()}")
        norm = float(np.linalg.norm(rotation))
        if norm > GOAL_ROTATION_MAX_RAD + 1e-9:
            raise InvalidInputError(
                f"goal_rotation_rad {rotation.tolist()} turns {norm:.3f} rad; a rotation vector "
                f"turns at most pi ({math.pi:.4f}) rad: use the same rotation the short way round"
            )
        object.__setattr__(self, "weights_rad", weights)
        object.__setattr__(self, "goal_rotation_rad", rotation)


@dataclass(frozen=True)
class MotionPlan:
    """One DMP action before it is anchored: weights (5, n_basis) and the goal offsets.

    The goal is ``(p_x, p_y, p_z + dz_m, p_yaw + dyaw_rad)`` of ``goal_object``'s pose ``p``
    (the paper's form). In the extended form ``anchor`` replaces the goal object as ``p`` and
    (dx_m, dy_m), in ``offset_frame``'s axes, are added to p_x, p_y.
    """

    weights: FloatArray = field(repr=False)
    dz_m: float
    dyaw_rad: float
    duration_s: float
    goal_object: str
    reason: str = ""
    label: str = ""
    """What this DMP does, for logs and plots ("GRASP(banana)")."""
    anchor: GoalAnchor | None = None
    """None: the goal object's center, as in the paper."""
    dx_m: float = 0.0
    dy_m: float = 0.0
    offset_frame: OffsetFrame = OffsetFrame.BASE
    orientation: OrientationPlan | None = None
    """The quaternion action space's orientation; None: yaw (the paper's Euler angle). With it,
    the yaw weights and ``dyaw_rad`` are zero."""

    def __post_init__(self) -> None:
        # The goal is only known once anchored; DMPParameters checks the weights' shape and
        # values and the duration the same way for both (the bounds are checked at rollout).
        checked = DMPParameters(self.weights, np.zeros(4), self.duration_s)
        for name in ("dz_m", "dyaw_rad", "dx_m", "dy_m"):
            if not math.isfinite(getattr(self, name)):
                raise InvalidInputError(f"{name} must be finite, got {getattr(self, name)}")
        object.__setattr__(self, "weights", checked.weights)
        if self.orientation is not None:
            if np.any(checked.weights[YAW] != 0.0) or self.dyaw_rad != 0.0:
                raise InvalidInputError(
                    "a quaternion-orientation plan sets rx, ry, rz weights and goal_rotation_rad; "
                    "its yaw weights and dyaw_rad must be zero"
                )
            if self.orientation.weights_rad.shape[1] != checked.weights.shape[1]:
                raise InvalidInputError(
                    f"orientation weights have {self.orientation.weights_rad.shape[1]} bases, "
                    f"the other DoFs {checked.weights.shape[1]}"
                )

    @property
    def orientation_mode(self) -> Orientation:
        return Orientation.EULER if self.orientation is None else Orientation.QUATERNION

    @property
    def goal_anchor(self) -> GoalAnchor:
        return self.anchor if self.anchor is not None else GoalAnchor((self.goal_object,))


@dataclass(frozen=True)
class GenerationRequest:
    """Inputs of pi_G for one subtask: phi_i, the grounding prompt s_G, the image o and theta.

    ``feedback`` holds the judge's (or the safety check's) refinements r for this subtask, oldest
    first; ``task`` is the user's instruction, kept for context.
    """

    subtask: Subtask
    task: str
    scene: SceneState
    description: str
    grounding: str
    image: NDArray[np.uint8] | None = field(default=None, repr=False)
    feedback: tuple[str, ...] = ()
    completed: tuple[Subtask, ...] = ()
    camera: CameraModel | None = None
    """The camera that took ``image``, for an overlay drawn in the base frame."""


@dataclass(frozen=True)
class SequenceRequest:
    """Inputs of the decomposer-free generator: the whole task instead of one subtask."""

    task: str
    scene: SceneState
    description: str
    grounding: str
    image: NDArray[np.uint8] | None = field(default=None, repr=False)
    feedback: tuple[str, ...] = ()
    camera: CameraModel | None = None


class Generator(Protocol):
    """pi_G. ``generate`` serves Algorithm 1; ``generate_sequence`` the D/F ablation."""

    @property
    def name(self) -> str: ...

    def generate(self, request: GenerationRequest) -> MotionPlan: ...

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]: ...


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
) -> dict[str, Any]:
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
        angle = Annotated[float, Field(ge=-math.pi, le=math.pi, allow_inf_nan=False)]
        fields["goal_rotation_rad"] = (
            Annotated[list[angle], Field(min_length=3, max_length=3)],
            Field(
                description="goal orientation: the gripper pointing down at the object's yaw, "
                "rotated by this rotation vector [rx, ry, rz] (rad, base axes; norm <= pi)"
            ),
        )
    else:
        fields["dyaw_rad"] = (
            float,
            Field(
                ge=-math.pi, le=math.pi, description="goal yaw relative to the object's yaw, rad"
            ),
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
) -> type[BaseModel]:
    """Pydantic model of one DMP action for ``n_basis`` bases and per-DoF weight bounds; with
    ``Orientation.QUATERNION`` the yaw weights and dyaw_rad become rx, ry, rz weights and
    goal_rotation_rad."""
    return create_model(
        "DMPAction",
        reasoning=(str, Field(description="short reasoning about the motion, first")),
        **_action_fields(n_basis, bounds, form, orientation),
    )


@cache
def dmp_sequence_schema(
    n_basis: int,
    bounds: tuple[float, ...],
    form: GoalForm = GoalForm.PAPER,
    orientation: Orientation = Orientation.EULER,
) -> type[BaseModel]:
    """Pydantic model of a whole task as DMPs, each with its goal object (D/F ablation)."""
    step = create_model(
        "DMPStep",
        label=(str, Field(description="what this DMP does, e.g. GRASP(sponge)")),
        goal_object=(str, Field(description="scene name of the object anchoring the goal")),
        **_action_fields(n_basis, bounds, form, orientation),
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
) -> type[BaseModel]:
    return dmp_action_schema(dmp.n_basis, tuple(dmp.weight_bounds), form, orientation)


def plan_from_values(
    values: BaseModel,
    goal_object: str,
    label: str,
    reason: str = "",
    anchor: GoalAnchor | None = None,
) -> MotionPlan:
    """A ``MotionPlan`` from a validated ``DMPAction`` (or ``DMPStep``); the extended form's
    offsets are read when the schema has them, its ``anchor`` already parsed."""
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
    )


def _feedback_text(feedback: Sequence[str]) -> str:
    if not feedback:
        return "No feedback yet."
    return "\n".join(f"{i + 1}. {text}" for i, text in enumerate(feedback))


class VLMGenerator:
    """pi_G as a vision-language model filling ``DMPAction`` from prompts/generator.v1.md.

    ``goal_form`` EXTENDED adds prompts/generator_goals.v1.md and the anchor and dx, dy fields.
    """

    def __init__(
        self,
        model: VisionLanguageModel,
        dmp: CartesianDMP = CartesianDMP(),
        *,
        on_call: CallListener | None = None,
        prompt_version: str = DEFAULT_VERSION,
        temperature: float | None = None,
        tools: Callable[[GenerationRequest], tuple[Tool, ...]] | None = None,
        max_tool_calls: int = DEFAULT_MAX_TOOL_CALLS,
        goal_form: GoalForm = GoalForm.PAPER,
        robot: RobotDescription | None = None,
        image_view: ImageView | None = None,
        orientation: Orientation = Orientation.EULER,
    ) -> None:
        """``tools`` gives each request's tools (``rollout_tool.generator_tools``); the model may
        call them ``max_tool_calls`` times per subtask before it answers. ``orientation``
        QUATERNION asks for rx, ry, rz weights and a goal rotation instead of yaw
        (prompts/generator_quaternion.v1.md)."""
        from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION

        self.model = model
        self.dmp = dmp
        self.on_call = on_call
        self.prompt_version = prompt_version
        self.temperature = temperature
        self.tools = tools
        self.max_tool_calls = max_tool_calls
        self.goal_form = goal_form
        self.robot = robot or TABLETOP_DESCRIPTION
        """Whose table the table anchors and the image overlay lie on."""
        self.image_view = image_view or ImageView()
        self.orientation = orientation

    @property
    def name(self) -> str:
        return self.model.name

    def generate(self, request: GenerationRequest) -> MotionPlan:
        subtask = request.subtask
        if subtask.done or subtask.goal_object is None:
            raise PlanningError(f"cannot generate a motion for {subtask.text!r}")
        goal_object = subtask.goal_object
        user = load_prompt("generator_user", self.prompt_version).render(
            task=request.task,
            subtask=subtask.text,
            goal_formula=_goal_formula(self.goal_form, goal_object, self.orientation),
            goal_rule=_goal_rule(subtask),
            completed=", ".join(s.text for s in request.completed) or "none",
            description=request.description,
            other_names=describe_names(request.scene),
            feedback=_feedback_text(request.feedback),
        )
        scene = request.scene

        def plan_of(values: BaseModel) -> MotionPlan:
            anchor = self._anchor(values.model_dump(), goal_object, scene)
            return plan_from_values(values, goal_object, subtask.text, anchor=anchor)

        checked = self.model.complete(
            ModelRequest(
                system=self._system(request.grounding),
                user=self._user_parts(user, request.image, request.camera),
                output_schema=schema_for_dmp(self.dmp, self.goal_form, self.orientation),
                purpose="generator",
                temperature=self.temperature,
                **self._tool_options(request),
            ),
            plan_of,
        )
        plan = checked.result
        notify(
            self.on_call,
            call_from_reply(
                "generator",
                checked.reply,
                f"{subtask.text}: {_plan_summary(plan)}" + _tool_note(checked.reply.tool_calls),
            ),
        )
        return plan

    def _tool_options(self, request: GenerationRequest) -> dict[str, Any]:
        """The request's tools and their budget, for ``ModelRequest`` (nothing without tools)."""
        tools = self.tools(request) if self.tools is not None else ()
        return {"tools": tools, "max_tool_calls": self.max_tool_calls} if tools else {}

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]:
        user = load_prompt("generator_sequence", self.prompt_version).render(
            task=request.task,
            goal_formula=_sequence_goal_formula(self.goal_form, self.orientation),
            names=", ".join(request.scene.names),
            description=request.description,
            other_names=describe_names(request.scene),
            feedback=_feedback_text(request.feedback),
        )
        schema = dmp_sequence_schema(
            self.dmp.n_basis, tuple(self.dmp.weight_bounds), self.goal_form, self.orientation
        )
        scene = request.scene

        def plans_of(values: BaseModel) -> tuple[MotionPlan, ...]:
            plans = []
            for i, step in enumerate(values.model_dump()["steps"]):
                try:
                    goal = resolve_name(step["goal_object"], scene)
                except UnknownObjectError as error:
                    raise UnknownObjectError(
                        f"steps.{i}.goal_object: {error}; goal_object must be one of: "
                        + ", ".join(scene.names)
                    ) from None
                try:
                    anchor = self._anchor(step, goal, scene)
                except UnknownObjectError as error:
                    raise UnknownObjectError(f"steps.{i}.anchor: {error}") from None
                plans.append(
                    plan_from_values(schema_step(values, i), goal, step["label"], anchor=anchor)
                )
            return tuple(plans)

        checked = self.model.complete(
            ModelRequest(
                system=self._system(request.grounding),
                user=self._user_parts(user, request.image, request.camera),
                output_schema=schema,
                purpose="generator-sequence",
                temperature=self.temperature,
            ),
            plans_of,
        )
        plans = checked.result
        notify(
            self.on_call,
            call_from_reply(
                "generator",
                checked.reply,
                f"{len(plans)} DMPs: " + ", ".join(p.label for p in plans),
            ),
        )
        return plans

    def _user_parts(
        self, text: str, image: NDArray[np.uint8] | None, camera: CameraModel | None
    ) -> tuple[TextPart | ImagePart, ...]:
        if image is None:
            return (TextPart(text),)
        notes = [] if camera is None else [describe_camera_axes(camera, self.robot)]
        shown = image
        if not self.image_view.plain:
            shown = prepare_image(image, camera, self.robot, self.image_view)
            notes.append(self.image_view.describe())
        label = "Camera image of the scene" + (f" ({'; '.join(notes)})" if notes else "") + ":"
        return (TextPart(text), ImagePart(shown, label=label))

    def _system(self, grounding: str) -> str:
        name = "generator" if self.orientation is Orientation.EULER else "generator_quaternion"
        system = load_prompt(name, self.prompt_version).render(
            grounding=grounding, n_basis=self.dmp.n_basis
        )
        if self.goal_form is GoalForm.PAPER:
            return system
        return system + "\n\n" + render_goal_forms(self.robot, self.prompt_version)

    def _anchor(
        self, data: dict[str, Any], goal_object: str, scene: SceneState
    ) -> GoalAnchor | None:
        if self.goal_form is GoalForm.PAPER:
            return None
        return parse_anchor(str(data["anchor"]), goal_object, scene, self.robot)


def render_goal_forms(robot: RobotDescription, version: str = DEFAULT_VERSION) -> str:
    """The extended goal form's prompt, with ``robot``'s table points in the base frame."""
    points = []
    for point in TablePoint:
        x, y, _ = table_anchor(point, robot).point_m or (0.0, 0.0, 0.0)
        points.append(f'  - "{point.text}" at (x {x:.3f}, y {y:.3f}) m')
    return load_prompt("generator_goals", version).render(
        table_z=f"{robot.table_height_m:g}",
        table_points="\n".join(points),
        dxy_range=f"[{DXY_RANGE_M[0]:g}, {DXY_RANGE_M[1]:g}] m",
    )


QUATERNION_GOAL_NOTE: Final = (
    " Its orientation is the gripper pointing down at p_yaw, rotated by goal_rotation_rad."
)


def _goal_formula(
    form: GoalForm, goal_object: str, orientation: Orientation = Orientation.EULER
) -> str:
    if orientation is Orientation.QUATERNION:
        if form is GoalForm.PAPER:
            position = f"The goal is (p_x, p_y, p_z + dz_m) of the pose p of {goal_object}."
        else:
            position = (
                "The goal is (a_x + dx, a_y + dy, a_z + dz_m) of the pose a of the anchor you "
                f'choose; anchor "{TARGET_ANCHOR}" is {goal_object}.'
            )
        return position + QUATERNION_GOAL_NOTE.replace("p_yaw", "that pose's yaw")
    if form is GoalForm.PAPER:
        return (
            f"The goal is (p_x, p_y, p_z + dz_m, p_yaw + dyaw_rad) of the pose p of {goal_object}."
        )
    return (
        "The goal is (a_x + dx, a_y + dy, a_z + dz_m, a_yaw + dyaw_rad) of the pose a of the "
        f'anchor you choose; anchor "{TARGET_ANCHOR}" is {goal_object}.'
    )


def _sequence_goal_formula(form: GoalForm, orientation: Orientation = Orientation.EULER) -> str:
    if orientation is Orientation.QUATERNION:
        return (
            "its goal position is (p_x, p_y, p_z + dz_m) of its anchor's pose p as it is now, in "
            "this scene (with the extended form, plus dx, dy)." + QUATERNION_GOAL_NOTE
        )
    if form is GoalForm.PAPER:
        return (
            "its goal is (p_x, p_y, p_z + dz_m, p_yaw + dyaw_rad) of that object's pose p as it\n"
            "is now, in this scene."
        )
    return (
        "its goal is (a_x + dx, a_y + dy, a_z + dz_m, a_yaw + dyaw_rad) of the pose a of the "
        f'anchor it chooses, as it is now, in this scene; anchor "{TARGET_ANCHOR}" is its '
        "goal_object."
    )


def schema_step(values: BaseModel, index: int) -> BaseModel:
    steps: list[BaseModel] = values.steps  # type: ignore[attr-defined]
    return steps[index]


def _tool_note(tool_calls: int) -> str:
    return f" after {tool_calls} tool call{'s' * (tool_calls != 1)}" if tool_calls else ""


def _goal_rule(subtask: Subtask) -> str:
    if subtask.target is not None:
        return (
            f"This subtask has the form ACTION(a) TO (b), so the goal is anchored at the second "
            f"object, {subtask.target}; {subtask.object} is the object being moved."
        )
    return f"This subtask has the form ACTION(a), so the goal is anchored at {subtask.object}."


def _plan_summary(plan: MotionPlan) -> str:
    closes = np.flatnonzero(plan.weights[-1] > 0.5)
    opens = np.flatnonzero(plan.weights[-1] < -0.5)
    gripper = []
    if closes.size:
        gripper.append(f"close@b{closes[0]}")
    if opens.size:
        gripper.append(f"open@b{opens[0]}")
    anchor = plan.goal_object
    if plan.anchor is not None:
        anchor = (
            f"{plan.anchor.text} + (dx {plan.dx_m:+.3f}, dy {plan.dy_m:+.3f}) m "
            f"in the {plan.offset_frame} frame"
        )
    turn = f"dyaw {plan.dyaw_rad:+.2f} rad"
    if plan.orientation is not None:
        rotation = ", ".join(f"{v:+.2f}" for v in plan.orientation.goal_rotation_rad)
        turn = f"goal rotation [{rotation}] rad"
    return f"goal {anchor} dz {plan.dz_m:+.3f} m, {turn}, T {plan.duration_s:.1f} s" + (
        f", gripper {' '.join(gripper)}" if gripper else ""
    )


plan_summary = _plan_summary
