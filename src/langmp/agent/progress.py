"""What a loop tells the person watching, line by line: each line says what kind of news it is,
so a console can colour it without reading the words."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum


class ProgressKind(StrEnum):
    STEP = "step"
    """A step starts: a subtask, the whole-task sequence."""
    FEEDBACK = "feedback"
    """Feedback on an attempt, or a safety refusal."""
    ERROR = "error"
    """The run stopped on an error."""
    INFO = "info"


@dataclass(frozen=True)
class ProgressLine:
    kind: ProgressKind
    text: str

    def __str__(self) -> str:
        return self.text


Progress = Callable[[ProgressLine], None]
