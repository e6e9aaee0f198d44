"""All violations of one trajectory: the summary a record keeps and the advice a generator gets."""

from __future__ import annotations

from dataclasses import dataclass

from langmp.errors import SafetyViolationError
from langmp.safety.advice import safety_advice
from langmp.safety.limits import Limit, Violation


@dataclass(frozen=True)
class SafetyReport:
    """All violations of one trajectory, worst per limit first in ``summary``; ``span_s`` is the
    trajectory's (first, last) time, so ``feedback`` can say how far into the motion."""

    violations: tuple[Violation, ...]
    span_s: tuple[float, float] = (0.0, 0.0)

    @property
    def ok(self) -> bool:
        return not self.violations

    def worst(self) -> dict[Limit, Violation]:
        out: dict[Limit, Violation] = {}
        for v in self.violations:
            if v.limit not in out or v.excess > out[v.limit].excess:
                out[v.limit] = v
        return out

    def summary(self) -> str:
        if self.ok:
            return "trajectory inside the safety envelope"
        worst = self.worst()
        lines = [
            f"{len(self.violations)} samples violate the safety envelope; worst per limit:",
            *(f"- {v.describe()}" for v in worst.values()),
        ]
        return "\n".join(lines)

    def feedback(self) -> str:
        """What a generator can change to pass, per violated limit, in plain words
        (``advice``)."""
        if self.ok:
            return "The motion is inside the safety envelope."
        return safety_advice(self.worst().values(), self.span_s)


class EnvelopeViolationError(SafetyViolationError):
    """A trajectory was refused; ``report`` says where and by how much."""

    def __init__(self, report: SafetyReport) -> None:
        super().__init__(report.summary())
        self.report = report
