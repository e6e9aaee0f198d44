"""``langmp eval --orientation quaternion`` once wrote "quaternion" in table.md while every
episode ran Euler (its options were rebuilt positionally and dropped the field). ``--prompts``
travels the same way."""

from __future__ import annotations

import json
from pathlib import Path

from langmp.cli.main import main


def test_the_orientation_and_the_prompt_set_reach_every_episode(tmp_path: Path) -> None:
    out = tmp_path / "eval"
    code = main(
        ["eval", "--methods", "rule-based", "--tasks", "banana-on-plate,move-pan-left",
         "--trials", "1", "--orientation", "quaternion", "--prompts", "2", "--no-video",
         "--no-progress",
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
        assert spec["options"]["prompts"] == 2 and spec["policies"]["prompts"] == 2, path
    table = (out / "table.md").read_text()
    assert "orientation: quaternion" in table
    assert "prompts: set 2 (decomposer v2, generator v1, judge v1, grounding v1)" in table
