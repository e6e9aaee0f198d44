"""``langmp run`` and ``langmp scenes``: exit codes, clear errors, no tracebacks."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from langmp.cli.main import EXIT_UNCHECKED, main
from records_check import decisions


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv)
    captured = capsys.readouterr()
    text = captured.out + captured.err
    assert "Traceback" not in text
    return code, " ".join(text.split())


def test_scenes_lists_the_builtin_scenes(capsys: pytest.CaptureFixture[str]) -> None:
    code, text = _run(["scenes"], capsys)
    assert code == 0
    for name in ("pick-and-place", "wipe-plate", "put the banana on the plate"):
        assert name in text or name[:15] in text


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "dance a little"], "cannot understand"),
        (["run", "   "], "empty"),
        (["run", "put the banana on the plate", "--scene", "mars"], "unknown scene"),
        (["run", "put the banana on the plate", "--judge", "oracle"], "--judge"),
        (
            ["run", "put the banana on the plate", "--decomposer", "openai:gpt-5.2"],
            "OPENAI_API_KEY",
        ),
        (
            ["run", "put the banana on the plate", "--generator", "nope:model"],
            "unknown model provider",
        ),
        (["run", "put the banana on the plate", "--decomposer", "builtin"], "provider:model"),
        (["run", "put the banana on the plate", "--detector", "yolo"], "--detector"),
        (
            ["run", "put the banana on the plate", "--detector", "vlm:nope:model"],
            "unknown model provider",
        ),
    ],
)
def test_bad_input_is_a_clear_message_and_exit_2(
    argv: list[str],
    message: str,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    code, text = _run([*argv, "--out", str(tmp_path / "run")], capsys)
    assert code == 2
    assert message in text


def test_bad_scene_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "scene.json"
    bad.write_text('{"objects": [{"name": "x"}]}')
    code, text = _run(["run", "pick up the x", "--scene", str(bad)], capsys)
    assert code == 2 and "not a valid scene" in text


def test_default_run_succeeds_and_a_used_run_folder_needs_overwrite(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "run"
    code, text = _run(
        ["run", "put the banana on the plate", "--no-video", "--out", str(out)], capsys
    )
    assert code == 0, text
    assert "rule-based planner" in text and "GRASP(banana)" in text and "success" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["ablation"] == "J/F"
    assert summary["detector"].startswith("sim ")
    # judge-free: the subtasks ran, nothing accepted them as a judge would
    assert [s["status"] for s in summary["subtasks"]] == ["unjudged", "unjudged"]
    first_run = sorted(p.name for p in (out / "attempts").iterdir())
    assert any("PLACE-banana-TO-plate" in name for name in first_run)
    (out / "notes.txt").write_text("mine")

    again = ["run", "put the plate on the banana", "--no-video", "--out", str(out)]
    code, text = _run(again, capsys)
    assert code == 2 and "already exists and is not empty" in text and out.name in text
    assert "--overwrite" in text
    assert sorted(p.name for p in (out / "attempts").iterdir()) == first_run  # untouched

    code, text = _run([*again, "--overwrite"], capsys)
    assert code == 1, text  # the plate is too wide to grasp
    assert (out / "notes.txt").read_text() == "mine"  # not langmp's: kept
    assert not any("banana-TO-plate" in p.name for p in (out / "attempts").iterdir())
    scenes = (out / "scenes.md").read_text()
    assert "put the plate on the banana" in scenes and "put the banana on the plate" not in scenes
    tasks = {d["task"] for d in decisions(out) if d["role"] == "decomposer"}
    assert tasks == {"put the plate on the banana"}
    assert json.loads((out / "summary.json").read_text())["task"] == "put the plate on the banana"


def test_a_scene_without_a_checker_finishes_with_exit_3(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """Exit 0 only when a checker passed; an empty --judge is the judge-free ablation."""
    scene = tmp_path / "mine.json"
    scene.write_text(
        json.dumps(
            {
                "name": "mine",
                "objects": [
                    {"name": "cube", "kind": "cube", "xy_m": [0.5, 0.12]},
                    {"name": "plate", "kind": "plate", "xy_m": [0.45, -0.15]},
                ],
            }
        )
    )
    out = tmp_path / "run"
    argv = ["run", "put the cube on the plate", "--scene", str(scene), "--judge", ""]
    code, text = _run([*argv, "--no-video", "--out", str(out)], capsys)
    assert code == EXIT_UNCHECKED == 3, text
    assert "finished, unchecked" in text and "no checker" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["finished"] and summary["success"] is None and summary["error"] is None
    assert summary["ablation"] == "J/F" and summary["judge"] == "none (J/F)"


def test_help_lists_the_exit_codes(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stopped:
        main(["run", "--help"])
    assert stopped.value.code == 0
    text = capsys.readouterr().out
    assert "exit codes:" in text
    assert "3  finished, but the scene has no checker" in text
    assert "--detector" in text and "--overwrite" in text
