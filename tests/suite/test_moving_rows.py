"""The moving rows' checkers pass the expert's carry to the place the words name, and fail the
plausible wrong motions: the wrong object carried, the right one to the wrong place, carried
through the obstacle, held instead of released."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest
from experts import CLOSED, OPEN, across_yaw, episode, height_m, subtask, xy

from langmp.angles import half_turn_near
from langmp.checkers.base import CheckResult, ProblemKind
from langmp.sim import SimRobot
from langmp.sim.reference import min_jerk_duration
from langmp.sim.scene_spec import SceneSpec
from langmp.sim.world import TABLE_CENTER_XY_M
from langmp.tasks.suite import get_task

pytestmark = pytest.mark.slow  # minutes of simulation each: `make test-slow`

PLATE_TOP_M = 0.015
OVER_BOTTLE_Z_M = 0.34
"""High enough that the held banana clears the 20 cm bottle."""
BRISK_M_S = 0.45
"""Mean TCP speed of the expert's moves (a min-jerk peak of 0.84 m/s, inside the envelope)."""
THROUGH_Z_M = 0.05
"""Low enough that the held banana meets the bottle on the way."""


def _grasp_z(scene: SceneSpec, name: str) -> float:
    return max(0.015, min(0.5 * height_m(scene, name), 0.05))


def _carry(
    robot: SimRobot,
    scene: SceneSpec,
    name: str,
    to_xy: np.ndarray,
    *,
    via_z_m: float = 0.22,
    onto_m: float = 0.0,
    lie_along: np.ndarray | None = None,
    release: bool = True,
) -> None:
    """Pick ``name`` and set it down at ``to_xy`` (on a support ``onto_m`` high), turned to lie
    along ``lie_along`` when given, so that the hand (long across the fingers) stays clear of
    what it is set down beside. Brisker than ``experts.pick`` and ``place``, to keep the tests
    fast."""
    subtask(robot, "GRASP")
    z = _grasp_z(scene, name)
    yaw = across_yaw(robot, name)
    x0, y0 = (float(v) for v in xy(robot, name))
    x1, y1 = (float(v) for v in to_xy)
    _to(robot, x0, y0, via_z_m, yaw, OPEN)
    _to(robot, x0, y0, z, yaw, OPEN)
    _to(robot, x0, y0, z, yaw, CLOSED)
    robot.hold(0.3)
    _to(robot, x0, y0, via_z_m, yaw, CLOSED)
    subtask(robot, "PLACE")
    if lie_along is not None:
        # the fingers close across the object's y, so its long x axis follows the gripper's yaw
        yaw = half_turn_near(float(np.arctan2(lie_along[1], lie_along[0])), yaw)
    _to(robot, x1, y1, via_z_m, yaw, CLOSED)
    if not release:
        _to(robot, x1, y1, z + onto_m + 0.06, yaw, CLOSED)
        return
    _to(robot, x1, y1, z + onto_m + 0.005, yaw, CLOSED)
    _to(robot, x1, y1, z + onto_m + 0.005, yaw, OPEN)
    _to(robot, x1, y1, via_z_m, yaw, OPEN)


def _to(robot: SimRobot, x: float, y: float, z: float, yaw_rad: float, grip: float) -> None:
    goal = np.array([x, y, z, yaw_rad, grip])
    robot.move_to(goal, min_jerk_duration(robot.commanded_pose(), goal, speed_m_s=BRISK_M_S))


def _toward(frm: np.ndarray, to: np.ndarray, stop_short_m: float) -> np.ndarray:
    """The point ``stop_short_m`` before ``to`` on the way from ``frm``."""
    unit = (frm - to) / np.linalg.norm(frm - to)
    return to + stop_short_m * unit


def _kinds(result: CheckResult) -> set[ProblemKind]:
    return {p.kind for p in result.problems}


def _fails_with(result: CheckResult, *kinds: ProblemKind) -> None:
    assert not result.success, result.details
    assert set(kinds) <= _kinds(result), result.details


def test_the_right_fruit_goes_towards_the_bottle_and_not_the_other_or_away() -> None:
    task, seed = "move-right-fruit-to-bottle", 1

    def fruit(scene: SceneSpec) -> str:
        return get_task(task).objects(scene)[0]

    def expert(robot: SimRobot, scene: SceneSpec) -> None:
        name = fruit(scene)
        _carry(robot, scene, name, _toward(xy(robot, name), xy(robot, "bottle"), 0.11))

    def other_fruit(robot: SimRobot, scene: SceneSpec) -> None:
        name = next(o.name for o in scene.objects if o.name not in (fruit(scene), "bottle"))
        _carry(robot, scene, name, _toward(xy(robot, name), xy(robot, "bottle"), 0.11))

    def away(robot: SimRobot, scene: SceneSpec) -> None:
        name = fruit(scene)
        here, bottle = xy(robot, name), xy(robot, "bottle")
        away_xy = here + 0.08 * (here - bottle) / np.linalg.norm(here - bottle)
        _carry(robot, scene, name, np.clip(away_xy, (0.35, -0.35), (0.7, 0.35)))

    result = episode(task, seed, expert)
    assert result.success, result.details
    assert result.metrics["approach_m"] >= 0.08
    _fails_with(episode(task, seed, other_fruit), ProblemKind.SHORT_MOVE, ProblemKind.MOVED)
    _fails_with(episode(task, seed, away), ProblemKind.SHORT_MOVE)


def _near_pear(robot: SimRobot, scene: SceneSpec, via_z_m: float = 0.22, far: bool = False) -> None:
    """The banana set down end-on to the pear, 14 cm from it: on the near side, or (``far``)
    beyond it, where no bottle stands in the way."""
    banana, pear = xy(robot, "banana"), xy(robot, "pear")
    side = 2 * pear - banana if far else banana
    _carry(
        robot, scene, "banana", _toward(side, pear, 0.14), via_z_m=via_z_m, lie_along=pear - banana
    )


def test_the_banana_goes_near_the_pear_not_the_apple_nor_halfway() -> None:
    task, seed = "banana-near-pear", 1

    def apple_instead(robot: SimRobot, scene: SceneSpec) -> None:
        _carry(robot, scene, "apple", _toward(xy(robot, "apple"), xy(robot, "pear"), 0.1))

    def halfway(robot: SimRobot, scene: SceneSpec) -> None:
        banana, pear = xy(robot, "banana"), xy(robot, "pear")
        _carry(robot, scene, "banana", 0.5 * (banana + pear), lie_along=pear - banana)

    result = episode(task, seed, _near_pear)
    assert result.success, result.details
    _fails_with(episode(task, seed, apple_instead), ProblemKind.OFF_TARGET, ProblemKind.MOVED)
    _fails_with(episode(task, seed, halfway), ProblemKind.OFF_TARGET)


def test_the_banana_goes_over_the_bottle_to_the_pear_not_through_it() -> None:
    task, seed = "banana-near-pear-obstacle", 1

    result = episode(task, seed, lambda r, s: _near_pear(r, s, OVER_BOTTLE_Z_M, far=True))
    assert result.success, result.details
    assert result.metrics["bottle_touches"] == 0
    through = episode(task, seed, lambda r, s: _near_pear(r, s, THROUGH_Z_M, far=True))
    _fails_with(through, ProblemKind.TOUCHED)
    assert any(p.obj == "bottle" for p in through.problems if p.kind is ProblemKind.TOUCHED)


def test_the_can_goes_upright_to_the_tables_center_not_the_apple_nor_short_of_it() -> None:
    task, seed = "can-to-table-center", 1
    center = np.asarray(TABLE_CENTER_XY_M)

    def expert(robot: SimRobot, scene: SceneSpec) -> None:
        _carry(robot, scene, "can", center)

    def apple_instead(robot: SimRobot, scene: SceneSpec) -> None:
        _carry(robot, scene, "apple", center)

    def short(robot: SimRobot, scene: SceneSpec) -> None:
        _carry(robot, scene, "can", _toward(xy(robot, "can"), center, 0.1))

    result = episode(task, seed, expert)
    assert result.success, result.details
    assert result.metrics["distance_m"] <= 0.03
    _fails_with(episode(task, seed, apple_instead), ProblemKind.OFF_TARGET, ProblemKind.MOVED)
    _fails_with(episode(task, seed, short), ProblemKind.OFF_TARGET)


def test_the_lonely_object_joins_the_others_and_they_stay_put() -> None:
    task, seed = "lonely-object-to-others", 1

    def lonely_and_nearest(robot: SimRobot, scene: SceneSpec) -> tuple[str, str]:
        lonely = get_task(task).objects(scene)[0]
        others = [o.name for o in scene.objects if o.name != lonely]
        here = xy(robot, lonely)
        return lonely, min(others, key=lambda n: float(np.linalg.norm(xy(robot, n) - here)))

    def expert(robot: SimRobot, scene: SceneSpec) -> None:
        lonely, nearest = lonely_and_nearest(robot, scene)
        to = _toward(xy(robot, lonely), xy(robot, nearest), 0.13)
        _carry(robot, scene, lonely, to, lie_along=xy(robot, nearest) - xy(robot, lonely))

    def group_comes_instead(robot: SimRobot, scene: SceneSpec) -> None:
        lonely, nearest = lonely_and_nearest(robot, scene)
        _carry(robot, scene, nearest, _toward(xy(robot, nearest), xy(robot, lonely), 0.11))

    def short_of_them(robot: SimRobot, scene: SceneSpec) -> None:
        lonely, nearest = lonely_and_nearest(robot, scene)
        short = _toward(xy(robot, lonely), xy(robot, nearest), 0.22)
        _carry(robot, scene, lonely, short)

    result = episode(task, seed, expert)
    assert result.success, result.details
    _fails_with(episode(task, seed, group_comes_instead), ProblemKind.MOVED)
    _fails_with(episode(task, seed, short_of_them), ProblemKind.OFF_TARGET)


def _onto_plate(robot: SimRobot, scene: SceneSpec, via_z_m: float = 0.22) -> None:
    _carry(robot, scene, "banana", xy(robot, "plate"), via_z_m=via_z_m, onto_m=PLATE_TOP_M)


def test_the_banana_is_set_down_on_the_plate_not_beside_it_nor_held_above() -> None:
    task, seed = "banana-on-plate", 1

    def beside(robot: SimRobot, scene: SceneSpec) -> None:
        plate, banana = xy(robot, "plate"), xy(robot, "banana")
        _carry(robot, scene, "banana", _toward(banana, plate, 0.16))

    def held(robot: SimRobot, scene: SceneSpec) -> None:
        _carry(robot, scene, "banana", xy(robot, "plate"), onto_m=PLATE_TOP_M, release=False)

    result = episode(task, seed, _onto_plate)
    assert result.success, result.details
    _fails_with(episode(task, seed, beside), ProblemKind.OFF_TARGET)
    _fails_with(episode(task, seed, held), ProblemKind.NOT_RESTING)


def test_the_banana_goes_over_the_bottle_onto_the_plate_not_through_it() -> None:
    task, seed = "banana-plate-obstacle", 1

    result = episode(task, seed, lambda r, s: _onto_plate(r, s, via_z_m=OVER_BOTTLE_Z_M))
    assert result.success, result.details
    through = episode(task, seed, lambda r, s: _onto_plate(r, s, via_z_m=THROUGH_Z_M))
    _fails_with(through, ProblemKind.TOUCHED)
    assert "bottle" in {p.obj for p in through.problems if p.kind is ProblemKind.TOUCHED}
