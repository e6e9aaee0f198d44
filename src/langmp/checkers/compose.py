"""One task's check from its parts: every constituent condition holds, and nothing was disturbed
(or, with ``AnyOf``, one of several conditions holds).

A Table I task is several conditions (the banana rests on the plate; the bottle stayed standing
and untouched); ``AllOf`` runs them side by side and fails with every reason that applies.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from langmp.checkers.base import CheckResult, TaskChecker

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot


@dataclass(frozen=True)
class _Parts:
    """What a checker made of parts forwards to each of them: the robot, and the restore."""

    parts: tuple[TaskChecker, ...]
    label: str

    @property
    def name(self) -> str:
        return self.label

    def attach(self, robot: GroundTruthRobot) -> None:
        for part in self.parts:
            part.attach(robot)

    def restart(self) -> None:
        """Forward the scene restore (Algorithm 1's reset) to every part that watches the run."""
        for part in self.parts:
            restart = getattr(part, "restart", None)
            if restart is not None:
                restart()


@dataclass(frozen=True)
class AllOf(_Parts):
    """Succeeds when every part does; details and problems are those of the failing parts."""

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        results = [part.check(robot) for part in self.parts]
        metrics = {k: v for r in results for k, v in r.metrics.items()}
        failed = [r for r in results if not r.success]
        if failed:
            return CheckResult(
                False,
                "; ".join(r.details for r in failed),
                metrics,
                tuple(p for r in failed for p in r.problems),
            )
        return CheckResult(True, "; ".join(r.details for r in results), metrics)


@dataclass(frozen=True)
class AnyOf(_Parts):
    """Succeeds when one part does ("a block in the drawer": whichever block); when none does,
    the details and problems are those of the part with the fewest problems (the first such)."""

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        results = [part.check(robot) for part in self.parts]
        metrics = {
            f"{p.name}: {k}": v
            for p, r in zip(self.parts, results, strict=True)
            for k, v in r.metrics.items()
        }
        passed = [r for r in results if r.success]
        if passed:
            return CheckResult(True, passed[0].details, metrics)
        return CheckResult(
            False, f"no part holds: {results[0].details}", metrics, results[0].problems
        )
