"""Videos are written atomically: a crash while encoding never leaves a truncated file."""

from __future__ import annotations

from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from langmp.video import partial_path, write_gif, write_mp4


def _frames(n: int) -> list[np.ndarray]:
    return [np.full((64, 80, 3), 10 * k % 255, dtype=np.uint8) for k in range(n)]


def test_a_failed_encode_leaves_the_earlier_video_whole(tmp_path: Path) -> None:
    path = tmp_path / "video.mp4"
    write_mp4(_frames(12), path, fps=12)
    before = path.read_bytes()
    broken = [*_frames(5), np.zeros((3, 3), dtype=np.uint8)]  # a frame ffmpeg cannot take
    with pytest.raises(Exception, match=r"(?i)shape|frame|dimension|image"):
        write_mp4(broken, path, fps=12)
    assert path.read_bytes() == before
    assert iio.improps(path).shape[0] >= 1  # still a readable video


def test_finished_videos_replace_their_partial_file(tmp_path: Path) -> None:
    mp4 = write_mp4(_frames(8), tmp_path / "video.mp4", fps=8)
    gif = write_gif(_frames(4), tmp_path / "clip.gif", fps=4)
    for path in (mp4, gif):
        assert path.stat().st_size > 0
        assert not partial_path(path).exists()
    assert iio.imread(gif, index=None).shape[0] == 4
