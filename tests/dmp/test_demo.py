"""``langmp dmp-demo`` writes the DMP family figure."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from langmp.cli.main import main


def test_dmp_demo_writes_a_png_of_all_five_dofs(tmp_path: Path) -> None:
    assert main(["dmp-demo", "--out", str(tmp_path)]) == 0
    image = np.asarray(Image.open(tmp_path / "dmp_family.png").convert("RGB"))
    assert image.shape[1] > 3 * image.shape[0]  # five DoF columns side by side
    assert image.std() > 10  # not a blank canvas
