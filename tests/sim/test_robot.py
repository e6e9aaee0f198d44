"""SimRobot behaviour: observation contents, mid-motion goal changes, and recorded contacts."""

from __future__ import annotations

import numpy as np

from langmp.robot import EndEffectorState
from langmp.sim import ObjectSpec, SceneSpec, SimRobot, min_jerk
from langmp.trajectory import CartesianTrajectory


def test_observe_has_frames_pose_and_joints() -> None:
    robot = SimRobot(SceneSpec((ObjectSpec("can", "can", (0.5, 0.0)),)))
    obs = robot.observe()
    assert set(obs.frames) == {"front"}
    assert obs.end_effector.pose.shape == (5,)
    assert obs.end_effector.gripper_width_m > 0.07  # starts open
    assert obs.joint_positions_rad.shape == (7,)
    assert np.allclose(obs.end_effector.pose[:3], robot.commanded_pose()[:3], atol=1e-3)


def test_on_step_replaces_the_remaining_reference() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    start = robot.commanded_pose()
    first_goal = start + np.array([0.15, 0.0, 0.0, 0.0, 0.0])
    new_goal = start + np.array([0.0, 0.15, -0.1, 0.0, 0.0])
    replaced_at: list[int] = []

    def callback(tick: int, state: EndEffectorState) -> CartesianTrajectory | None:
        if tick == 250 and not replaced_at:
            replaced_at.append(tick)
            return min_jerk(state.pose, new_goal, 1.5)
        return None

    result = robot.execute(min_jerk(start, first_goal, 2.0), on_step=callback)
    assert result.completed and replaced_at == [250]
    assert len(result.measured_poses) == 251 + 750
    assert np.linalg.norm(result.measured_poses[-1, :3] - new_goal[:3]) < 0.003


def test_contacts_name_the_bodies_that_touched() -> None:
    robot = SimRobot(SceneSpec((ObjectSpec("can", "can", (0.55, 0.0)),)))
    robot.move_to(np.array([0.42, 0.0, 0.06, 0.0, 1.0]), 1.5)
    result = robot.move_to(np.array([0.62, 0.0, 0.06, 0.0, 1.0]), 1.5)
    pairs = {(c.body_a, c.body_b) for c in result.contacts}
    robot_hits = [c for c in result.contacts if c.body_a == "can" and c.body_b.startswith("panda_")]
    assert robot_hits, pairs
    assert all(c.max_force_n > 0 for c in robot_hits)
    assert robot.ground_truth_object_poses()["can"].position_m[0] > 0.57  # it was pushed
    quiet = robot.move_to(np.array([0.45, 0.2, 0.3, 0.0, 1.0]), 1.0)
    assert not [c for c in quiet.contacts if c.body_b.startswith("panda_") and c.body_a == "can"]
