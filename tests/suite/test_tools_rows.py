"""The tool rows' checkers pass the expert's wiping, stirring and drawing, and fail what looks
close: wiping beside the plate or too little, wiping with the bare gripper, a square for a star,
a star in the air, a line for a circle."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import itertools

import numpy as np
import pytest
from experts import CLOSED, TRAVEL_Z_M, across_yaw, episode, go, pick, subtask, xy
from numpy.typing import NDArray

from langmp.checkers.base import CheckResult, ProblemKind
from langmp.checkers.shapes import star_template
from langmp.ground_truth import quat_to_matrix
from langmp.sim import SimRobot
from langmp.sim.objects import STIR_SPOON_FLOOR_M, stir_spoon_axis, stir_spoon_bowl_m
from langmp.sim.scene_spec import SceneSpec

pytestmark = pytest.mark.slow  # minutes of simulation each: `make test-slow`

SPONGE_GRASP_Z_M = 0.022
"""The TCP 22 mm up a 3 cm sponge: the fingertips stay 13 mm above its bottom, clear of the
surface it is pressed on."""
PRESS_M = 0.004
MARKER_GRASP_Z_M = 0.082
"""The marker (13 cm) pinched by its grip section with its top just under the palm (4.5 cm above
the TCP): a lower pinch would press it down into the table as the fingers descend."""
MARKER_PRESS_M = 0.0015
"""The tip held 1.5 mm into the table: touching all along the strokes, with little drag."""


def _kinds(result: CheckResult) -> set[ProblemKind]:
    return {p.kind for p in result.problems}


def _trace(
    robot: SimRobot,
    points: NDArray[np.float64],
    z_m: float,
    yaw: float,
    grip: float,
    speed_m_s: float = 0.06,
) -> None:
    """Lower onto the first point, follow ``points`` at ``z_m``, lift."""
    x0, y0 = (float(v) for v in points[0])
    go(robot, x0, y0, z_m + 0.03, yaw, grip, 1.5)
    go(robot, x0, y0, z_m, yaw, grip, 0.8)
    for a, b in itertools.pairwise(points):
        step = float(np.linalg.norm(b - a))
        go(robot, float(b[0]), float(b[1]), z_m, yaw, grip, max(step / speed_m_s, 0.05))
    last = points[-1]
    go(robot, float(last[0]), float(last[1]), z_m + 0.05, yaw, grip, 0.8)


def _circle(
    center: NDArray[np.float64], radius_m: float, turns: float = 1.0, n: int = 16
) -> NDArray[np.float64]:
    a = np.linspace(0.0, 2 * np.pi * turns, int(n * turns) + 1)
    return np.asarray(center)[None, :] + radius_m * np.column_stack((np.cos(a), np.sin(a)))


def _free_spot(robot: SimRobot, scene: SceneSpec, radius_m: float) -> NDArray[np.float64]:
    """A place on the table at least ``radius_m`` + 6 cm from every object."""
    centers = [xy(robot, o.name) for o in scene.objects]
    for x in np.linspace(0.38, 0.62, 9):
        for y in np.linspace(-0.22, 0.22, 12):
            p = np.array([x, y])
            if all(np.linalg.norm(p - c) >= radius_m + 0.06 for c in centers):
                return p
    raise AssertionError("no free spot on the table")


# -- wipe the plate -------------------------------------------------------------------------------


def _wipe_with_sponge(surface_top_m: float, at: str | None, turns: float, beside_m: float = 0.0):
    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        yaw = across_yaw(robot, "sponge")
        pick(robot, xy(robot, "sponge"), SPONGE_GRASP_Z_M, yaw)
        subtask(robot, "WIPE")
        center = xy(robot, at) if at is not None else _free_spot(robot, scene, 0.06)
        center = center + np.array([0.0, beside_m])
        z = surface_top_m + SPONGE_GRASP_Z_M - PRESS_M
        go(robot, float(center[0]), float(center[1]), TRAVEL_Z_M, yaw, CLOSED, 2.0)
        _trace(robot, _circle(center, 0.04, turns), z, yaw, CLOSED, speed_m_s=0.05)

    return motion


def test_wipe_plate_passes_circles_on_the_plate_and_fails_beside_it_or_too_short() -> None:
    result = episode("wipe-plate", 0, _wipe_with_sponge(0.015, "plate", 1.5))
    assert result.success, result.details
    result = episode("wipe-plate", 0, _wipe_with_sponge(0.0, "plate", 1.5, beside_m=0.2))
    assert not result.success and ProblemKind.TOO_LITTLE_WIPING in _kinds(result), result.details
    result = episode("wipe-plate", 0, _wipe_with_sponge(0.015, "plate", 0.3))
    assert not result.success and ProblemKind.TOO_LITTLE_WIPING in _kinds(result), result.details
    assert 0.0 < result.metrics["wiped_path_m"] < 0.12


# -- wipe the table with the sponge ---------------------------------------------------------------


def test_wipe_table_passes_with_the_sponge_and_fails_with_the_bare_gripper() -> None:
    result = episode("wipe-table-sponge", 0, _wipe_with_sponge(0.0, None, 1.5))
    assert result.success, result.details

    def bare(robot: SimRobot, scene: SceneSpec) -> None:
        subtask(robot, "WIPE")
        _trace(robot, _circle(_free_spot(robot, scene, 0.06), 0.04, 1.5), 0.012, 0.0, CLOSED)

    result = episode("wipe-table-sponge", 0, bare)
    assert not result.success and ProblemKind.TOO_LITTLE_WIPING in _kinds(result), result.details
    assert result.metrics["wiped_path_m"] < 0.01


# -- draw a five-pointed star ---------------------------------------------------------------------


def _with_marker(outline, lift_m: float = 0.0):
    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        yaw = across_yaw(robot, "marker")
        pick(robot, xy(robot, "marker"), MARKER_GRASP_Z_M, yaw, lift_to_m=0.2)
        subtask(robot, "DRAW")
        center = _free_spot(robot, scene, 0.05)
        go(robot, float(center[0]), float(center[1]), 0.2, yaw, CLOSED, 2.0)
        tip_below_tcp_m = 0.2 - float(robot.ground_truth_object_poses()["marker"].position_m[2])
        z = tip_below_tcp_m - MARKER_PRESS_M + lift_m
        _trace(robot, outline(center), z, yaw, CLOSED, 0.04)

    return motion


def _star(center: NDArray[np.float64]) -> NDArray[np.float64]:
    outline = star_template(center, 0.05, 0.0, n=10)
    return np.vstack((outline, outline[:1]))


def _square(center: NDArray[np.float64]) -> NDArray[np.float64]:
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1], [1, 1]], dtype=float) * 0.04
    return np.asarray(center)[None, :] + corners


def test_draw_star_passes_a_star_drawn_with_the_marker() -> None:
    result = episode("draw-star", 0, _with_marker(_star))
    assert result.success, result.details


def test_draw_star_fails_a_square_or_a_star_in_the_air() -> None:
    result = episode("draw-star", 0, _with_marker(_square))
    assert not result.success and ProblemKind.WRONG_SHAPE in _kinds(result), result.details
    result = episode("draw-star", 0, _with_marker(_star, lift_m=0.03))
    assert not result.success and ProblemKind.WRONG_SHAPE in _kinds(result), result.details


# -- draw a circle with the gripper closed --------------------------------------------------------

PAD_Z_M = 0.01
"""The TCP at the envelope's floor: the closed pads (9 mm below it) are within the world's pad
ink tolerance of the table."""


def _closed_gripper(shape, z_m: float = PAD_Z_M):
    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        subtask(robot, "DRAW")
        go(robot, 0.5, 0.0, TRAVEL_Z_M, 0.0, CLOSED, 1.0)
        _trace(robot, shape(_free_spot(robot, scene, 0.05)), z_m, 0.0, CLOSED, 0.05)

    return motion


def test_draw_circle_passes_a_circle_drawn_with_the_closed_gripper() -> None:
    result = episode("draw-circle-gripper", 0, _closed_gripper(lambda c: _circle(c, 0.04)))
    assert result.success, result.details


def test_draw_circle_fails_a_line_or_a_circle_in_the_air() -> None:
    line = _closed_gripper(lambda c: c[None, :] + np.array([[-0.04, 0.0], [0.04, 0.0]]))
    result = episode("draw-circle-gripper", 0, line)
    assert not result.success and ProblemKind.WRONG_SHAPE in _kinds(result), result.details
    result = episode("draw-circle-gripper", 0, _closed_gripper(lambda c: _circle(c, 0.04), 0.04))
    assert not result.success and ProblemKind.WRONG_SHAPE in _kinds(result), result.details
    assert result.metrics["trace_points"] == 0.0


# -- stir the mug with the spoon ------------------------------------------------------------------

SPOON_GRASP_Z_M = 0.14
"""The leaning spoon's handle pinched 14 cm up, 5 cm above the mug's rim."""
STIR_LIFT_M = 0.04
"""Raised 4 cm before stirring, so the leaning handle clears the rim as the bowl goes round."""
STIR_RADIUS_M = 0.012


def _stir_motion(lift_m: float, turns: float):
    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        poses = robot.ground_truth_object_poses()
        spoon, mug = poses["spoon"], poses["mug"]
        rot = quat_to_matrix(spoon.quat_wxyz)
        axis = rot @ stir_spoon_axis()
        low = spoon.position_m + rot @ np.array([0.0, 0.0, STIR_SPOON_FLOOR_M])
        grasp = low + (SPOON_GRASP_Z_M - low[2]) / axis[2] * axis
        center = (mug.position_m + quat_to_matrix(mug.quat_wxyz) @ np.array([-0.015, 0, 0]))[:2]
        yaw = across_yaw(robot, "spoon")
        pick(robot, grasp[:2], SPOON_GRASP_Z_M, yaw, lift_to_m=SPOON_GRASP_Z_M + lift_m)
        subtask(robot, "STIR")
        held = robot.ground_truth_object_poses()["spoon"]
        bowl = held.position_m + quat_to_matrix(held.quat_wxyz) @ stir_spoon_bowl_m()
        hand = robot.commanded_pose()[:2]
        start = float(np.arctan2(*(bowl[:2] - center)[::-1]))
        angles = start + np.linspace(0.0, 2 * np.pi * turns, int(16 * turns) + 1)
        bowl_path = center[None, :] + STIR_RADIUS_M * np.column_stack(
            (np.cos(angles), np.sin(angles))
        )
        hand_path = bowl_path + (hand - bowl[:2])
        z = SPOON_GRASP_Z_M + lift_m
        for x, y in hand_path:
            go(robot, float(x), float(y), z, yaw, CLOSED, 0.25)

    return motion


def test_stir_passes_a_turn_inside_the_mug_and_fails_above_it_or_half_a_turn() -> None:
    result = episode("stir-mug", 0, _stir_motion(STIR_LIFT_M, 1.5))
    assert result.success, result.details
    result = episode("stir-mug", 0, _stir_motion(0.1, 1.5))
    assert not result.success and ProblemKind.TOO_LITTLE_STIRRING in _kinds(result)
    assert result.metrics["stir_turns"] < 0.5, result.details
    result = episode("stir-mug", 0, _stir_motion(STIR_LIFT_M, 0.5))
    assert not result.success and ProblemKind.TOO_LITTLE_STIRRING in _kinds(result)
    assert 0.2 < result.metrics["stir_turns"] < 0.9, result.details
