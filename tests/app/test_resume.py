"""``langmp run --resume DIR``: a run that stopped continues where it was, and the model calls
it already made are answered from its transcript, not asked again."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from vlm_servers import Step, VLMServer

from langmp.app.cli import EXIT_BAD_INPUT, EXIT_SUCCESS, EXIT_TASK_FAILED, main

TASK = "put the cube on the plate"


def _subtask(text: str) -> Step:
    return Step(json.dumps({"reasoning": "next step", "subtask": text}))


def test_a_stopped_run_resumes_without_asking_again(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "run"
    with VLMServer() as server:
        # The first try: one subtask, then the provider refuses (a 400 is not retried).
        server.script(_subtask("GRASP(box)"), Step(status=400, text="quota exceeded"))
        model = f"openai-compatible:{server.url}/v1#test-vlm"
        argv = ["run", TASK, "--scene", "pick-and-place", "--decomposer", model]
        code = main([*argv, "--no-video", "--out", "run"])
        first = json.loads((out / "summary.json").read_text())
        assert code == EXIT_TASK_FAILED, capsys.readouterr()
        assert first["error"] and [s["status"] for s in first["subtasks"]] == ["unjudged"]
        asked_first = len(server.received)
        # The resumed try: the first answer comes from the transcript; only the rest is asked.
        server.script(_subtask("PLACE(box) TO (plate)"), _subtask("done"))
        code = main(["run", "--resume", str(out)])
        text = capsys.readouterr().out
        assert code == EXIT_SUCCESS, text
        assert len(server.received) - asked_first == 2
        assert server.remaining_steps() == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["error"] is None
    assert summary["replayed_calls"] == 1
    assert [s["subtask"] for s in summary["subtasks"]] == ["GRASP(box)", "PLACE(box) TO (plate)"]
    assert summary["command"] == [*argv, "--no-video", "--out", "run"]
    responses = [
        json.loads(line)
        for line in (out / "transcript.jsonl").read_text().splitlines()
        if '"event": "response"' in line
    ]
    assert len(responses) == 3  # the replayed call is on the record again, then the new ones
    assert "resuming" in text
    code = main(["run", "--resume", str(out)])
    assert code == EXIT_BAD_INPUT and "finished" in " ".join(capsys.readouterr().err.split())


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: None, "no langmp run folder"),
        (lambda d: (d / "summary.json").write_text("{not json"), "no langmp run folder"),
        (lambda d: (d / "summary.json").write_text('{"task": "x"}'), "no langmp run folder"),
    ],
)
def test_resume_needs_a_run_folder(
    make: object, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "run"
    folder.mkdir()
    make(folder)  # type: ignore[operator]
    assert main(["run", "--resume", str(folder)]) == EXIT_BAD_INPUT
    assert message in " ".join(capsys.readouterr().err.split())
    assert main(["run", TASK, "--resume", str(folder)]) == EXIT_BAD_INPUT
    assert "takes no instruction" in " ".join(capsys.readouterr().err.split())


def test_a_killed_run_resumes_to_success(tmp_path: Path) -> None:
    """SIGKILL after the first subtask, then ``--resume``: the run ends as an unbroken one."""
    out = tmp_path / "run"
    argv = [sys.executable, "-m", "langmp.app.cli", "run", "put the banana on the plate"]
    env = {**os.environ, "MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "egl"}
    process = subprocess.Popen(
        [*argv, "--no-video", "--out", str(out)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline:
            try:
                summary = json.loads((out / "summary.json").read_text())
            except (OSError, ValueError):
                summary = {}
            if any(s["status"] == "unjudged" for s in summary.get("subtasks", [])):
                break
            time.sleep(0.05)
        process.send_signal(signal.SIGKILL)
    finally:
        process.wait(30)
    killed = json.loads((out / "summary.json").read_text())
    assert not killed["finished"] and killed["success"] is None
    resumed = subprocess.run(
        [sys.executable, "-m", "langmp.app.cli", "run", "--resume", str(out)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert resumed.returncode == EXIT_SUCCESS, resumed.stdout + resumed.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["finished"]
    assert [s["status"] for s in summary["subtasks"]] == ["unjudged", "unjudged"]
