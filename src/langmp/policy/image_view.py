"""The camera image as the generator sees it: optionally marked with the base frame's axes and a
metric grid on the table, and resized.

A model reading a photo of the table must otherwise guess where x and y point and how far a
centimeter is; the overlay draws both, projected through the camera that took the image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from langmp.camera import CameraModel, project_points
from langmp.errors import InvalidInputError
from langmp.robot import RobotDescription

AXIS_LENGTH_M = 0.2
AXIS_COLORS = {"x": (230, 30, 30), "y": (30, 200, 30), "z": (40, 80, 255)}
GRID_COLOR = (255, 255, 255)
MAX_WIDTH_PX = 2048


@dataclass(frozen=True)
class ImageView:
    """How the image reaches the generator: ``overlay`` draws the axes and a grid every
    ``grid_m`` meters on the table top; ``width_px`` resizes it (aspect kept), None keeps the
    camera's resolution."""

    overlay: bool = False
    grid_m: float = 0.1
    width_px: int | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.grid_m) and 0.02 <= self.grid_m <= 0.5):
            raise InvalidInputError(f"grid_m must be in [0.02, 0.5] m, got {self.grid_m}")
        if self.width_px is not None and not 64 <= self.width_px <= MAX_WIDTH_PX:
            raise InvalidInputError(
                f"image width must be 64..{MAX_WIDTH_PX} px, got {self.width_px}"
            )

    @property
    def plain(self) -> bool:
        """The camera's own image, as the paper sends it."""
        return not self.overlay and self.width_px is None

    def describe(self) -> str:
        """For the summary and the image's label in the transcript."""
        parts = [
            f"overlay: base axes (x red, y green, z blue, {AXIS_LENGTH_M:g} m) and a "
            f"{self.grid_m:g} m grid on the table"
            if self.overlay
            else "no overlay"
        ]
        parts.append("camera resolution" if self.width_px is None else f"{self.width_px} px wide")
        return ", ".join(parts)


def _segment(
    draw: ImageDraw.ImageDraw,
    a_m: NDArray[np.float64],
    b_m: NDArray[np.float64],
    camera: CameraModel,
    color: tuple[int, int, int],
    width: int,
) -> None:
    pixels, depth = project_points(np.linspace(a_m, b_m, 24), camera)
    visible = depth > 0
    if np.count_nonzero(visible) >= 2:
        draw.line([tuple(p) for p in pixels[visible]], fill=color, width=width)


def draw_overlay(
    rgb: NDArray[np.uint8], camera: CameraModel, robot: RobotDescription, grid_m: float
) -> NDArray[np.uint8]:
    """``rgb`` with the table grid (every ``grid_m``, on the table top) and the base axes."""
    image = Image.fromarray(np.ascontiguousarray(rgb))
    draw = ImageDraw.Draw(image)
    z = robot.table_height_m
    center = np.asarray(robot.table_center_xy_m)
    half = 0.5 * np.asarray(robot.table_size_xy_m)
    low, high = center - half, center + half
    for x in np.arange(math.ceil(low[0] / grid_m), math.floor(high[0] / grid_m) + 1) * grid_m:
        _segment(draw, np.array([x, low[1], z]), np.array([x, high[1], z]), camera, GRID_COLOR, 1)
    for y in np.arange(math.ceil(low[1] / grid_m), math.floor(high[1] / grid_m) + 1) * grid_m:
        _segment(draw, np.array([low[0], y, z]), np.array([high[0], y, z]), camera, GRID_COLOR, 1)
    origin = np.array([0.0, 0.0, z])
    for axis, (name, color) in enumerate(AXIS_COLORS.items()):
        tip = origin.copy()
        tip[axis] += AXIS_LENGTH_M
        _segment(draw, origin, tip, camera, color, 3)
        pixel, depth = project_points(tip[None], camera)
        if depth[0] > 0:
            draw.text((float(pixel[0, 0]) + 3, float(pixel[0, 1]) - 3), name, fill=color)
    return np.asarray(image, dtype=np.uint8)


def prepare_image(
    rgb: NDArray[np.uint8], camera: CameraModel | None, robot: RobotDescription, view: ImageView
) -> NDArray[np.uint8]:
    """The image the generator is sent under ``view`` (an overlay needs the ``camera``)."""
    out = rgb
    if view.overlay:
        if camera is None:
            raise InvalidInputError("the image overlay needs the camera that took the image")
        out = draw_overlay(rgb, camera, robot, view.grid_m)
    if view.width_px is not None and view.width_px != out.shape[1]:
        height = max(1, round(out.shape[0] * view.width_px / out.shape[1]))
        resized = Image.fromarray(out).resize((view.width_px, height), Image.Resampling.LANCZOS)
        out = np.asarray(resized, dtype=np.uint8)
    return out


def _image_direction(du_px: float, dv_px: float) -> str:
    if abs(du_px) >= abs(dv_px):
        return "right" if du_px > 0 else "left"
    return "down" if dv_px > 0 else "up"


def describe_camera_axes(camera: CameraModel, robot: RobotDescription) -> str:
    """Which way the base axes run in this camera's image: a camera facing the robot shows the
    robot's left on the image's right, which a model otherwise gets backwards."""
    x, y = robot.table_center_xy_m
    z = robot.table_height_m
    pixels, _ = project_points(np.array([[x, y, z], [x + 0.1, y, z], [x, y + 0.1, z]]), camera)
    along_x, along_y = pixels[1] - pixels[0], pixels[2] - pixels[0]
    facing = "faces the robot" if along_x[1] > 0 else "looks from behind the robot"
    return (
        f"the camera {facing}: the robot's left (+y) points {_image_direction(*along_y)} in the "
        f"image and forward (+x, away from the robot) points {_image_direction(*along_x)}"
    )
