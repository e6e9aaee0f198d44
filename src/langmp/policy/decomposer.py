"""The decomposer pi_D: from the task, the scene and the subtasks done so far to the next subtask.

``VLMDecomposer`` asks a vision-language model for ``SubtaskReply`` and validates the subtask
against the scene's object names through the model's ``validate`` hook, so an unknown object or
a malformed template goes back to the model, with the valid names, in the same bounded
correction rounds as schema problems; when they run out the call raises
``ReplyValidationError`` quoting what the model wrote. Its prompt is ``decomposer.v3`` by
default: the subtasks completed, those exhausted with the feedback on their last attempt, and
each piece of feedback on the current subtask's attempts labeled by that subtask and the attempt
(``v2`` as issue 29 left it; ``v1``, kept so that older recordings replay, lists every subtask
Algorithm 1 moved past as completed).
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
from langmp.policy.templates import load_prompt

DECOMPOSER_PROMPT_VERSION = "v3"
"""The decomposer prompts' default version (``prompts/decomposer*.v3.md``)."""


@dataclass(frozen=True)
class ExhaustedSubtask:
    """A subtask the judge still rejected after its last refinement: Algorithm 1 moved past it,
    but it is not done. ``feedback`` is the judge's last word on it; ``after`` how many of the
    request's completed subtasks came before it."""

    subtask: Subtask
    feedback: str
    after: int
    attempts: int = 0
    """How many attempts the judge rejected (0: not counted, in requests made before v3)."""


@dataclass(frozen=True)
class DecompositionRequest:
    """Inputs of pi_D: the task tau, the image o, the description theta and the done subtasks Pi.

    ``completed`` holds the subtasks accepted (or unjudged, J/F), ``exhausted`` those Algorithm 1
    moved past without acceptance. ``feedback`` holds the refinements r given on the earlier
    attempts at ``attempted``, the subtask of the current slot (never another subtask's).
    """

    task: str
    scene: SceneState
    description: str
    completed: tuple[Subtask, ...] = ()
    image: NDArray[np.uint8] | None = field(default=None, repr=False)
    feedback: tuple[str, ...] = ()
    earlier: tuple[Subtask, ...] = ()
    """Subtasks done for earlier tasks in the same scene, before this task began (a chain)."""
    exhausted: tuple[ExhaustedSubtask, ...] = ()
    attempted: Subtask | None = None
    """The subtask ``feedback`` is about (None without feedback)."""
    judged: bool = True
    """Whether a judge accepted ``completed`` (False: J/F, nobody checked them)."""

    @property
    def moved_past(self) -> tuple[Subtask, ...]:
        """Every subtask Algorithm 1 moved past (Pi), in order: completed and exhausted."""
        done = list(self.completed)
        for exhausted in sorted(self.exhausted, key=lambda e: e.after, reverse=True):
            done.insert(exhausted.after, exhausted.subtask)
        return tuple(done)


class Decomposer(Protocol):
    """pi_D: returns the next subtask, validated against ``request.scene``, or ``done``."""

    @property
    def name(self) -> str: ...

    def next_subtask(self, request: DecompositionRequest) -> Subtask: ...


def _completed_text(
    request: DecompositionRequest, subtasks: Sequence[Subtask] | None = None
) -> str:
    """Pi (``subtasks``, by default every subtask moved past, as ``v1`` says) for the prompt; a
    chain's earlier subtasks follow, said to be for earlier tasks (the text is unchanged without
    them, so recorded replies still replay)."""
    chosen = request.moved_past if subtasks is None else subtasks
    done = ", ".join(s.text for s in chosen) or "none"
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


def _exhausted_text(request: DecompositionRequest) -> str:
    """Each exhausted subtask with the judge's last feedback on it (v2)."""
    if not request.exhausted:
        return "none"
    return "\n".join(
        f"- {e.subtask.text}: not accepted; the judge's last feedback: {e.feedback}"
        for e in request.exhausted
    )


def labeled_feedback(subtask: str, feedback: Sequence[str]) -> str:
    """Each refinement under the subtask and the attempt (1 first) it was given on, so the model
    never reads one attempt's feedback as another's (v3, and the generator's v2)."""
    return "\n".join(f"- {subtask}, attempt {i + 1}: {text}" for i, text in enumerate(feedback))


def exhausted_lines(exhausted: Sequence[ExhaustedSubtask]) -> str:
    """Each exhausted subtask, said to be not done, with the judge's feedback on its last
    attempt, labeled by that attempt (v3, and the generator's v2)."""
    if not exhausted:
        return "none"
    return "\n".join(
        f"- {e.subtask.text}: not done; "
        + (
            f"the judge rejected all {e.attempts} attempts; its feedback on attempt "
            f"{e.attempts}: {e.feedback}"
            if e.attempts
            else f"the judge's feedback on its last attempt: {e.feedback}"
        )
        for e in exhausted
    )


def _attempt_feedback_text(request: DecompositionRequest) -> str:
    """The feedback on the current subtask's attempts, under its name (v2)."""
    if not request.feedback:
        return "none"
    about = request.attempted.text if request.attempted is not None else "the last subtask"
    return f"on {about}:\n" + _feedback_text(request.feedback)


def render_decomposer_user(request: DecompositionRequest, version: str) -> str:
    """The user prompt of ``decomposer_user.VERSION`` for ``request``."""
    template = load_prompt("decomposer_user", version)
    values: dict[str, object] = {
        "task": request.task,
        "description": request.description,
        "other_names": describe_names(request.scene),
    }
    if version == "v1":
        values |= {
            "completed": _completed_text(request),
            "feedback": _feedback_text(request.feedback),
        }
    elif version == "v3":
        about = request.attempted.text if request.attempted is not None else "the last subtask"
        values |= {
            "checked": "the judge accepted them" if request.judged else "no judge checked them",
            "completed": _completed_text(request, request.completed),
            "exhausted": exhausted_lines(request.exhausted),
            "retried": about if request.feedback else "none",
            "feedback": labeled_feedback(about, request.feedback) or "none",
        }
    else:
        values |= {
            "completed": _completed_text(request, request.completed),
            "exhausted": _exhausted_text(request),
            "feedback": _attempt_feedback_text(request),
        }
    return template.render(**values)


class VLMDecomposer:
    """pi_D as a vision-language model, prompted with prompts/decomposer.VERSION.md."""

    def __init__(
        self,
        model: VisionLanguageModel,
        *,
        on_call: CallListener | None = None,
        prompt_version: str = DECOMPOSER_PROMPT_VERSION,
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
        text = render_decomposer_user(request, self.prompt_version)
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
