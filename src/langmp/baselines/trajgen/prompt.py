"""TrajGen's prompts and replies: the main planning prompt, one program per turn with the
earlier programs' outputs and tracebacks, and the success-detection question.

The templates are files (``langmp/policy/prompts/trajgen_*.v1.md``), each saying which prompt
of the original it adapts; the numbers in them come from the robot's own description.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, Field

from langmp.baselines.trajgen.api import WAYPOINT_PERIOD_S
from langmp.models import ImagePart, ModelRequest, TextPart
from langmp.policy.templates import DEFAULT_VERSION, load_prompt
from langmp.robot import EndEffectorState, RobotDescription

MAX_CODE_CHARS: Final = 20_000
MAX_FEEDBACK_CHARS: Final = 3000
"""Printed output and tracebacks are cut to their last this many characters in the prompt."""
_COMMENT = re.compile(r"\A<!--.*?-->\s*", re.DOTALL)


class ProgramReply(BaseModel):
    """What the model answers each turn: its step-by-step plan, then the whole program."""

    reasoning: str = Field(description="the motion's shape and the step-by-step plan, first")
    code: str = Field(
        min_length=1,
        max_length=MAX_CODE_CHARS,
        description="the Python program, plain code without ``` fences",
    )


class SuccessReply(BaseModel):
    """The success-detection step's verdict."""

    reasoning: str = Field(description="how the objects should have moved, and how they did")
    completed: bool


@dataclass(frozen=True)
class ProgramTurn:
    """One earlier program of this attempt and what came back: ``feedback`` is the rendered
    print-output or error-correction text."""

    code: str
    feedback: str


def _render(name: str, version: str = DEFAULT_VERSION, **values: object) -> str:
    """A template filled in, without its leading provenance comment (that is for readers)."""
    return _COMMENT.sub("", load_prompt(name, version).render(**values))


def _tail(text: str, limit: int = MAX_FEEDBACK_CHARS) -> str:
    text = text.strip()
    return text if len(text) <= limit else "[...]\n" + text[-limit:]


def main_prompt(description: RobotDescription) -> str:
    """The system prompt: the API, this robot's frame, workspace and speed, and the plan."""
    envelope = description.envelope
    return _render(
        "trajgen_main",
        table_z_m=f"{description.table_height_m:.3f}",
        max_opening_m=f"{description.tool.max_opening_m:.3f}",
        finger_below_tcp_m=f"{description.tool.finger_below_tcp_m:.3f}",
        x_min_m=f"{envelope.x_range_m[0]:.2f}",
        x_max_m=f"{envelope.x_range_m[1]:.2f}",
        y_min_m=f"{envelope.y_range_m[0]:.2f}",
        y_max_m=f"{envelope.y_range_m[1]:.2f}",
        z_min_m=f"{envelope.floor_m:.3f}",
        z_max_m=f"{envelope.z_max_m:.2f}",
        waypoint_period_s=f"{WAYPOINT_PERIOD_S:g}",
        max_speed_m_s=f"{envelope.max_speed_m_s:g}",
    )


def output_feedback(index: int, output: str) -> str:
    return _render("trajgen_output", index=index, output=_tail(output) or "(nothing printed)")


def error_feedback(index: int, error: str, output: str) -> str:
    return _render(
        "trajgen_error",
        index=index,
        error=_tail(error),
        output=_tail(output) or "(nothing printed)",
    )


def history_text(turns: Sequence[ProgramTurn], earlier_attempts: Sequence[str]) -> str:
    """Earlier failed attempts (the original's task-failure summary), then this attempt's
    programs with what each printed or raised."""
    parts = [
        f"Attempt {k + 1} at this command did not complete it: {summary}"
        for k, summary in enumerate(earlier_attempts)
    ]
    if earlier_attempts:
        parts.append("The scene was reset; plan again, differently.")
    for k, turn in enumerate(turns):
        parts.append(f"Program {k + 1}:\n```python\n{turn.code.strip()}\n```\n{turn.feedback}")
    if not turns:
        parts.append("Write the first program.")
    else:
        parts.append("Write the next program, starting from where the robot is now.")
    return "\n\n".join(parts)


def program_request(
    task: str,
    description: RobotDescription,
    end_effector: EndEffectorState,
    scene: str,
    image: NDArray[np.uint8] | None,
    history: str,
) -> ModelRequest[ProgramReply]:
    pose = end_effector.pose
    text = _render(
        "trajgen_user",
        task=task,
        ee_x_m=f"{pose[0]:.3f}",
        ee_y_m=f"{pose[1]:.3f}",
        ee_z_m=f"{pose[2]:.3f}",
        ee_yaw_rad=f"{pose[3]:.3f}",
        gripper="closed" if end_effector.gripper_command >= 0.5 else "open",
        scene=scene,
        history=history,
    )
    user: tuple[ImagePart | TextPart, ...] = (TextPart(text),)
    if image is not None:
        user = (ImagePart(image, "front camera"), *user)
    return ModelRequest(
        system=main_prompt(description),
        user=user,
        output_schema=ProgramReply,
        purpose="trajgen program",
        max_output_tokens=8192,
    )


def success_request(
    task: str, before: str, after: str, execution: str
) -> ModelRequest[SuccessReply]:
    return ModelRequest(
        system=_render("trajgen_success"),
        user=(
            _render(
                "trajgen_success_user",
                task=task,
                before=before,
                after=after,
                execution=execution or "nothing",
            ),
        ),
        output_schema=SuccessReply,
        purpose="trajgen success detection",
    )
