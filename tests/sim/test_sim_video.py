"""Video writers work end to end; robots release their GL contexts."""

from __future__ import annotations

from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from langmp.errors import RendererClosedError
from langmp.sim import SceneSpec, SimRobot, VideoRecorder, write_png


def test_robot_close_is_idempotent_and_a_context_manager() -> None:
    with SimRobot(SceneSpec(objects=())) as robot:
        assert robot.render("front").rgb.shape == (240, 320, 3)
    with pytest.raises(RendererClosedError, match="closed"):
        robot.render("front")
    robot.close()  # again: nothing to do
    robot.hold(0.1)  # physics still runs without cameras


def test_video_mp4_gif_png(tmp_path: Path) -> None:
    robot = SimRobot(SceneSpec(objects=()))
    with VideoRecorder(robot, fps=20) as video:
        robot.move_to(robot.commanded_pose() + np.array([0.1, 0.1, -0.1, 0.0, 0.0]), 1.0)
    assert len(video.frames) >= 20
    assert not np.array_equal(video.frames[0], video.frames[-1])
    recorded = len(video.frames)
    robot.move_to(robot.commanded_pose() + np.array([-0.1, 0.0, 0.1, 0.0, 0.0]), 1.0)
    assert len(video.frames) == recorded  # detached on exit
    mp4 = video.save(tmp_path / "run.mp4")
    gif = video.save(tmp_path / "run.gif")
    png = write_png(video.frames[-1], tmp_path / "last.png")
    assert mp4.stat().st_size > 1000 and gif.stat().st_size > 1000
    assert iio.imread(png).shape == (240, 320, 3)
