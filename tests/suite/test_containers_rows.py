"""The container rows' checkers pass the expert's placing into (and out of) the bowl and the
cup, and fail the plausible wrong motions: beside the container, on its rim, the wrong object,
through the obstacle, put back or never let go."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest
from experts import CLOSED, OPEN, TRAVEL_Z_M, across_yaw, episode, go, pick, subtask, xy

from langmp.checkers.base import ProblemKind
from langmp.sim import SimRobot
from langmp.sim.scene_spec import SceneSpec

pytestmark = pytest.mark.slow  # minutes of simulation each: `make test-slow`

APPLE_GRASP_M = 0.035
"""Around the apple's widest part, above its flat base."""
BALL_GRASP_M = 0.02
BOWL_FLOOR_M = 0.01
OVER_BOTTLE_M = 0.32
"""High enough that the carried apple's bottom clears the 20 cm bottle."""
SEED = 1


def _kinds(result) -> set[ProblemKind]:
    return {p.kind for p in result.problems}


def _carry(
    robot: SimRobot, what: str, grasp_z_m: float, to_xy: np.ndarray, release_z_m: float, via_m
) -> None:
    """``experts.pick`` then ``experts.place``, quicker (the test file's time budget)."""
    subtask(robot, "GRASP")
    yaw = across_yaw(robot, what)
    (x0, y0), (x1, y1) = xy(robot, what), to_xy
    go(robot, x0, y0, grasp_z_m + 0.08, yaw, OPEN, 1.5)
    go(robot, x0, y0, grasp_z_m, yaw, OPEN, 0.6)
    go(robot, x0, y0, grasp_z_m, yaw, CLOSED, 0.4)
    go(robot, x0, y0, via_m, yaw, CLOSED, max(0.8, 3 * (via_m - grasp_z_m)))
    subtask(robot, "PLACE")
    go(robot, x1, y1, via_m, yaw, CLOSED, max(1.2, 3 * float(np.hypot(x1 - x0, y1 - y0))))
    go(robot, x1, y1, release_z_m, yaw, CLOSED, 0.6)
    go(robot, x1, y1, release_z_m, yaw, OPEN, 0.3)
    go(robot, x1, y1, release_z_m + 0.08, yaw, OPEN, 0.4)


def _into(what: str, grasp_z_m: float, container: str, release_z_m: float, via_m=TRAVEL_Z_M):
    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        _carry(robot, what, grasp_z_m, xy(robot, container), release_z_m, via_m)

    return motion


def _beside(
    what: str,
    grasp_z_m: float,
    container: str,
    by_m: float,
    release_z_m: float,
    via_m: float = TRAVEL_Z_M,
):
    """Released ``by_m`` from the container's axis, on the side toward the robot's base."""

    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        at = xy(robot, container)
        toward_base = -at / np.linalg.norm(at)
        _carry(robot, what, grasp_z_m, at + by_m * toward_base, release_z_m, via_m)

    return motion


def _through_the_bottle(what: str, grasp_z_m: float, container: str, release_z_m: float):
    """Carried low, straight from where it stood to the container, into the bottle between."""

    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        _carry(robot, what, grasp_z_m, xy(robot, container), release_z_m, 0.1)

    return motion


def test_the_apple_placed_in_the_bowl_passes_and_beside_it_or_the_orange_fails() -> None:
    task = "apple-in-bowl"
    result = episode(task, SEED, _into("apple", APPLE_GRASP_M, "bowl", 0.08))
    assert result.success, result.details
    assert result.metrics["offset_m"] < 0.035

    result = episode(task, SEED, _beside("apple", APPLE_GRASP_M, "bowl", 0.14, APPLE_GRASP_M))
    assert not result.success and _kinds(result) == {ProblemKind.OFF_TARGET}, result.details

    result = episode(task, SEED, _into("orange", APPLE_GRASP_M, "bowl", 0.08))
    assert not result.success, result.details
    assert _kinds(result) == {ProblemKind.OFF_TARGET, ProblemKind.MOVED}, result.details
    assert {p.obj for p in result.problems} == {"apple", "orange"}


def test_the_apple_carried_over_the_bottle_passes_and_through_it_fails() -> None:
    task = "apple-in-bowl-obstacle"
    result = episode(task, SEED, _into("apple", APPLE_GRASP_M, "bowl", 0.08, OVER_BOTTLE_M))
    assert result.success, result.details
    assert result.metrics["bottle_touches"] == 0

    result = episode(task, SEED, _through_the_bottle("apple", APPLE_GRASP_M, "bowl", 0.08))
    assert not result.success and ProblemKind.TOUCHED in _kinds(result), result.details

    beside = _beside("apple", APPLE_GRASP_M, "bowl", 0.14, APPLE_GRASP_M, OVER_BOTTLE_M)
    result = episode(task, SEED, beside)
    assert not result.success and _kinds(result) == {ProblemKind.OFF_TARGET}, result.details


def test_the_apple_taken_out_of_the_bowl_passes_and_put_back_or_kept_in_hand_fails() -> None:
    task = "apple-from-bowl-to-table"
    grasp_z = BOWL_FLOOR_M + APPLE_GRASP_M

    def out(robot: SimRobot, scene: SceneSpec) -> None:
        bowl, can = xy(robot, "bowl"), xy(robot, "can")
        away = (bowl - can) / np.linalg.norm(bowl - can)
        spot = bowl + 0.15 * away
        if not 0.33 < float(np.linalg.norm(spot)) < 0.72:
            spot = bowl - 0.15 * np.array([-away[1], away[0]])
        _carry(robot, "apple", grasp_z, spot, APPLE_GRASP_M + 0.005, TRAVEL_Z_M)

    result = episode(task, SEED, out)
    assert result.success, result.details
    assert result.metrics["offset_m"] > 0.1

    result = episode(task, SEED, _into("apple", grasp_z, "bowl", 0.08))
    assert not result.success and _kinds(result) == {ProblemKind.NOT_RESTING}, result.details
    assert result.problems[0].other == "bowl"

    def kept(robot: SimRobot, scene: SceneSpec) -> None:
        pick(robot, xy(robot, "apple"), grasp_z, across_yaw(robot, "apple"), lift_to_m=0.12)

    result = episode(task, SEED, kept)
    assert not result.success and _kinds(result) == {ProblemKind.NOT_RESTING}, result.details
    assert any(p.others for p in result.problems)


def test_the_ball_dropped_into_the_cup_passes_and_on_its_rim_or_beside_it_fails() -> None:
    task = "ball-into-cup"
    result = episode(task, SEED, _into("ball", BALL_GRASP_M, "cup", 0.15))
    assert result.success, result.details

    def on_the_rim(robot: SimRobot, scene: SceneSpec) -> None:
        at = xy(robot, "cup")
        _carry(robot, "ball", BALL_GRASP_M, at - 0.04 * at / np.linalg.norm(at), 0.15, TRAVEL_Z_M)

    result = episode(task, SEED, on_the_rim)
    assert not result.success and ProblemKind.OFF_TARGET in _kinds(result), result.details

    result = episode(task, SEED, _beside("ball", BALL_GRASP_M, "cup", 0.09, BALL_GRASP_M))
    assert not result.success and _kinds(result) == {ProblemKind.OFF_TARGET}, result.details


def test_the_ball_carried_over_the_bottle_passes_and_through_it_fails() -> None:
    task = "ball-into-cup-obstacle"
    result = episode(task, SEED, _into("ball", BALL_GRASP_M, "cup", 0.15, OVER_BOTTLE_M))
    assert result.success, result.details

    result = episode(task, SEED, _through_the_bottle("ball", BALL_GRASP_M, "cup", 0.15))
    assert not result.success and ProblemKind.TOUCHED in _kinds(result), result.details


@pytest.mark.parametrize(
    "task", ["apple-in-bowl", "apple-from-bowl-to-table", "ball-into-cup-obstacle"]
)
def test_scenes_are_drawn_from_the_seed(task: str) -> None:
    from langmp.tasks.suite import get_task

    scene = get_task(task).scene
    assert scene(3) == scene(3)
    assert scene(3) != scene(4)
