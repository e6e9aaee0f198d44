"""The grasping rows' checkers pass the expert's motion, which grasps the right part (the
bowl's rim, the hook's crown) and turns the held object to its fixture (the slice along the
toaster's slot, the hook across the rail's bar), and fail the plausible wrong ones."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest
from experts import CLOSED, OPEN, across_yaw, episode, go, pick, subtask, xy, yaw

from langmp.angles import half_turn_near
from langmp.checkers.base import CheckResult, ProblemKind
from langmp.sim import SimRobot
from langmp.sim.objects import BOWL_SEGMENTS, SHIRT_HOOK_RADIUS_M, get_kind, shirt_stem_x_m
from langmp.sim.scene_spec import SceneSpec

pytestmark = pytest.mark.slow  # minutes of simulation each: `make test-slow`

SEED = 0
BREAD_GRASP_Z_M = 0.06
ABOVE_SLOT_Z_M = 0.245
"""The held slice's bottom 2.5 cm above the toaster's 16 cm top."""
CROWN_GRASP_Z_M = 0.072
"""The fingertips 3 mm under the top of the hook's knob, above the bar inside the hook."""
ON_BAR_Z_M = 0.375
"""The hook's center 6 mm above the bar's: the hook rests on it."""


def _kinds(result: CheckResult) -> set[ProblemKind]:
    return {p.kind for p in result.problems}


def _along(robot: SimRobot, name: str, turn_rad: float = 0.0) -> float:
    """Gripper yaw holding the object's x along ``name``'s x (plus ``turn_rad``), wrist in range."""
    x, y = xy(robot, name)
    return half_turn_near(yaw(robot, name) + turn_rad, float(np.arctan2(y, x)))


def _bread_to(robot: SimRobot, at_xy: np.ndarray, yaw_rad: float, z_m: float) -> None:
    pick(robot, xy(robot, "bread"), BREAD_GRASP_Z_M, across_yaw(robot, "bread"), 0.3)
    subtask(robot, "PLACE")
    go(robot, *at_xy, 0.3, yaw_rad, CLOSED, 1.5)
    go(robot, *at_xy, z_m, yaw_rad, CLOSED, 0.8)
    go(robot, *at_xy, z_m, yaw_rad, OPEN, 0.4)
    go(robot, *at_xy, 0.32, yaw_rad, OPEN, 0.6)


def test_the_bread_turned_along_the_slot_goes_in_across_it_or_beside_it_does_not() -> None:
    def along(robot: SimRobot, scene: SceneSpec) -> None:
        _bread_to(robot, xy(robot, "toaster"), _along(robot, "toaster"), ABOVE_SLOT_Z_M)

    result = episode("insert-bread-into-toaster", SEED, along)
    assert result.success, result.details
    assert result.metrics["depth_m"] > 0.1

    def across(robot: SimRobot, scene: SceneSpec) -> None:
        turned = _along(robot, "toaster", np.pi / 2)
        _bread_to(robot, xy(robot, "toaster"), turned, ABOVE_SLOT_Z_M)

    result = episode("insert-bread-into-toaster", SEED, across)
    assert not result.success and ProblemKind.NOT_RESTING in _kinds(result), result.details

    def beside(robot: SimRobot, scene: SceneSpec) -> None:
        t_yaw = yaw(robot, "toaster")
        side = xy(robot, "toaster") + 0.14 * np.array([-np.sin(t_yaw), np.cos(t_yaw)])
        if np.linalg.norm(side - xy(robot, "apple")) < 0.1:
            side = 2 * xy(robot, "toaster") - side
        _bread_to(robot, side, _along(robot, "toaster"), BREAD_GRASP_Z_M + 0.01)

    result = episode("insert-bread-into-toaster", SEED, beside)
    assert not result.success and _kinds(result) == {ProblemKind.OFF_TARGET}, result.details


def _rim_grasp(robot: SimRobot) -> tuple[np.ndarray, float]:
    """The TCP over the rim band's segment nearest the robot, fingers closing radially."""
    center = xy(robot, "bowl")
    rim_m = get_kind("bowl").size_m[0] / 2 - 0.003
    phis = yaw(robot, "bowl") + 2 * np.pi * np.arange(BOWL_SEGMENTS) / BOWL_SEGMENTS
    points = center + rim_m * np.column_stack((np.cos(phis), np.sin(phis)))
    k = int(np.argmin(np.linalg.norm(points, axis=1)))
    return points[k], half_turn_near(
        float(phis[k]) + np.pi / 2, float(np.arctan2(*points[k][::-1]))
    )


def test_the_bowl_lifted_by_its_rim_passes_across_its_middle_or_the_can_fails() -> None:
    def by_rim(robot: SimRobot, scene: SceneSpec) -> None:
        at, yaw_rad = _rim_grasp(robot)
        pick(robot, at, 0.05, yaw_rad, 0.2)

    result = episode("pick-up-bowl", SEED, by_rim)
    assert result.success, result.details

    def across_middle(robot: SimRobot, scene: SceneSpec) -> None:
        pick(robot, xy(robot, "bowl"), 0.03, across_yaw(robot, "bowl"), 0.2)

    result = episode("pick-up-bowl", SEED, across_middle)
    assert not result.success and ProblemKind.NOT_LIFTED in _kinds(result), result.details
    assert result.metrics["lift_m"] < 0.02

    def the_can(robot: SimRobot, scene: SceneSpec) -> None:
        pick(robot, xy(robot, "can"), 0.06, across_yaw(robot, "can"), 0.2)

    result = episode("pick-up-bowl", SEED, the_can)
    assert {ProblemKind.NOT_LIFTED, ProblemKind.WRONG_OBJECT_LIFTED} <= _kinds(result)


def _shirt_to(robot: SimRobot, at_xy: np.ndarray, z_m: float, release: bool = True) -> None:
    """Pinch the hook's crown, carry the hook over ``at_xy`` turned across the rail's bar (the
    shirt's x along the rail's x), lower to ``z_m``, and let go unless told otherwise."""
    s_yaw = yaw(robot, "shirt")
    hook_m = shirt_stem_x_m(get_kind("shirt").size_m) + SHIRT_HOOK_RADIUS_M
    crown = xy(robot, "shirt") + hook_m * np.array([np.cos(s_yaw), np.sin(s_yaw)])
    pick(
        robot, crown, CROWN_GRASP_Z_M, half_turn_near(s_yaw, float(np.arctan2(*crown[::-1]))), 0.45
    )
    subtask(robot, "PLACE")
    across_bar = _along(robot, "hanger")
    go(robot, *at_xy, 0.45, across_bar, CLOSED, 1.5)
    go(robot, *at_xy, z_m, across_bar, CLOSED, 0.5 + 3 * (0.45 - z_m))
    if release:
        go(robot, *at_xy, z_m, across_bar, OPEN, 0.4)
        go(robot, *at_xy, 0.45, across_bar, OPEN, 0.3 + 2 * (0.45 - z_m))


def test_the_shirt_hooked_on_the_bar_hangs_on_the_table_or_still_held_it_does_not() -> None:
    result = episode("hang-shirt", SEED, lambda r, s: _shirt_to(r, xy(r, "hanger"), ON_BAR_Z_M))
    assert result.success, result.details

    def on_the_table(robot: SimRobot, scene: SceneSpec) -> None:
        h_yaw = yaw(robot, "hanger")
        beside = xy(robot, "hanger") - 0.2 * np.array([np.cos(h_yaw), np.sin(h_yaw)])
        if np.linalg.norm(beside) > np.linalg.norm(xy(robot, "hanger")):
            beside = 2 * xy(robot, "hanger") - beside
        _shirt_to(robot, beside, CROWN_GRASP_Z_M + 0.005)

    result = episode("hang-shirt", SEED, on_the_table)
    assert not result.success and _kinds(result) == {ProblemKind.OFF_TARGET}, result.details

    def still_held(robot: SimRobot, scene: SceneSpec) -> None:
        _shirt_to(robot, xy(robot, "hanger"), ON_BAR_Z_M, release=False)

    result = episode("hang-shirt", SEED, still_held)
    assert not result.success and ProblemKind.NOT_RESTING in _kinds(result), result.details
