"""The image the generator is sent: the camera's axes stated in words, and on request the base
frame's axes and a table grid drawn through the real camera, and a chosen resolution."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from PIL import Image
from scenes import banana_scene
from vlm_servers import Step, VLMServer, images_sent, texts_sent

from langmp.camera import RGBDFrame, project_points
from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP
from langmp.errors import InvalidInputError
from langmp.models import RetryPolicy, load_model
from langmp.policy.generator import GenerationRequest
from langmp.policy.image_view import (
    AXIS_COLORS,
    ImageView,
    describe_camera_axes,
    draw_overlay,
    prepare_image,
)
from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
from langmp.policy.subtask import parse_and_validate
from langmp.policy.vlm_generator import VLMGenerator
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene

ROBOT = TABLETOP_DESCRIPTION


@pytest.fixture(scope="module")
def frame() -> RGBDFrame:
    return SimRobot(get_scene("pick-and-place", 0)).observe().frames["front"]


def test_the_front_camera_faces_the_robot(frame: RGBDFrame) -> None:
    text = describe_camera_axes(frame.camera, ROBOT)
    assert text == (
        "the camera faces the robot: the robot's left (+y) points right in the image and "
        "forward (+x, away from the robot) points down"
    )


def test_the_overlay_draws_the_axes_where_the_camera_sees_them(frame: RGBDFrame) -> None:
    drawn = draw_overlay(frame.rgb, frame.camera, ROBOT, 0.1)
    assert drawn.shape == frame.rgb.shape and not np.array_equal(drawn, frame.rgb)
    # the +y axis: its midpoint, as the camera projects it, is painted green
    ((u, v),), _ = project_points(np.array([[0.0, 0.1, 0.0]]), frame.camera)
    patch = drawn[int(v) - 1 : int(v) + 2, int(u) - 1 : int(u) + 2].reshape(-1, 3)
    assert any(tuple(p) == AXIS_COLORS["y"] for p in patch)
    # a grid line on the table (x = 0.5 m) is white where it projects, away from any object
    ((gu, gv),), _ = project_points(np.array([[0.5, -0.4, 0.0]]), frame.camera)
    column = drawn[int(gv) - 2 : int(gv) + 3, int(gu)].reshape(-1, 3)
    assert any(tuple(p) == (255, 255, 255) for p in column)


def test_resolution_and_bad_views(frame: RGBDFrame) -> None:
    wide = prepare_image(frame.rgb, frame.camera, ROBOT, ImageView(width_px=640))
    assert wide.shape == (480, 640, 3)
    with pytest.raises(InvalidInputError, match="needs the camera"):
        prepare_image(frame.rgb, None, ROBOT, ImageView(overlay=True))
    with pytest.raises(InvalidInputError, match=r"64\.\.2048 px"):
        ImageView(width_px=10)


def test_the_generator_sends_the_view_and_says_so(frame: RGBDFrame) -> None:
    reply: dict[str, object] = {"reasoning": "r", "dz_m": 0.1, "dyaw_rad": 0.0, "duration_s": 3.0}
    for dof in CARTESIAN_DOFS:
        reply[f"{dof}_weights"] = [0.0] * CartesianDMP().n_basis
    state = banana_scene()
    request = GenerationRequest(
        parse_and_validate("GRASP(banana)", state),
        "pick up the banana",
        state,
        "scene",
        "grounding",
        frame.rgb,
        camera=frame.camera,
    )
    fast = RetryPolicy(max_attempts=1, request_timeout_s=3.0, total_timeout_s=6.0)
    with VLMServer() as server:
        server.script(Step(json.dumps(reply)))
        with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=fast) as model:
            view = ImageView(overlay=True, width_px=480)
            VLMGenerator(model, image_view=view).generate(request)
        (received,) = server.received
    text = "\n".join(texts_sent(received))
    assert "the robot's left (+y) points right in the image" in text
    assert "overlay: base axes (x red, y green, z blue, 0.2 m) and a 0.1 m grid" in text
    ((_, data),) = images_sent(received)
    assert Image.open(io.BytesIO(data)).size == (480, 360)
