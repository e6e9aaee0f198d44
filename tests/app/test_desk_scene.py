"""``--scene calvin-desk``: the chains' desk in ``langmp run``, judged by its tasks' oracles."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from langmp.cli.main import EXIT_UNCHECKED, main
from langmp.run.scenes import DESK_SCENE, is_builtin, load_scene, scene_checker
from langmp.tasks.desk import DESK_TASKS
from langmp.tasks.desk_scene import SCENE_NAME, desk_scene


def test_the_desk_is_a_builtin_scene_drawn_from_the_seed() -> None:
    assert DESK_SCENE == SCENE_NAME and is_builtin(DESK_SCENE)
    assert load_scene(DESK_SCENE, 3) == desk_scene(3) != desk_scene(4)
    assert scene_checker(DESK_SCENE, "  Open the   drawer ") is not None
    assert scene_checker(DESK_SCENE, "juggle the blocks") is None
    assert scene_checker(DESK_SCENE, "turn on the led") is not None
    assert all(scene_checker(DESK_SCENE, t.instruction) is not None for t in DESK_TASKS)


def test_scenes_lists_the_desk(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenes"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "calvin-desk" in text and "red block" in text


@pytest.mark.slow
def test_langmp_run_opens_the_drawer_and_an_unknown_task_is_unchecked(tmp_path: Path) -> None:
    out = tmp_path / "drawer"
    assert (
        main(["run", "open the drawer", "--scene", DESK_SCENE, "--out", str(out), "--no-plots"])
        == 0
    )
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert summary["success"] is True and "drawer opened" in summary["check"]
    other = tmp_path / "other"
    code = main(
        ["run", "pick up the red block", "--scene", DESK_SCENE, "--out", str(other), "--no-plots"]
    )
    assert code == EXIT_UNCHECKED
