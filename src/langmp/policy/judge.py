"""The subtask judge: after each subtask, feedback r for a retry, or none to accept it.

``JudgeRequest`` carries what a judge may see: the task, the subtask, the scene before and after
(images and descriptions), a line about the execution, and the motion itself (key frames and
the end effector's path as a trace, ``motion_evidence.py``). ``Verdict`` is its answer; a verdict
with feedback makes Algorithm 1 undo the subtask and try again with r in both prompts.
``JudgeVerdict`` names what the run record says of an attempt's judgment.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from langmp.policy.motion_evidence import MotionEvidence
from langmp.policy.subtask import Subtask


@dataclass(frozen=True)
class JudgeRequest:
    """The evidence about one subtask (or, decomposer-free, one whole attempt at the task).

    ``subtask`` is the text a judge shows (the subtask's template form, or the whole task);
    ``parsed_subtask`` the subtask as the loop holds it, None for a whole attempt at the task.
    """

    task: str
    subtask: str
    before_description: str
    after_description: str
    before_image: NDArray[np.uint8] | None = field(default=None, repr=False)
    after_image: NDArray[np.uint8] | None = field(default=None, repr=False)
    execution: str = ""
    motion: MotionEvidence = field(default_factory=MotionEvidence)
    parsed_subtask: Subtask | None = None


class JudgeVerdict(StrEnum):
    """An attempt's verdict as ``AttemptRecord.verdict`` (``summary.json``) writes it."""

    ACCEPTED = "accepted"
    """The judge accepted it."""
    REFINE = "refine"
    """The judge gave feedback r for a refinement."""
    NOT_JUDGED = "not judged"
    """A judge-free run (J/F): nothing judged it."""
    NONE = ""
    """No verdict: the attempt was refused or stopped as unsafe, or the run ended first."""


@dataclass(frozen=True)
class Verdict:
    """``feedback`` None accepts the subtask; text asks for a refinement."""

    success: bool
    feedback: str | None = None
    reasoning: str = ""

    @property
    def refinement(self) -> str | None:
        """The r of Algorithm 1: feedback when the subtask failed, else None."""
        if self.success:
            return None
        return self.feedback or "The subtask was not achieved; try a different motion."

    @property
    def summary(self) -> str:
        """The judge's one-line ``PolicyCall`` summary: accepted, or the feedback."""
        return JudgeVerdict.ACCEPTED.value if self.success else f"feedback: {self.refinement}"


class Judge(Protocol):
    @property
    def name(self) -> str: ...

    def judge(self, request: JudgeRequest) -> Verdict: ...
