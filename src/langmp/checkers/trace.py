"""Drawing check: the ink left on the table (a marker's tip, or the closed gripper's pads) has
the asked shape, at whatever place, size and rotation it was drawn, and is big enough to see.
Stray ink away from the drawing (the dot a marker leaves where it stood) is left out.

The ink is the world's trace record, which a scene restore rewinds with the rest of the state,
so this checker keeps nothing of its own during the run.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind
from langmp.checkers.shapes import ShapeMatch, match_circle, match_star
from langmp.errors import InvalidInputError

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot

SHAPES: dict[str, Callable[[NDArray[np.float64]], ShapeMatch]] = {
    "five-pointed star": match_star,
    "circle": match_circle,
}


STROKE_GAP_M = 0.03
"""Ink farther than this from the rest of the drawing is a stray mark (the dot a standing marker
leaves where it stood), not part of the shape."""


def drawing(trace: NDArray[np.float64], gap_m: float = STROKE_GAP_M) -> NDArray[np.float64]:
    """The largest group of ink points linked by steps under ``gap_m`` (single linkage)."""
    points = np.asarray(trace, dtype=np.float64)
    if len(points) < 2:
        return points
    near = np.linalg.norm(points[:, None, :2] - points[None, :, :2], axis=2) <= gap_m
    label = np.full(len(points), -1)
    for start in range(len(points)):
        if label[start] >= 0:
            continue
        label[start] = start
        frontier = [start]
        while frontier:
            k = frontier.pop()
            fresh = np.flatnonzero(near[k] & (label < 0))
            label[fresh] = start
            frontier.extend(fresh.tolist())
    groups, counts = np.unique(label, return_counts=True)
    return points[label == groups[np.argmax(counts)]]


@runtime_checkable
class TracingRobot(Protocol):
    def ground_truth_traces(self) -> Mapping[str, NDArray[np.float64]]: ...


@dataclass(frozen=True)
class TraceChecker:
    """The trace of ``ink`` (a marker's name, or the gripper's trace key) matches ``shape`` and
    spans at least ``min_radius_m``: a dot or a scribble the size of a fingertip is no drawing."""

    ink: str
    shape: str
    min_radius_m: float = 0.02

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise InvalidInputError(f"unknown shape {self.shape!r}; shapes: {', '.join(SHAPES)}")

    @property
    def name(self) -> str:
        return f"draw a {self.shape} with the {self.ink}"

    def attach(self, robot: GroundTruthRobot) -> None:
        if not isinstance(robot, TracingRobot):
            raise InvalidInputError(f"{type(robot).__name__} records no ink traces to check")

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        if not isinstance(robot, TracingRobot):
            raise InvalidInputError(f"{type(robot).__name__} records no ink traces to check")
        trace = drawing(robot.ground_truth_traces().get(self.ink, np.zeros((0, 3))))
        match = SHAPES[self.shape](trace)
        metrics = {
            "trace_points": float(len(trace)),
            "shape_radius_m": match.radius_m,
            "shape_distance": match.mean_distance,
            "shape_coverage": match.coverage,
        }
        if match.passed and match.radius_m >= self.min_radius_m:
            return CheckResult(
                True, f"the {self.ink} drew a {self.shape} {match.radius_m:.3f} m across", metrics
            )
        if len(trace) == 0:
            why = "left no ink on the table"
        elif not match.passed:
            why = (
                f"drew no {self.shape} (distance {match.mean_distance:.2f}, "
                f"coverage {match.coverage:.2f} of the outline)"
            )
        else:
            why = f"drew a {self.shape} only {match.radius_m:.3f} m in radius"
        return CheckResult(
            False,
            f"the {self.ink} {why}",
            metrics,
            (CheckProblem(ProblemKind.WRONG_SHAPE, self.ink, self.shape),),
        )
