"""The generator pi_G as a vision-language model filling ``DMPAction`` (``generator_schema``).

It is offered tools where configured (the ``rollout`` tool, ``rollout_tool.py``); its prompts
are ``generator_prompt``'s. In the decomposer-free ablation it plans the whole task as a
sequence of plans, each naming its own goal object.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel

from langmp.camera import CameraModel
from langmp.dmp import CartesianDMP, Orientation
from langmp.errors import PlanningError, UnknownObjectError
from langmp.models import ImagePart, ModelRequest, TextPart, Tool, VisionLanguageModel
from langmp.perception.scene import SceneState
from langmp.policy.calls import CallListener, call_from_reply, notify
from langmp.policy.generator import GenerationRequest, MotionPlan, SequenceRequest, plan_summary
from langmp.policy.generator_prompt import render_sequence_user, render_system, render_user
from langmp.policy.generator_schema import (
    dmp_sequence_schema,
    plan_from_values,
    schema_for_dmp,
    schema_step,
)
from langmp.policy.goal import (
    GoalAnchor,
    GoalForm,
    goal_anchor_of,
    parse_anchor,
    table_place,
    table_place_names,
)
from langmp.policy.image_view import ImageView, describe_camera_axes, prepare_image
from langmp.policy.subtask import place_name, resolve_name
from langmp.policy.templates import GENERATOR_PROMPT_VERSION
from langmp.robot import RobotDescription

DEFAULT_MAX_TOOL_CALLS = 4
"""Tool calls a generator's model may make per subtask (``--max-tool-calls``)."""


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
        prompt_version: str = GENERATOR_PROMPT_VERSION,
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
        user = render_user(
            request, goal_object, self.goal_form, self.orientation, self.prompt_version, self.robot
        )
        scene = request.scene

        def plan_of(values: BaseModel) -> MotionPlan:
            anchor = self._anchor(values.model_dump(), goal_object, scene)
            return plan_from_values(values, goal_object, subtask.text, anchor=anchor)

        checked = self.model.complete(
            ModelRequest(
                system=self._system(request.grounding),
                user=self._user_parts(user, request.image, request.camera),
                output_schema=schema_for_dmp(
                    self.dmp, self.goal_form, self.orientation, self._yaw_choice
                ),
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
                f"{subtask.text}: {plan_summary(plan)}" + _tool_note(checked.reply.tool_calls),
            ),
        )
        return plan

    def _tool_options(self, request: GenerationRequest) -> dict[str, Any]:
        """The request's tools and their budget, for ``ModelRequest`` (nothing without tools)."""
        tools = self.tools(request) if self.tools is not None else ()
        return {"tools": tools, "max_tool_calls": self.max_tool_calls} if tools else {}

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]:
        user = render_sequence_user(request, self.goal_form, self.orientation, self.prompt_version)
        schema = dmp_sequence_schema(
            self.dmp.n_basis,
            tuple(self.dmp.weight_bounds),
            self.goal_form,
            self.orientation,
            self._yaw_choice,
        )
        scene = request.scene

        def plans_of(values: BaseModel) -> tuple[MotionPlan, ...]:
            plans = []
            for i, step in enumerate(values.model_dump()["steps"]):
                try:
                    goal = place_name(step["goal_object"], scene) or resolve_name(
                        step["goal_object"], scene
                    )
                except UnknownObjectError as error:
                    raise UnknownObjectError(
                        f"steps.{i}.goal_object: {error}; goal_object must be one of: "
                        + ", ".join((*scene.names, *table_place_names()))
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
        return render_system(
            grounding,
            self.dmp.n_basis,
            self.goal_form,
            self.orientation,
            self.robot,
            self.prompt_version,
        )

    @property
    def _yaw_choice(self) -> bool:
        """Whether the schema offers ``yaw_branch`` (generator prompts v2 on; v1 replays)."""
        return self.prompt_version != "v1"

    def _anchor(
        self, data: dict[str, Any], goal_object: str, scene: SceneState
    ) -> GoalAnchor | None:
        if self.goal_form is GoalForm.PAPER:
            if table_place(goal_object, scene) is None:
                return None
            return goal_anchor_of(goal_object, self.robot, scene)
        return parse_anchor(str(data["anchor"]), goal_object, scene, self.robot)


def _tool_note(tool_calls: int) -> str:
    return f" after {tool_calls} tool call{'s' * (tool_calls != 1)}" if tool_calls else ""
