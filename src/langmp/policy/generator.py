"""The generator pi_G: from a subtask to DMP weights W and goal offsets (dz, dyaw).

``MotionPlan`` is what any generator returns; ``dmp_action_schema`` is the pydantic schema a
model must fill (one weight vector per DoF of length n_basis, each weight inside the DMP's
bounds), built for the configured DMP so its sizes and bounds are always the DMP's own.
``VLMGenerator`` asks a vision-language model, offering it tools where configured (the
``rollout`` tool, ``rollout_tool.py``); the rule-based planner lives in ``rule_based``.
In the decomposer-free ablation a generator plans the whole task as a sequence of plans, each
naming its own goal object.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cache
from typing import Annotated, Any, Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, Field, create_model

from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP, DMPParameters
from langmp.errors import InvalidInputError, PlanningError, UnknownObjectError
from langmp.models import ImagePart, ModelRequest, TextPart, Tool, VisionLanguageModel
from langmp.perception.scene import SceneState
from langmp.policy.calls import CallListener, call_from_reply, notify
from langmp.policy.subtask import Subtask, resolve_name
from langmp.policy.templates import DEFAULT_VERSION, load_prompt

FloatArray = NDArray[np.float64]

DZ_RANGE_M = (-0.30, 0.60)
"""Goal height offsets a generator may ask for, relative to the goal object's center."""
DURATION_RANGE_S = (1.0, 20.0)
DEFAULT_MAX_TOOL_CALLS = 4
"""Tool calls a generator's model may make per subtask (``--max-tool-calls``)."""


@dataclass(frozen=True)
class MotionPlan:
    """One DMP action before it is anchored: weights (5, n_basis) and the goal offsets.

    The goal is ``(p_x, p_y, p_z + dz_m, p_yaw + dyaw_rad)`` of ``goal_object``'s pose ``p``.
    """

    weights: FloatArray = field(repr=False)
    dz_m: float
    dyaw_rad: float
    duration_s: float
    goal_object: str
    reason: str = ""
    label: str = ""
    """What this DMP does, for logs and plots ("GRASP(banana)")."""

    def __post_init__(self) -> None:
        # The goal is only known once anchored; DMPParameters checks the weights' shape and
        # values and the duration the same way for both (the bounds are checked at rollout).
        checked = DMPParameters(self.weights, np.zeros(4), self.duration_s)
        for name in ("dz_m", "dyaw_rad"):
            if not math.isfinite(getattr(self, name)):
                raise InvalidInputError(f"{name} must be finite, got {getattr(self, name)}")
        object.__setattr__(self, "weights", checked.weights)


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


@dataclass(frozen=True)
class SequenceRequest:
    """Inputs of the decomposer-free generator: the whole task instead of one subtask."""

    task: str
    scene: SceneState
    description: str
    grounding: str
    image: NDArray[np.uint8] | None = field(default=None, repr=False)
    feedback: tuple[str, ...] = ()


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


def _action_fields(n_basis: int, bounds: tuple[float, ...]) -> dict[str, Any]:
    units = ("m", "m", "m", "rad", "closure steps")
    fields: dict[str, Any] = {}
    for dof, unit, bound in zip(CARTESIAN_DOFS, units, bounds, strict=True):
        fields[f"{dof}_weights"] = _weight_field(
            n_basis, bound, f"{n_basis} {dof} weights in {unit}, each within +-{bound:g}"
        )
    fields["dz_m"] = (
        float,
        Field(
            ge=DZ_RANGE_M[0],
            le=DZ_RANGE_M[1],
            description="goal height relative to the goal object's center, m",
        ),
    )
    fields["dyaw_rad"] = (
        float,
        Field(ge=-math.pi, le=math.pi, description="goal yaw relative to the object's yaw, rad"),
    )
    fields["duration_s"] = (
        float,
        Field(ge=DURATION_RANGE_S[0], le=DURATION_RANGE_S[1], description="T in seconds"),
    )
    return fields


@cache
def dmp_action_schema(n_basis: int, bounds: tuple[float, ...]) -> type[BaseModel]:
    """Pydantic model of one DMP action for ``n_basis`` bases and per-DoF weight bounds."""
    return create_model(
        "DMPAction",
        reasoning=(str, Field(description="short reasoning about the motion, first")),
        **_action_fields(n_basis, bounds),
    )


@cache
def dmp_sequence_schema(n_basis: int, bounds: tuple[float, ...]) -> type[BaseModel]:
    """Pydantic model of a whole task as DMPs, each with its goal object (D/F ablation)."""
    step = create_model(
        "DMPStep",
        label=(str, Field(description="what this DMP does, e.g. GRASP(sponge)")),
        goal_object=(str, Field(description="scene name of the object anchoring the goal")),
        **_action_fields(n_basis, bounds),
    )
    return create_model(
        "DMPSequence",
        reasoning=(str, Field(description="short reasoning about the whole task, first")),
        steps=(list[step], Field(min_length=1, max_length=12)),  # type: ignore[valid-type]
    )


def schema_for_dmp(dmp: CartesianDMP) -> type[BaseModel]:
    return dmp_action_schema(dmp.n_basis, tuple(dmp.weight_bounds))


def plan_from_values(
    values: BaseModel, goal_object: str, label: str, reason: str = ""
) -> MotionPlan:
    """A ``MotionPlan`` from a validated ``DMPAction`` (or ``DMPStep``)."""
    data = values.model_dump()
    weights = np.array([data[f"{dof}_weights"] for dof in CARTESIAN_DOFS], dtype=np.float64)
    return MotionPlan(
        weights=weights,
        dz_m=float(data["dz_m"]),
        dyaw_rad=float(data["dyaw_rad"]),
        duration_s=float(data["duration_s"]),
        goal_object=goal_object,
        reason=reason or str(data.get("reasoning", "")),
        label=label,
    )


def _feedback_text(feedback: Sequence[str]) -> str:
    if not feedback:
        return "No feedback yet."
    return "\n".join(f"{i + 1}. {text}" for i, text in enumerate(feedback))


def _user_parts(text: str, image: NDArray[np.uint8] | None) -> tuple[TextPart | ImagePart, ...]:
    if image is None:
        return (TextPart(text),)
    return (TextPart(text), ImagePart(image, label="Camera image of the scene:"))


class VLMGenerator:
    """pi_G as a vision-language model filling ``DMPAction`` from prompts/generator.v1.md."""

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
    ) -> None:
        """``tools`` gives each request's tools (``rollout_tool.generator_tools``); the model may
        call them ``max_tool_calls`` times per subtask before it answers."""
        self.model = model
        self.dmp = dmp
        self.on_call = on_call
        self.prompt_version = prompt_version
        self.temperature = temperature
        self.tools = tools
        self.max_tool_calls = max_tool_calls

    @property
    def name(self) -> str:
        return self.model.name

    def generate(self, request: GenerationRequest) -> MotionPlan:
        subtask = request.subtask
        if subtask.done or subtask.goal_object is None:
            raise PlanningError(f"cannot generate a motion for {subtask.text!r}")
        system = load_prompt("generator", self.prompt_version).render(
            grounding=request.grounding, n_basis=self.dmp.n_basis
        )
        user = load_prompt("generator_user", self.prompt_version).render(
            task=request.task,
            subtask=subtask.text,
            goal_object=subtask.goal_object,
            goal_rule=_goal_rule(subtask),
            completed=", ".join(s.text for s in request.completed) or "none",
            description=request.description,
            feedback=_feedback_text(request.feedback),
        )
        goal_object = subtask.goal_object
        checked = self.model.complete(
            ModelRequest(
                system=system,
                user=_user_parts(user, request.image),
                output_schema=schema_for_dmp(self.dmp),
                purpose="generator",
                temperature=self.temperature,
                **self._tool_options(request),
            ),
            lambda values: plan_from_values(values, goal_object, subtask.text),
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
        system = load_prompt("generator", self.prompt_version).render(
            grounding=request.grounding, n_basis=self.dmp.n_basis
        )
        user = load_prompt("generator_sequence", self.prompt_version).render(
            task=request.task,
            names=", ".join(request.scene.names),
            description=request.description,
            feedback=_feedback_text(request.feedback),
        )
        schema = dmp_sequence_schema(self.dmp.n_basis, tuple(self.dmp.weight_bounds))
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
                plans.append(plan_from_values(schema_step(values, i), goal, step["label"]))
            return tuple(plans)

        checked = self.model.complete(
            ModelRequest(
                system=system,
                user=_user_parts(user, request.image),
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
    return (
        f"goal {plan.goal_object} dz {plan.dz_m:+.3f} m, dyaw {plan.dyaw_rad:+.2f} rad, "
        f"T {plan.duration_s:.1f} s" + (f", gripper {' '.join(gripper)}" if gripper else "")
    )


plan_summary = _plan_summary
