"""Containers built from parts really hold a ball dropped into them."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.sim import ObjectSpec, SceneSpec, SimRobot
from langmp.sim.objects import get_kind


@pytest.mark.parametrize(
    ("container", "ball_size_m", "drop_height_m"),
    [
        ("cup", 0.04, 0.2),
        ("bowl", 0.04, 0.15),
        ("mug", 0.04, 0.2),
        ("pan", 0.04, 0.12),
        ("toaster", 0.03, 0.3),
    ],
)
def test_container_holds_dropped_ball(
    container: str, ball_size_m: float, drop_height_m: float
) -> None:
    scene = SceneSpec(
        objects=(
            ObjectSpec(container, container, (0.55, 0.0)),
            ObjectSpec("ball", "ball", (0.35, 0.3), size_m=(ball_size_m,) * 3),
        )
    )
    robot = SimRobot(scene)
    world = robot.world
    # Find the cavity centre: for mug and pan the cup part is offset from the footprint centre.
    cavity = {"mug": -0.015, "pan": -0.08}.get(container, 0.0)
    ball_joint = world.model.joint("ball/free")
    adr = ball_joint.qposadr[0]
    world.data.qpos[adr : adr + 3] = [0.55 + cavity, 0.0, drop_height_m]
    world.data.qvel[ball_joint.dofadr[0] : ball_joint.dofadr[0] + 6] = 0.0
    robot.hold(2.0)
    poses = robot.ground_truth_object_poses()
    ball = poses["ball"].position_m
    holder = poses[container].position_m
    assert np.hypot(ball[0] - holder[0] - cavity, ball[1] - holder[1]) < 0.05
    assert ball[2] > 0.0  # resting in the cavity, not on the table next to it
    assert ball[2] < 0.16


def test_an_apple_that_starts_in_the_bowl_rests_on_its_floor() -> None:
    """A scene may start an object in a container (the apple in the bowl); it stands on the
    floor, not sunk into it, and stays there."""
    scene = SceneSpec(
        objects=(ObjectSpec("apple", "apple", (0.5, 0.005)), ObjectSpec("bowl", "bowl", (0.5, 0.0)))
    )
    with SimRobot(scene) as robot:
        robot.hold(0.5)
        apple = robot.ground_truth_object_poses()["apple"].position_m
        bowl = robot.ground_truth_object_poses()["bowl"].position_m
        touching = {
            c.entity_a if c.entity_b == "apple" else c.entity_b
            for c in robot.ground_truth_contacts()
            if "apple" in (c.entity_a, c.entity_b)
        }
    assert apple[2] - bowl[2] == pytest.approx(get_kind("bowl").floor_m, abs=0.003)
    assert np.hypot(*(apple[:2] - bowl[:2])) < 0.01
    assert touching == {"bowl"}
