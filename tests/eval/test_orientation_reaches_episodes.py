"""``langmp eval --orientation quaternion`` once wrote "quaternion" in table.md while every
episode ran Euler (its options were rebuilt positionally and dropped the field)."""

from __future__ import annotations

import json
from pathlib import Path

from langmp.cli.main import main


def test_the_orientation_reaches_every_episode(tmp_path: Path) -> None:
    out = tmp_path / "eval"
    code = main(
        ["eval", "--methods", "rule-based", "--tasks", "banana-on-plate,move-pan-left",
         "--trials", "1", "--orientation", "quaternion", "--no-video", "--no-progress",
         "--out", str(out)]
    )  # fmt: skip
    assert code in (0, 1)
    summaries = sorted(out.glob("runs/*/*/seed-*/summary.json"))
    assert len(summaries) == 2
    for path in summaries:
        assert json.loads(path.read_text())["orientation"] == "quaternion", path
        spec = json.loads((path.parent / "spec.json").read_text())
        assert spec["policies"]["orientation"] == "quaternion", path
        assert spec["options"]["orientation"] == "quaternion", path
    assert "orientation: quaternion" in (out / "table.md").read_text()
