"""Wiping check: the tool slid over the surface, in contact, over a long enough path.

It watches the tool's true pose during the run (checker-only ground truth) and accumulates
the path length the tool's bottom travels while within ``contact_tol_m`` of the surface top
and inside the surface's footprint. Every sample is timestamped with the simulated time, so
after ``SimRobot.restore`` rewinds the scene ``restart`` drops only the wiping done in the
rewound future and keeps the credit earned before the restored snapshot (as
``TouchWatch.forget_after_now`` does for touches).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Final

import numpy as np
from numpy.typing import NDArray

from langmp.checkers.base import CheckProblem, CheckResult, ProblemKind

TABLE: Final = "table"
"""The surface name that means the table top itself (top at 0, anywhere on it)."""

if TYPE_CHECKING:
    from langmp.ground_truth import GroundTruthRobot


@dataclass(frozen=True)
class WipeSample:
    """The tool's bottom center (x, y) in contact at ``time_s``; ``step_m`` is the path since the
    previous sample if that one was in contact too (0 when contact just began)."""

    time_s: float
    point_m: NDArray[np.float64]
    step_m: float


@dataclass
class WipeChecker:
    """``surface`` is a scene object, or ``TABLE`` for the table top (``surface_top_m`` 0 and
    any ``surface_radius_m``)."""

    tool: str
    surface: str
    surface_top_m: float
    surface_radius_m: float
    min_path_m: float = 0.12
    contact_tol_m: float = 0.012
    sample_s: float = 0.02
    _samples: list[WipeSample] = field(default_factory=list, repr=False)
    _last: NDArray[np.float64] | None = field(default=None, repr=False)
    _robot: GroundTruthRobot | None = field(default=None, repr=False)

    @property
    def name(self) -> str:
        return f"wipe the {self.surface} with the {self.tool}"

    @property
    def path_m(self) -> float:
        """Path the tool has slid over the surface in contact so far, m."""
        return float(sum(s.step_m for s in self._samples))

    def attach(self, robot: GroundTruthRobot) -> None:
        self._robot = robot
        self._last = None
        self._samples = []
        robot.add_tick_listener(self._sample, self.sample_s)

    def _sample(self, robot: GroundTruthRobot) -> None:
        poses = robot.ground_truth_object_poses()
        tool = poses[self.tool]
        bottom = float(tool.position_m[2]) - robot.description.table_height_m
        offset = (
            0.0
            if self.surface == TABLE
            else float(np.linalg.norm(tool.position_m[:2] - poses[self.surface].position_m[:2]))
        )
        touching = (
            bottom <= self.surface_top_m + self.contact_tol_m and offset <= self.surface_radius_m
        )
        if touching:
            point = tool.position_m[:2].copy()
            step = 0.0 if self._last is None else float(np.linalg.norm(point - self._last))
            self._samples.append(WipeSample(robot.ground_truth_time_s(), point, step))
            self._last = point
        else:
            self._last = None

    def restart(self) -> None:
        """The scene was restored to an earlier snapshot: forget the wiping it undid.

        Samples after the restored simulated time go; the next contact starts a new stroke (a
        snapshot is taken with the arm at rest, so at most one sample interval is not credited).
        """
        self._last = None
        if self._robot is None:
            self._samples = []
            return
        now = self._robot.ground_truth_time_s()
        self._samples = [s for s in self._samples if s.time_s <= now]

    def check(self, robot: GroundTruthRobot) -> CheckResult:
        path = self.path_m
        spread = 0.0
        if len(self._samples) >= 2:
            points = np.asarray([s.point_m for s in self._samples])
            spread = float(np.max(np.linalg.norm(points - points.mean(axis=0), axis=1)))
        metrics = {"wiped_path_m": path, "wiped_spread_m": spread}
        if path < self.min_path_m:
            return CheckResult(
                False,
                f"the {self.tool} slid {path:.3f} m over the {self.surface} "
                f"(needs {self.min_path_m} m)",
                metrics,
                (
                    CheckProblem(
                        ProblemKind.TOO_LITTLE_WIPING, self.tool, self.surface, amount_m=path
                    ),
                ),
            )
        return CheckResult(
            True, f"the {self.tool} wiped {path:.3f} m over the {self.surface}", metrics
        )
