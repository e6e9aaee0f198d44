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

from langmp.cli.main import EXIT_BAD_INPUT, EXIT_SUCCESS, EXIT_TASK_FAILED, main
from langmp.cli.resume import merge_recordings
from langmp.config import PolicySpec, RunSpec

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


def _spec(cwd: Path) -> str:
    policies = PolicySpec()
    return RunSpec(
        "pick up the cube", "pick-and-place", 0, policies, Path("run"), cwd=cwd
    ).to_json()


def _write(folder: Path, spec: str, summary: str) -> None:
    (folder / "spec.json").write_text(spec)
    (folder / "summary.json").write_text(summary)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: None, "no langmp run folder"),
        (lambda d: _write(d, "{not json", "{}"), "no langmp run folder"),
        (lambda d: _write(d, _spec(Path.cwd()), "{not json"), "no langmp run folder"),
        (lambda d: _write(d, '{"task": "x"}', "{}"), "not a run's spec"),
        (lambda d: _write(d, '{"instruction": 3}', "{}"), "not a run's spec"),
        (lambda d: _write(d, _spec(Path("/no/such/folder")), "{}"), "which is gone"),
    ],
)
def test_resume_needs_a_run_folder(
    make: object, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "run"
    folder.mkdir()
    make(folder)  # type: ignore[operator]
    here = Path.cwd()
    assert main(["run", "--resume", str(folder)]) == EXIT_BAD_INPUT
    assert Path.cwd() == here
    assert message in " ".join(capsys.readouterr().err.split())
    assert main(["run", TASK, "--resume", str(folder)]) == EXIT_BAD_INPUT
    assert "takes no instruction" in " ".join(capsys.readouterr().err.split())


def test_a_killed_run_resumes_to_success(tmp_path: Path) -> None:
    """SIGKILL after the first subtask, then ``--resume``: the run ends as an unbroken one."""
    out = tmp_path / "run"
    argv = [sys.executable, "-m", "langmp.cli.main", "run", "put the banana on the plate"]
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
        [sys.executable, "-m", "langmp.cli.main", "run", "--resume", str(out)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert resumed.returncode == EXIT_SUCCESS, resumed.stdout + resumed.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["finished"]
    assert [s["status"] for s in summary["subtasks"]] == ["unjudged", "unjudged"]


def _call(call_id: str, request_hash: str, answer: str) -> list[dict[str, object]]:
    return [
        {"event": "request", "call_id": call_id, "request_hash": request_hash, "request": {}},
        {"event": "response", "call_id": call_id, "request_hash": request_hash, "raw_text": answer},
    ]


def test_merged_recordings_keep_every_answered_call() -> None:
    """A resumed run's transcript repeats what it replayed and adds new calls; a divergent one
    may replay only part of the recording. Nothing recorded is lost either way."""
    recorded = [*_call("1", "a", "A"), *_call("2", "b", "B"), *_call("3", "a", "A2")]
    partial = _call("1", "a", "A")  # killed after replaying one call
    assert merge_recordings(recorded, partial) == recorded
    grown = [*_call("1", "a", "A"), *_call("2", "b", "B"), *_call("3", "a", "A2")]
    grown += [*_call("4", "c", "C"), *_call("5", "a", "A3")]  # new calls, one repeating "a"
    merged = merge_recordings(recorded, grown)
    answers = [e["raw_text"] for e in merged if e["event"] == "response"]
    assert answers == ["A", "B", "A2", "C", "A3"]
    unanswered = [{"event": "request", "call_id": "9", "request_hash": "z", "request": {}}]
    assert merge_recordings([], unanswered) == []
