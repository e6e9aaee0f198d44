"""``langmp run`` and ``langmp scenes``: exit codes, clear errors, no tracebacks."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from langmp.cli import main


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


def test_default_run_succeeds_and_exit_code_reflects_it(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "run"
    code, text = _run(
        ["run", "put the banana on the plate", "--no-video", "--out", str(out)], capsys
    )
    assert code == 0, text
    assert "rule-based planner" in text and "GRASP(banana)" in text and "success" in text
    assert json.loads((out / "summary.json").read_text())["success"] is True
    code, text = _run(
        ["run", "put the plate on the banana", "--no-video", "--out", str(out)], capsys
    )
    assert code == 1, text
