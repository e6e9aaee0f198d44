"""Scripted scene changes on the MuJoCo tabletop: an obstacle waits out of sight until its time
and then stands at its scene pose; a target slides as drawn; a restored snapshot replays it."""

from __future__ import annotations

import numpy as np

from langmp.sim import SimRobot
from langmp.sim.scene_script import (
    PARKED_M,
    ObstacleChange,
    ObstacleEvent,
    SceneScript,
    ScriptDriver,
    TargetMotion,
)
from langmp.tasks.suite import get_task


def test_an_obstacle_appears_at_its_time_a_target_slides_and_a_restore_replays_it() -> None:
    scene = get_task("banana-on-plate-obstacle-appears").scene(0)
    with SimRobot(scene) as robot:
        scene_xy = robot.ground_truth_object_poses()["bottle"].position_m[:2].copy()
        plate_xy = robot.ground_truth_object_poses()["plate"].position_m[:2].copy()
        script = SceneScript(
            motions=(TargetMotion("plate", 0.1, 0.05, 0.0, 0.6),),
            events=(ObstacleEvent("bottle", ObstacleChange.APPEARS, 0.3),),
        )
        driver = ScriptDriver(robot, script)
        driver.attach()
        t0 = robot.ground_truth_time_s()

        def bottle() -> np.ndarray:
            return robot.ground_truth_object_poses()["bottle"].position_m

        index = [o.name for o in scene.objects].index("bottle")

        def seen() -> bool:
            segmentation = robot.render("front").segmentation
            assert segmentation is not None
            return bool(np.any(segmentation == index))

        np.testing.assert_allclose(bottle(), PARKED_M, atol=1e-6)
        assert not seen()  # out of the camera's sight
        robot.hold(0.2)
        np.testing.assert_allclose(bottle(), PARKED_M, atol=0.01)  # held there against gravity
        before = robot.snapshot()
        robot.hold(0.3)
        np.testing.assert_allclose(bottle()[:2], scene_xy, atol=1e-3)
        assert seen()
        assert abs(driver.event_times_s["bottle"] - (t0 + 0.3)) < 0.003
        robot.hold(0.4)
        moved = robot.ground_truth_object_poses()["plate"].position_m[:2] - plate_xy
        np.testing.assert_allclose(moved, [0.03, 0.0], atol=0.003)  # 0.6 s at 5 cm/s along +x
        robot.restore(before)
        robot.hold(0.002)
        np.testing.assert_allclose(bottle(), PARKED_M, atol=0.01)
        assert "bottle" not in driver.event_times_s  # the restore undid the change


def test_a_removed_obstacle_is_forgotten_once_its_place_is_seen_empty() -> None:
    from langmp.agent.config import AgentConfig
    from langmp.agent.loop import observe_scene
    from langmp.perception.scene import Visibility
    from langmp.perception.tracker import without_vanished

    scene = get_task("ball-into-cup-obstacle-removed").scene(0)
    config = AgentConfig()
    with SimRobot(scene) as robot:
        first = observe_scene(robot, config, config.perception)
        assert first.scene.get("bottle").visibility is Visibility.SEEN
        kept, gone = without_vanished(first.scene, first.observation.frames["front"])
        assert gone == () and kept == first.scene  # a bottle in view stays
        script = SceneScript(events=(ObstacleEvent("bottle", ObstacleChange.REMOVED, 0.05),))
        driver = ScriptDriver(robot, script)
        driver.attach()
        t0 = robot.ground_truth_time_s()
        robot.hold(0.1)
        assert abs(driver.event_times_s["bottle"] - (t0 + 0.05)) < 0.003  # when, not the last tick
        later = observe_scene(robot, config, config.perception, first.scene)
    assert later.scene.get("bottle").visibility is Visibility.HIDDEN  # the memory keeps it
    forgotten, gone = without_vanished(later.scene, later.observation.frames["front"])
    assert gone == ("bottle",)
    assert "bottle" not in forgotten.names and "cup" in forgotten.names


def test_an_obstacle_due_where_the_hand_is_waits_until_the_hand_has_left() -> None:
    """It appears on the way, never inside the robot (where it would touch at once)."""
    scene = get_task("banana-on-plate-obstacle-appears").scene(0)
    with SimRobot(scene) as robot:
        bottle_xy = next(o for o in scene.objects if o.name == "bottle").xy_m
        robot.move_to(np.array([bottle_xy[0], bottle_xy[1], 0.12, 0.0, 0.0]), 1.5)
        driver = ScriptDriver(
            robot, SceneScript(events=(ObstacleEvent("bottle", ObstacleChange.APPEARS, 0.1),))
        )
        driver.attach()
        t0 = robot.ground_truth_time_s()

        def bottle() -> np.ndarray:
            return robot.ground_truth_object_poses()["bottle"].position_m

        robot.hold(0.5)
        np.testing.assert_allclose(bottle(), PARKED_M, atol=0.01)  # it would stand in the hand
        assert "bottle" not in driver.event_times_s
        robot.move_to(np.array([bottle_xy[0], bottle_xy[1] - 0.3, 0.3, 0.0, 0.0]), 1.0)
        robot.hold(0.2)
        np.testing.assert_allclose(bottle()[:2], bottle_xy, atol=1e-3)
        assert driver.event_times_s["bottle"] > t0 + 0.6  # it appeared once the hand had gone
        pairs = [(c.entity_a, c.entity_b) for c in robot.ground_truth_contacts()]
        assert [p for p in pairs if "bottle" in p] == [("bottle", "table")]
