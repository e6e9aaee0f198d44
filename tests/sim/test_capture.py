"""A captured look renders, in another process, the frames the robot renders itself."""

from __future__ import annotations

import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from langmp.errors import UnknownNameError
from langmp.robot import CapturingRobot, Observation
from langmp.sim import SimRobot
from langmp.sim.scene_script import ScriptDriver
from langmp.tasks.suite import get_task


def _render(captured: object) -> Observation:
    assert callable(captured)
    observation = captured()
    assert isinstance(observation, Observation)
    return observation


def test_a_capture_renders_the_same_frames_here_and_in_a_spawned_process() -> None:
    task = get_task("banana-on-plate-obstacle-appears")
    scene = task.scene(0)
    with SimRobot(scene) as robot:
        assert isinstance(robot, CapturingRobot)
        assert task.script is not None
        ScriptDriver(robot, task.script(scene, 0)).attach()  # a scene script moves bodies too
        robot.move_to(np.array([0.45, -0.1, 0.2, 0.4, 0.0]), 1.0)
        captured = robot.capture_observation(("front",))
        expected = robot.observe()
        robot.hold(0.5)  # the robot moves on; the capture keeps its moment
        assert len(pickle.dumps(captured)) < 20_000
        with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
            there = pool.submit(_render, captured).result(timeout=120)
        here = captured()
    for observation in (here, there):
        assert set(observation.frames) == {"front"}
        frame, reference = observation.frames["front"], expected.frames["front"]
        np.testing.assert_array_equal(frame.rgb, reference.rgb)
        np.testing.assert_array_equal(frame.depth_m, reference.depth_m)
        np.testing.assert_array_equal(frame.segmentation, reference.segmentation)
        assert observation.time_s == expected.time_s
        np.testing.assert_array_equal(observation.end_effector.pose, expected.end_effector.pose)


def test_a_capture_of_an_unknown_camera_fails_at_once() -> None:
    scene = get_task("banana-on-plate-obstacle-appears").scene(0)
    with SimRobot(scene) as robot, pytest.raises(UnknownNameError, match="wrist-left"):
        robot.capture_observation(("wrist-left",))
