"""Video of any run on any ``Robot``: record frames through the protocol's frame hook while it
moves; write mp4 (imageio-ffmpeg), GIF or PNG."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Final

import imageio.v2 as imageio_v2
import imageio.v3 as iio
import numpy as np
from numpy.typing import NDArray

from langmp.errors import InvalidInputError
from langmp.robot import Robot

Image = NDArray[np.uint8]
X264_SPEED: Final = ["-preset", "veryfast"]
"""x264's preset: half the default's encoding time for a run's short 320x240 video, at the same
size (about 65 kB for 13 s)."""


def write_png(rgb: Image, path: str | Path) -> Path:
    """One frame as PNG."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    iio.imwrite(path, rgb)
    return path


def partial_path(path: Path) -> Path:
    """Where a video is written before it is complete (same folder, so the rename is atomic)."""
    return path.with_name(f".{path.stem}.partial{path.suffix}")


def _publish(partial: Path, path: Path) -> Path:
    """fsync the finished file and move it into place: a reader sees all of it or none."""
    with partial.open("rb+") as handle:
        os.fsync(handle.fileno())
    os.replace(partial, path)
    return path


def write_mp4(frames: list[Image], path: str | Path, fps: float = 30.0) -> Path:
    """H.264 mp4 through imageio-ffmpeg (bundled ffmpeg binary, nothing downloaded), written
    atomically: a crash while encoding leaves no truncated ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = partial_path(path)
    with imageio_v2.get_writer(
        partial, fps=fps, codec="libx264", macro_block_size=8, ffmpeg_params=X264_SPEED
    ) as writer:
        for frame in frames:
            writer.append_data(frame)  # type: ignore[attr-defined]
    return _publish(partial, path)


def write_gif(frames: list[Image], path: str | Path, fps: float = 15.0) -> Path:
    """Looping GIF (Pillow), written atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = partial_path(path)
    iio.imwrite(partial, np.stack(frames), duration=1000.0 / fps, loop=0, extension=".gif")
    return _publish(partial, path)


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
        frames = self.robot.observe().frames
        if self.camera not in frames:
            raise InvalidInputError(
                f"no camera {self.camera!r} to record on this robot; cameras: {', '.join(frames)}"
            )
        self._grab(frames[self.camera].rgb)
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
