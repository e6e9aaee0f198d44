"""Objects behave like the real ones: scripted expert motions in the real simulator do what a
person does with them, and the plausible wrong motion fails."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.sim import ObjectSpec, SceneSpec, SimRobot
from langmp.sim.objects import CAP_UNSCREW_RAD, get_kind

X0, Y0 = 0.5, 0.0


def _robot(*objects: ObjectSpec) -> SimRobot:
    return SimRobot(SceneSpec(objects))


def _up_z(robot: SimRobot, name: str) -> float:
    _, x, y, _ = robot.ground_truth_object_poses()[name].quat_wxyz
    return float(1 - 2 * (x * x + y * y))


def _z(robot: SimRobot, name: str) -> float:
    return float(robot.ground_truth_object_poses()[name].position_m[2])


def _pick(robot: SimRobot, x: float, y: float, z: float, yaw: float, lift_to: float = 0.2) -> None:
    robot.move_to(np.array([x, y, z + 0.1, yaw, 0.0]), 1.5)
    robot.move_to(np.array([x, y, z, yaw, 0.0]), 1.0)
    robot.move_to(np.array([x, y, z, yaw, 1.0]), 0.5)
    robot.hold(0.3)
    robot.move_to(np.array([x, y, lift_to, yaw, 1.0]), 1.5)
    robot.hold(0.5)


def test_the_chip_bag_is_pinched_by_its_fin_seal_not_across_its_body() -> None:
    assert get_kind("chip bag").size_m[1] > 0.08  # wider than the opening: no grasp across
    robot = _robot(ObjectSpec("bag", "chip bag", (X0, Y0)))
    _pick(robot, X0, Y0, 0.043, 0.0)
    assert _z(robot, "bag") > 0.12
    robot = _robot(ObjectSpec("bag", "chip bag", (X0, Y0)))
    _pick(robot, X0, Y0 + 0.05, 0.043, 0.0)  # the fin outside the fingers: only the body
    assert _z(robot, "bag") < 0.02


def test_the_bowl_is_lifted_by_its_rim_and_not_across_its_width() -> None:
    rim_m = get_kind("bowl").size_m[0] / 2 - 0.003
    robot = _robot(ObjectSpec("bowl", "bowl", (X0, Y0)))
    _pick(robot, X0 + rim_m, Y0, 0.05, np.pi / 2)  # fingers close radially on the rim band
    assert _z(robot, "bowl") > 0.08
    robot = _robot(ObjectSpec("bowl", "bowl", (X0, Y0)))
    _pick(robot, X0, Y0, 0.03, 0.0)  # across the middle: 16 cm does not fit in 8 cm
    assert _z(robot, "bowl") < 0.01


def test_the_pan_is_lifted_by_its_handle() -> None:
    robot = _robot(ObjectSpec("pan", "pan", (X0, Y0)))
    _pick(robot, X0 + 0.06, Y0, 0.036, 0.0)
    assert _z(robot, "pan") > 0.1
    robot = _robot(ObjectSpec("pan", "pan", (X0, Y0)))
    _pick(robot, X0 - 0.08, Y0, 0.03, 0.0)  # in the middle of the pan: nothing to close on
    assert _z(robot, "pan") < 0.01


def _push(robot: SimRobot, name: str, z_m: float, distance_m: float, speed_m_s: float) -> float:
    start = X0 - 0.033 - 0.04
    robot.move_to(np.array([start, Y0, 0.2, 0.0, 1.0]), 1.5)
    robot.move_to(np.array([start, Y0, z_m, 0.0, 1.0]), 1.0)
    robot.move_to(np.array([start + 0.04 + distance_m, Y0, z_m, 0.0, 1.0]), 2.8)
    robot.hold(0.5)
    return float(robot.ground_truth_object_poses()[name].position_m[0] - X0)


def test_a_full_can_pushed_low_and_slowly_slides_upright() -> None:
    robot = _robot(ObjectSpec("can", "can", (X0, Y0)))
    moved_m = _push(robot, "can", 0.015, 0.10, 0.05)
    assert moved_m > 0.08
    assert _up_z(robot, "can") > 0.95


def test_bread_turned_to_the_slot_drops_in_and_across_it_does_not() -> None:
    toaster_xy = (0.55, 0.0)
    for yaw, inside in ((0.0, True), (np.pi / 2, False)):
        robot = _robot(
            ObjectSpec("toaster", "toaster", toaster_xy),
            ObjectSpec("bread", "bread", (0.4, 0.25)),
        )
        _pick(robot, 0.4, 0.25, 0.06, 0.0, lift_to=0.3)
        robot.move_to(np.array([*toaster_xy, 0.3, yaw, 1.0]), 2.0)
        robot.move_to(np.array([*toaster_xy, 0.245, yaw, 1.0]), 1.0)
        robot.move_to(np.array([*toaster_xy, 0.245, yaw, 0.0]), 0.5)
        robot.move_to(np.array([*toaster_xy, 0.35, yaw, 0.0]), 1.0)
        robot.hold(1.0)
        assert (_z(robot, "bread") < 0.1) is inside


def _twist(robot: SimRobot, top_m: float, turns: int) -> None:
    """Regrasp the cap and turn it by 2.2 rad counter-clockwise, ``turns`` times."""
    yaw = -1.2
    robot.move_to(np.array([X0, Y0, 0.3, yaw, 0.0]), 1.5)
    for _ in range(turns):
        robot.move_to(np.array([X0, Y0, top_m, yaw, 0.0]), 0.8)
        robot.move_to(np.array([X0, Y0, top_m, yaw, 1.0]), 0.4)
        robot.move_to(np.array([X0, Y0, top_m, yaw + 2.2, 1.0]), 1.8)
        robot.move_to(np.array([X0, Y0, top_m, yaw + 2.2, 0.0]), 0.4)
        robot.move_to(np.array([X0, Y0, 0.3, yaw, 0.0]), 1.8)


@pytest.mark.slow
def test_the_cap_must_turn_a_full_turn_before_it_lifts() -> None:
    top_m = get_kind("capped bottle").size_m[2] - 0.006
    for turns, lifts in ((0, False), (3, True)):
        robot = _robot(ObjectSpec("b", "capped bottle", (X0, Y0)))
        _twist(robot, top_m, turns)
        assert (robot.ground_truth_joint_value("b/cap_hinge") >= CAP_UNSCREW_RAD) is lifts
        _pick(robot, X0, Y0, top_m, 0.0, lift_to=0.3)
        assert (robot.ground_truth_joint_value("b/cap_slide") > 0.05) is lifts
