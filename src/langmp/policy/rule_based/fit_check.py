"""Does a fitted DMP, rolled out, follow the path it was fitted to where it matters?

A DMP with bounded weights cannot follow every path: on a long carry its spring pulls toward the
goal before the path has risen, and the fit's least-squares error hides where it misses. So the
planner rolls the fitted DMP out and measures, in space (a DMP may pass a point a little late):

- the waypoints that matter (``PathPlan.marks``: the approach above the object at cruise
  height, the grasp or release pose) and the final pose: the rollout must pass within
  ``WAYPOINT_TOLERANCE_M``;
- every obstacle on the way: over its footprint the rollout must stay as high as the path
  does (at most ``CLEARANCE_M`` above the top is asked for), less ``WAYPOINT_TOLERANCE_M``;
- the envelope's floor: the rollout must never go below it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np

from langmp.arrays import FloatArray
from langmp.policy.rule_based.paths import Obstacle, PathPlan

WAYPOINT_TOLERANCE_M: Final = 0.01
"""How far the rolled-out DMP may pass from the final pose, and sink below the path's
clearance over an obstacle."""
WORK_TOLERANCE_M: Final = 0.015
"""How far it may pass from a grasp or release pose (the judge's feedback corrects the rest)."""
APPROACH_TOLERANCE_M: Final = 0.025
"""How far it may pass from the approach at cruise height (the clearance is checked itself)."""


@dataclass(frozen=True)
class FitCheck:
    """The worst miss of a rollout: at a waypoint, over an obstacle, and below the floor (m).

    ``waypoint_excess_m`` is how far beyond its tolerance the worst waypoint was passed,
    ``clearance_deficit_m`` and ``floor_deficit_m`` how far below (0 or less: within them).
    """

    waypoint_excess_m: float
    waypoint_miss_m: float
    waypoint: str
    clearance_deficit_m: float
    obstacle: str
    floor_deficit_m: float

    @property
    def ok(self) -> bool:
        return (
            self.waypoint_excess_m <= 0.0
            and self.clearance_deficit_m <= 0.0
            and self.floor_deficit_m <= 0.0
        )

    @property
    def badness_m(self) -> float:
        """One number to compare candidate fits: the largest excess over a tolerance."""
        return max(
            self.waypoint_excess_m,
            self.clearance_deficit_m,
            self.floor_deficit_m,
            0.0,
        )

    def describe(self) -> str:
        parts = []
        if self.waypoint_excess_m > 0:
            parts.append(
                f"passes {self.waypoint_miss_m * 1000:.0f} mm from {self.waypoint}, "
                f"{self.waypoint_excess_m * 1000:.0f} mm beyond its tolerance"
            )
        if self.clearance_deficit_m > 0:
            parts.append(
                f"sinks {self.clearance_deficit_m * 1000:.0f} mm below the clearance over "
                f"{self.obstacle}"
            )
        if self.floor_deficit_m > 0:
            parts.append(f"goes {self.floor_deficit_m * 1000:.0f} mm below the envelope's floor")
        return "; ".join(parts) or "follows its path"


def checked_waypoints(path: PathPlan) -> list[tuple[str, FloatArray, float]]:
    """(what, pose, tolerance m) of the path's marked waypoints and its final pose."""
    named = [(name, path.poses[index], tol) for index, name, tol in path.marks]
    return [*named, ("the final pose", path.poses[-1], WAYPOINT_TOLERANCE_M)]


def check_fit(
    rolled_xyz: FloatArray,
    path: PathPlan,
    path_xyz: FloatArray,
    obstacles: Sequence[Obstacle],
    *,
    hang_m: float,
    held_radius_m: float,
    clearance_m: float,
    floor_m: float,
) -> FitCheck:
    """Measure ``rolled_xyz`` (N, 3) against ``path`` (sampled densely as ``path_xyz``).

    ``hang_m`` is how far a held object hangs below the TCP, ``held_radius_m`` its footprint
    radius; ``clearance_m`` the most clearance over an obstacle top asked of the rollout.
    """
    excess, worst, where = -np.inf, 0.0, "no waypoint"
    for name, pose, tolerance in checked_waypoints(path):
        miss = float(np.min(np.linalg.norm(rolled_xyz - pose[:3], axis=1)))
        if miss - tolerance > excess:
            excess, worst = miss - tolerance, miss
            where = f"{name} ({pose[0]:.3f}, {pose[1]:.3f}, {pose[2]:.3f}) m"
    deficit, blocker = -np.inf, "nothing"
    for obstacle in obstacles:
        reach = obstacle.radius_m + held_radius_m
        over_roll = np.linalg.norm(rolled_xyz[:, :2] - obstacle.center_xy, axis=1) <= reach
        if not np.any(over_roll):
            continue
        over_path = np.linalg.norm(path_xyz[:, :2] - obstacle.center_xy, axis=1) <= reach
        path_low = float(path_xyz[over_path, 2].min()) if np.any(over_path) else np.inf
        wanted = min(path_low, obstacle.top_m + hang_m + clearance_m) - WAYPOINT_TOLERANCE_M
        short = wanted - float(rolled_xyz[over_roll, 2].min())
        if short > deficit:
            deficit, blocker = short, obstacle.name or "an obstacle"
    floor = floor_m - float(rolled_xyz[:, 2].min())
    return FitCheck(float(excess), worst, where, float(max(deficit, -1.0)), blocker, floor)
