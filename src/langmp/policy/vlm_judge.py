"""A vision-language model as the subtask judge (future work in the paper).

It sees the images before and after, frames from during the motion and the end effector's path
drawn over the scene, the two scene descriptions and the subtask, and answers
``JudgeReply``: a verdict and feedback, which Algorithm 1 treats like a human's words.
"""

from __future__ import annotations

from pydantic import BaseModel, Field

from langmp.models import ImagePart, ModelRequest, TextPart, VisionLanguageModel
from langmp.policy.calls import CallListener, call_from_reply, notify
from langmp.policy.judge import JudgeRequest, Verdict
from langmp.policy.motion_evidence import MotionEvidence
from langmp.policy.templates import JUDGE_PROMPT_VERSION, load_prompt


class JudgeReply(BaseModel):
    reasoning: str = Field(description="short reasoning, first")
    success: bool = Field(description="whether the subtask was achieved")
    feedback: str = Field(description="what to change next time; empty when successful")


TRACE_LABEL = (
    "The end effector's measured path, drawn as its shadow on the table over the scene image "
    "(blue at the start, red at the end; yellow square: the gripper closed, ring: it opened):"
)


def motion_parts(motion: MotionEvidence) -> list[ImagePart]:
    """The key frames and the trace as labelled images, in the order they happened."""
    count = len(motion.key_frames)
    parts = [
        ImagePart(frame, label=f"During the motion ({i + 1} of {count}):")
        for i, frame in enumerate(motion.key_frames)
    ]
    if motion.trace is not None:
        parts.append(ImagePart(motion.trace, label=TRACE_LABEL))
    return parts


class VLMJudge:
    def __init__(
        self,
        model: VisionLanguageModel,
        *,
        on_call: CallListener | None = None,
        prompt_version: str = JUDGE_PROMPT_VERSION,
    ) -> None:
        self.model = model
        self.on_call = on_call
        self.prompt_version = prompt_version

    @property
    def name(self) -> str:
        return self.model.name

    def judge(self, request: JudgeRequest) -> Verdict:
        text = load_prompt("judge_user", self.prompt_version).render(
            task=request.task,
            subtask=request.subtask,
            execution=request.execution or "ran to its end",
            before=request.before_description,
            after=request.after_description,
        )
        parts: list[TextPart | ImagePart] = [TextPart(text)]
        if request.before_image is not None:
            parts.append(ImagePart(request.before_image, label="Before the subtask:"))
        if request.after_image is not None:
            parts.append(ImagePart(request.after_image, label="After the subtask:"))
        parts += motion_parts(request.motion)
        reply = self.model.complete(
            ModelRequest(
                system=load_prompt("judge", self.prompt_version).render(),
                user=tuple(parts),
                output_schema=JudgeReply,
                purpose="judge",
            )
        )
        value = reply.value
        verdict = Verdict(
            success=value.success,
            feedback=value.feedback.strip() or None,
            reasoning=value.reasoning,
        )
        notify(self.on_call, call_from_reply("judge", reply, verdict.summary))
        return verdict
