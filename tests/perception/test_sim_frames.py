"""Perception on real MuJoCo frames from the simulated tabletop, checked against ground truth."""

from __future__ import annotations

import numpy as np

from langmp.perception import DepthNoiseModel, describe_scene, noisy_frame, perceive_frame
from langmp.sim.robot import SimRobot
from langmp.sim.scene_spec import ObjectSpec, SceneSpec


def _scene() -> SceneSpec:
    return SceneSpec(
        (
            ObjectSpec("can", "can", xy_m=(0.45, -0.15)),
            ObjectSpec("can 2", "can", xy_m=(0.55, 0.12)),
            ObjectSpec("sponge", "sponge", xy_m=(0.6, -0.02), yaw_rad=np.radians(30)),
        )
    )


def test_sim_frame_gives_ground_truth_poses() -> None:
    scene = _scene()
    robot = SimRobot(scene)
    frame = robot.render("front")
    truth = robot.ground_truth_object_poses()
    ee = robot.end_effector_state()
    for shown in (frame, noisy_frame(frame, DepthNoiseModel(), seed=0)):
        result = perceive_frame(shown, ee)
        assert result.missed == ()
        state = result.scene
        assert state.names == ("can 1", "can 2", "sponge")
        # can 1 is the leftmost (largest y): the spec's "can 2" at y = 0.12.
        pairs = {"can 1": "can 2", "can 2": "can", "sponge": "sponge"}
        for name, spec_name in pairs.items():
            spec = next(o for o in scene.objects if o.name == spec_name)
            center = truth[spec_name].position_m + np.array([0, 0, spec.resolved_size_m[2] / 2])
            found = state.get(name)
            assert np.linalg.norm(found.position_m - center) < 0.015, name
            assert abs(found.top_height_m - spec.resolved_size_m[2]) < 0.01, name
        assert state.get("can 1").yaw_rad is None
        sponge_yaw = state.get("sponge").yaw_rad
        assert sponge_yaw is not None
        assert abs(np.degrees(sponge_yaw) - np.degrees(truth["sponge"].yaw_rad)) < 3.0
        assert state.held_object is None
        assert describe_scene(state) == describe_scene(perceive_frame(shown, ee).scene)


def test_sim_frame_mug_yaw_and_fruit_centers() -> None:
    """A mug's yaw follows its handle; fruit seen from the side are centered on the whole fruit."""
    scene = SceneSpec(
        (
            ObjectSpec("mug", "mug", xy_m=(0.5, 0.25), yaw_rad=0.6),
            ObjectSpec("orange", "orange", xy_m=(0.4, 0.05)),
            ObjectSpec("pear", "pear", xy_m=(0.65, -0.2)),
            ObjectSpec("ball", "ball", xy_m=(0.55, -0.05)),
        )
    )
    robot = SimRobot(scene)
    frame = robot.render("front")
    truth = robot.ground_truth_object_poses()
    ee = robot.end_effector_state()
    for shown in (frame, noisy_frame(frame, DepthNoiseModel(), seed=1)):
        state = perceive_frame(shown, ee).scene
        mug_yaw = state.get("mug").yaw_rad
        assert mug_yaw is not None
        error = np.mod(mug_yaw - truth["mug"].yaw_rad + np.pi / 2, np.pi) - np.pi / 2
        assert abs(np.degrees(error)) < 6.0
        for name in ("orange", "pear", "ball"):
            spec = next(o for o in scene.objects if o.name == name)
            center = truth[name].position_m + np.array([0, 0, spec.resolved_size_m[2] / 2])
            found = state.get(name)
            assert found.yaw_rad is None, name
            assert np.linalg.norm(found.position_m - center) < 0.01, name
