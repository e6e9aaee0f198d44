"""The subtask judge: after each subtask, feedback r for a retry, or none to accept it.

``JudgeRequest`` carries what a judge may see: the task, the subtask, the scene before and after
(images and descriptions), a line about the execution, and the motion itself (key frames and
the end effector's path as a trace, ``motion_evidence.py``). ``Verdict`` is its answer; a verdict
with feedback makes Algorithm 1 undo the subtask and try again with r in both prompts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from langmp.policy.motion_evidence import MotionEvidence


@dataclass(frozen=True)
class JudgeRequest:
    """The evidence about one subtask (or, decomposer-free, one whole attempt at the task)."""

    task: str
    subtask: str
    before_description: str
    after_description: str
    before_image: NDArray[np.uint8] | None = field(default=None, repr=False)
    after_image: NDArray[np.uint8] | None = field(default=None, repr=False)
    execution: str = ""
    motion: MotionEvidence = field(default_factory=MotionEvidence)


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


class Judge(Protocol):
    @property
    def name(self) -> str: ...

    def judge(self, request: JudgeRequest) -> Verdict: ...
