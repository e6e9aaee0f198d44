"""The task checker protocol: attach to a simulated robot before a run, check after it."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot


@dataclass(frozen=True)
class CheckResult:
    """Whether the task succeeded, a sentence saying why, and the numbers behind it."""

    success: bool
    details: str
    metrics: dict[str, float] = field(default_factory=dict)


class TaskChecker(Protocol):
    @property
    def name(self) -> str: ...

    def attach(self, robot: GroundTruthRobot) -> None:
        """Start observing (for checks that need the whole run, such as wiping)."""
        ...

    def check(self, robot: GroundTruthRobot) -> CheckResult: ...
