"""Wiping check: the tool slid over the surface, in contact, over a long enough path.

It watches the tool's true pose during the run (checker-only ground truth) and accumulates
the path length the tool's bottom travels while within ``contact_tol_m`` of the surface top
and inside the surface's footprint.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from langmp.tasks.base import CheckResult

if TYPE_CHECKING:
    from langmp.sim import SimRobot


@dataclass
class WipeChecker:
    tool: str
    surface: str
    surface_top_m: float
    surface_radius_m: float
    min_path_m: float = 0.12
    contact_tol_m: float = 0.012
    sample_s: float = 0.02
    _points: list[NDArray[np.float64]] = field(default_factory=list, repr=False)
    _path_m: float = 0.0
    _last: NDArray[np.float64] | None = field(default=None, repr=False)

    @property
    def name(self) -> str:
        return f"wipe the {self.surface} with the {self.tool}"

    def attach(self, robot: SimRobot) -> None:
        self._path_m = 0.0
        self._last = None
        self._points = []
        robot.add_frame_listener(self._sample, self.sample_s)

    def _sample(self, robot: SimRobot) -> None:
        poses = robot.ground_truth_object_poses()
        tool, surface = poses[self.tool], poses[self.surface]
        bottom = float(tool.position_m[2])
        offset = float(np.linalg.norm(tool.position_m[:2] - surface.position_m[:2]))
        touching = (
            bottom <= self.surface_top_m + self.contact_tol_m and offset <= self.surface_radius_m
        )
        if touching:
            point = tool.position_m[:2].copy()
            if self._last is not None:
                self._path_m += float(np.linalg.norm(point - self._last))
            self._last = point
            self._points.append(point)
        else:
            self._last = None

    def restart(self) -> None:
        """Forget what was seen (after the scene was restored to an earlier snapshot)."""
        self._path_m, self._last, self._points = 0.0, None, []

    def check(self, robot: SimRobot) -> CheckResult:
        path = self._path_m
        spread = 0.0
        if len(self._points) >= 2:
            points = np.asarray(self._points)
            spread = float(np.max(np.linalg.norm(points - points.mean(axis=0), axis=1)))
        metrics = {"wiped_path_m": path, "wiped_spread_m": spread}
        if path < self.min_path_m:
            return CheckResult(
                False,
                f"the {self.tool} slid {path:.3f} m over the {self.surface} "
                f"(needs {self.min_path_m} m)",
                metrics,
            )
        return CheckResult(
            True, f"the {self.tool} wiped {path:.3f} m over the {self.surface}", metrics
        )
