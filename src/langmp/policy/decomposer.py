"""The decomposer pi_D: from the task, the scene and the subtasks done so far to the next subtask.

``VLMDecomposer`` asks a vision-language model for ``SubtaskReply`` and validates the subtask
against the scene's object names through the model's ``validate`` hook, so an unknown object or
a malformed template goes back to the model, with the valid names, in the same bounded
correction rounds as schema problems; when they run out the call raises
``ReplyValidationError`` quoting what the model wrote.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, Field

from langmp.errors import PlanningError, UnknownObjectError
from langmp.models import ImagePart, ModelRequest, TextPart, VisionLanguageModel
from langmp.perception.scene import SceneState
from langmp.policy.calls import CallListener, call_from_reply, notify
from langmp.policy.names import describe_names
from langmp.policy.subtask import Subtask, SubtaskFormatError, parse_and_validate
from langmp.policy.templates import DEFAULT_VERSION, load_prompt


@dataclass(frozen=True)
class DecompositionRequest:
    """Inputs of pi_D: the task tau, the image o, the description theta and the done subtasks Pi.

    ``feedback`` holds the refinements r given on the current subtask's earlier attempts.
    """

    task: str
    scene: SceneState
    description: str
    completed: tuple[Subtask, ...] = ()
    image: NDArray[np.uint8] | None = field(default=None, repr=False)
    feedback: tuple[str, ...] = ()
    earlier: tuple[Subtask, ...] = ()
    """Subtasks done for earlier tasks in the same scene, before this task began (a chain)."""


class Decomposer(Protocol):
    """pi_D: returns the next subtask, validated against ``request.scene``, or ``done``."""

    @property
    def name(self) -> str: ...

    def next_subtask(self, request: DecompositionRequest) -> Subtask: ...


def _completed_text(request: DecompositionRequest) -> str:
    """Pi for the prompt; a chain's earlier subtasks follow, said to be for earlier tasks (the
    text is unchanged without them, so recorded replies still replay)."""
    done = ", ".join(s.text for s in request.completed) or "none"
    if not request.earlier:
        return done
    earlier = ", ".join(s.text for s in request.earlier)
    return f"{done} (before this task, for earlier tasks in this scene: {earlier})"


class SubtaskReply(BaseModel):
    """What a model answers: its reasoning, then the subtask in template form."""

    reasoning: str = Field(description="short reasoning, first")
    subtask: str = Field(
        description="ACTION(object), ACTION(object) TO (object), or done; names as in the scene"
    )


def _feedback_text(feedback: Sequence[str]) -> str:
    return "\n".join(f"- {text}" for text in feedback) if feedback else "none"


class VLMDecomposer:
    """pi_D as a vision-language model, prompted with prompts/decomposer.v1.md."""

    def __init__(
        self,
        model: VisionLanguageModel,
        *,
        on_call: CallListener | None = None,
        prompt_version: str = DEFAULT_VERSION,
        temperature: float | None = None,
    ) -> None:
        self.model = model
        self.on_call = on_call
        self.prompt_version = prompt_version
        self.temperature = temperature

    @property
    def name(self) -> str:
        return self.model.name

    def next_subtask(self, request: DecompositionRequest) -> Subtask:
        system = load_prompt("decomposer", self.prompt_version).render()
        text = load_prompt("decomposer_user", self.prompt_version).render(
            task=request.task,
            completed=_completed_text(request),
            description=request.description,
            other_names=describe_names(request.scene),
            feedback=_feedback_text(request.feedback),
        )
        parts: tuple[TextPart | ImagePart, ...] = (TextPart(text),)
        if request.image is not None:
            parts = (*parts, ImagePart(request.image, label="Camera image of the scene:"))
        scene = request.scene

        def subtask_of(value: SubtaskReply) -> Subtask:
            try:
                return parse_and_validate(value.subtask, scene, value.reasoning)
            except SubtaskFormatError as error:
                raise PlanningError(
                    f"invalid subtask {value.subtask!r}: {error}. The scene's objects are: "
                    + ", ".join(scene.names)
                ) from None
            except UnknownObjectError as error:
                raise PlanningError(f"invalid subtask {value.subtask!r}: {error}") from None

        checked = self.model.complete(
            ModelRequest(
                system=system,
                user=parts,
                output_schema=SubtaskReply,
                purpose="decomposer",
                temperature=self.temperature,
            ),
            subtask_of,
        )
        notify(self.on_call, call_from_reply("decomposer", checked.reply, checked.result.text))
        return checked.result
