"""The pushing rows' checkers pass the expert's push (low and slow for a slide, high and quick
for a topple) and fail the plausible wrong ones: the other bottle, a push too high that tips
what should slide, the wrong way, too short."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from collections.abc import Callable

import numpy as np
import pytest
from experts import Motion, episode, height_m, push, xy, yaw
from numpy.typing import ArrayLike

from langmp.angles import half_turn_near
from langmp.checkers.base import CheckResult, ProblemKind
from langmp.sim import SimRobot
from langmp.sim.objects import get_kind
from langmp.sim.scene_spec import SceneSpec
from langmp.tasks.suite import get_task
from langmp.tasks.table_one.layouts import xy as spot

pytestmark = pytest.mark.slow  # minutes of simulation each: `make test-slow`

SLIDE_Z_M = 0.02
"""TCP height of a slide: the fingertips 1 cm above the table, the palm below 8 cm, where a
can or bottle (friction 0.35, 3.3 cm radius) would start to tip (3.3 / 0.35 = 9.4 cm)."""
TIP_BELOW_TOP_M = 0.04
LEAD_M = 0.075
"""The push starts this far behind the object's center: clear of a 3.3 cm radius."""

Way = Callable[[SimRobot, SceneSpec], ArrayLike]
"""Which way to push, from what the robot and the scene show."""


def _kinds(result: CheckResult) -> set[ProblemKind]:
    return {p.kind for p in result.problems}


def _along_yaw(robot: SimRobot, at_xy: np.ndarray, direction: np.ndarray) -> float:
    """The hand's narrow side (its x) faces the push, so its 20 cm width does not sweep over."""
    return half_turn_near(
        float(np.arctan2(direction[1], direction[0])), float(np.arctan2(at_xy[1], at_xy[0]))
    )


def _slide(
    name: str,
    direction_of: Way,
    distance_m: float,
    z_m: float = SLIDE_Z_M,
    speed: float = 0.05,
) -> Motion:
    """A motion pushing ``name`` by about ``distance_m`` (center travel) the way
    ``direction_of(robot, scene)`` says, its fingertips at ``z_m``."""

    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        center = xy(robot, name)
        direction = np.asarray(direction_of(robot, scene), dtype=np.float64)
        direction = direction / np.linalg.norm(direction)
        tcp_end = center + direction * (distance_m - 0.058)  # palm front + radius ahead of TCP
        push(
            robot,
            center - direction * LEAD_M,
            tcp_end,
            z_m,
            _along_yaw(robot, center, direction),
            speed_m_s=speed,
        )

    return motion


def _toward(name: str) -> Way:
    return lambda robot, scene: xy(robot, name) - xy(robot, "bottle")


def _knock(name_of: Callable[[SceneSpec], str]) -> Motion:
    """Topple the object ``name_of(scene)`` away from the robot: a quick push near its top."""

    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        name = name_of(scene)
        center = xy(robot, name)
        radial = center / np.linalg.norm(center)
        z = height_m(scene, name) - TIP_BELOW_TOP_M
        yaw_rad = _along_yaw(robot, center, radial)
        push(robot, center - radial * LEAD_M, center + radial * 0.06, z, yaw_rad, speed_m_s=0.3)

    return motion


def test_knock_over_the_left_bottle_not_the_right_one() -> None:
    task, seed = "knock-over-left-bottle", 0
    left = lambda s: get_task(task).objects(s)[0]  # noqa: E731
    right = lambda s: next(o.name for o in s.objects if o.kind == "bottle" and o.name != left(s))  # noqa: E731

    result = episode(task, seed, _knock(left))
    assert result.success, result.details

    result = episode(task, seed, _knock(right))
    assert {ProblemKind.STILL_STANDING, ProblemKind.KNOCKED_OVER} <= _kinds(result), result.details

    def slid(robot: SimRobot, scene: SceneSpec) -> None:  # a low slow push slides it upright
        center = xy(robot, left(scene))
        _slide(left(scene), lambda r, s: center, 0.1)(robot, scene)

    result = episode(task, seed, slid)
    assert _kinds(result) == {ProblemKind.STILL_STANDING}, result.details


def test_push_the_bottle_to_the_orange_upright() -> None:
    task, seed = "push-bottle-to-orange", 0
    scene = get_task(task).scene(seed)
    gap_m = float(np.linalg.norm(spot(scene, "orange") - spot(scene, "bottle")))
    touching_m = sum(get_kind(k).size_m[0] / 2 for k in ("bottle", "orange"))
    travel_m = gap_m - touching_m - 0.02

    result = episode(task, seed, _slide("bottle", _toward("orange"), travel_m))
    assert result.success, result.details
    assert result.metrics["distance_m"] < 0.12

    result = episode(task, seed, _slide("bottle", _toward("orange"), travel_m, z_m=0.17))
    assert ProblemKind.KNOCKED_OVER in _kinds(result), result.details

    result = episode(task, seed, _slide("bottle", _toward("orange"), travel_m + 0.08))
    assert ProblemKind.MOVED in _kinds(result), result.details  # shoved the orange along


def test_push_the_can_right_upright() -> None:
    task, seed = "push-can-right", 1
    right = lambda robot, scene: (0.0, -1.0)  # noqa: E731

    result = episode(task, seed, _slide("can", right, 0.12))
    assert result.success, result.details

    result = episode(task, seed, _slide("can", lambda r, s: (0.0, 1.0), 0.12))
    assert ProblemKind.SHORT_MOVE in _kinds(result), result.details

    result = episode(task, seed, _slide("can", right, 0.12, z_m=0.1, speed=0.15))
    assert ProblemKind.KNOCKED_OVER in _kinds(result), result.details


PAN_RIM_M = 0.1


def _pan_push(direction_xy: tuple[float, float], distance_m: float) -> Motion:
    """Push the pan by its rim, on the line through the middle of its bowl."""

    def motion(robot: SimRobot, scene: SceneSpec) -> None:
        size = get_kind("pan").size_m
        heading = yaw(robot, "pan")
        bowl = xy(robot, "pan") - (size[0] - size[1]) / 2 * np.array(
            [np.cos(heading), np.sin(heading)]
        )
        direction = np.asarray(direction_xy, dtype=np.float64)
        push(
            robot,
            bowl - direction * (PAN_RIM_M + 0.04),
            bowl + direction * (distance_m - PAN_RIM_M - 0.025),
            SLIDE_Z_M,
            _along_yaw(robot, bowl, direction),
        )

    return motion


def test_move_the_pan_left() -> None:
    task, seed = "move-pan-left", 1

    result = episode(task, seed, _pan_push((0.0, 1.0), 0.14))
    assert result.success, result.details

    result = episode(task, seed, _pan_push((1.0, 0.0), 0.1))
    assert ProblemKind.SHORT_MOVE in _kinds(result), result.details

    result = episode(task, seed, _pan_push((0.0, 1.0), 0.05))
    assert _kinds(result) == {ProblemKind.SHORT_MOVE}, result.details
    assert 0.0 < result.metrics["moved_along_m"] < 0.1
