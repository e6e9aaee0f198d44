"""The exposed intrinsics and extrinsics project known points onto the pixels that show them."""

from __future__ import annotations

import numpy as np

from langmp.camera import backproject_pixels, pixel_grid, project_points
from langmp.sim import WRIST_CAMERA, ObjectSpec, SceneSpec, SimRobot, WorldConfig
from langmp.sim.camera import FRONT_CAMERA


def test_projected_point_lands_on_object_with_matching_depth() -> None:
    scene = SceneSpec(
        objects=(
            ObjectSpec("cube", "box", (0.55, 0.12), 0.0, size_m=(0.04, 0.04, 0.04)),
            ObjectSpec("can", "can", (0.45, -0.2)),
        )
    )
    robot = SimRobot(scene, config=WorldConfig(cameras=(FRONT_CAMERA, WRIST_CAMERA)))
    frame = robot.observe().frames["front"]
    assert frame.segmentation is not None
    assert frame.segmentation_labels == ("box", "can")
    # Centre of the cube's top face, which the camera (above and in front) sees.
    top = np.array([[0.55, 0.12, 0.04]])
    uv, depth = project_points(top, frame.camera)
    u, v = int(uv[0, 0]), int(uv[0, 1])
    assert frame.segmentation[v, u] == 0
    assert abs(float(frame.depth_m[v, u]) - depth[0]) < 0.003
    # A table pixel back-projects onto the table plane.
    table = (frame.segmentation == -1) & (frame.depth_m > 0)
    grid = pixel_grid(frame.camera.intrinsics)
    rows, cols = np.nonzero(table)
    pick = (rows > frame.depth_m.shape[0] * 0.6) & (np.abs(cols - frame.depth_m.shape[1] / 2) < 20)
    points = backproject_pixels(
        grid[rows[pick], cols[pick]], frame.depth_m[rows[pick], cols[pick]], frame.camera
    )
    assert np.median(np.abs(points[:, 2])) < 0.002
    # Camera frame convention: optical axis points at the table, image y points down in the world.
    rotation = frame.camera.extrinsics.base_from_camera[:3, :3]
    assert rotation[2, 2] < -0.3 and rotation[2, 1] < 0.0
    wrist = robot.observe().frames["wrist"]
    assert wrist.rgb.shape == (240, 320, 3)


def test_every_object_is_visible_in_builtin_scenes() -> None:
    from langmp.sim import get_scene

    for name in ("pick-and-place", "banana-plate-obstacle", "wipe-plate", "fruits"):
        robot = SimRobot(get_scene(name, seed=3))
        frame = robot.render("front")
        assert frame.segmentation is not None
        ids = set(np.unique(frame.segmentation).tolist())
        assert set(range(len(frame.segmentation_labels))) <= ids, name


def test_depth_and_segmentation_from_one_render_are_mujoco_s_own() -> None:
    """The frame reads segmentation from the render that gave depth; MuJoCo's renderer, in its
    depth mode and then in its segmentation mode (two renders), gives the same images."""
    import mujoco

    from langmp.sim import get_scene

    config = WorldConfig(cameras=(FRONT_CAMERA, WRIST_CAMERA))
    with SimRobot(get_scene("banana-plate-obstacle", seed=1), config=config) as robot:
        robot.move_to(np.array([0.45, 0.1, 0.25, 0.3, 0.0]), 1.0)
        model, data = robot.world.model, robot.world.data
        for camera in (FRONT_CAMERA, WRIST_CAMERA):
            frame = robot.render(camera.name)
            with mujoco.Renderer(model, camera.height_px, camera.width_px) as renderer:
                renderer.update_scene(data, camera=camera.name)
                renderer.enable_depth_rendering()
                depth_m = renderer.render()
                renderer.enable_segmentation_rendering()
                raw = renderer.render()
            depth_m[depth_m >= 0.999 * model.vis.map.zfar * model.stat.extent] = 0.0
            assert np.array_equal(frame.depth_m, depth_m)
            is_geom = raw[:, :, 1] == int(mujoco.mjtObj.mjOBJ_GEOM)
            objects = np.full(is_geom.shape, -1, dtype=np.int32)
            objects[is_geom] = robot.world.geom_object_ids[raw[:, :, 0][is_geom]]
            assert frame.segmentation is not None
            assert np.array_equal(frame.segmentation, objects)
            assert len(np.unique(objects)) >= 2  # an object is in view, not only background
