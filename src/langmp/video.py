"""Video of any run on any ``Robot``: record frames through the protocol's frame hook while it
moves; write mp4 (imageio-ffmpeg), GIF or PNG."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import imageio.v2 as imageio_v2
import imageio.v3 as iio
import numpy as np
from numpy.typing import NDArray

from langmp.robot import Robot

Image = NDArray[np.uint8]


def write_png(rgb: Image, path: str | Path) -> Path:
    """One frame as PNG."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    iio.imwrite(path, rgb)
    return path


def write_mp4(frames: list[Image], path: str | Path, fps: float = 30.0) -> Path:
    """H.264 mp4 through imageio-ffmpeg (bundled ffmpeg binary, nothing downloaded)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with imageio_v2.get_writer(path, fps=fps, codec="libx264", macro_block_size=8) as writer:
        for frame in frames:
            writer.append_data(frame)  # type: ignore[attr-defined]
    return path


def write_gif(frames: list[Image], path: str | Path, fps: float = 15.0) -> Path:
    """Looping GIF (Pillow)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    iio.imwrite(path, np.stack(frames), duration=1000.0 / fps, loop=0)
    return path


class VideoRecorder:
    """Collects RGB frames from ``robot`` every 1/``fps`` s of simulated time while attached."""

    def __init__(self, robot: Robot[Any], camera: str = "front", fps: float = 30.0) -> None:
        self.robot = robot
        self.camera = camera
        self.fps = fps
        self.frames: list[Image] = []

    def _grab(self, rgb: Image) -> None:
        self.frames.append(rgb)

    def __enter__(self) -> VideoRecorder:
        self._grab(self.robot.observe().frames[self.camera].rgb)
        self.robot.add_frame_listener(self._grab, camera=self.camera, every_s=1.0 / self.fps)
        return self

    def __exit__(self, *exc: object) -> None:
        self.robot.remove_frame_listener(self._grab)

    def save(self, path: str | Path) -> Path:
        """Write the frames; the suffix picks the format (.mp4 or .gif)."""
        path = Path(path)
        if path.suffix == ".gif":
            return write_gif(self.frames, path, min(self.fps, 25.0))
        return write_mp4(self.frames, path, self.fps)
