"""``langmp eval``, ``langmp tasks`` and ``langmp run --task``: bad input exits 2 with a
message and runs nothing; a torn results line is dropped, not fatal."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from eval_records import episode_record

from langmp.cli.main import main
from langmp.eval.results import ResultsFile, read_results


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv)
    captured = capsys.readouterr()
    text = captured.out + captured.err
    assert "Traceback" not in text
    return code, " ".join(text.split())


def test_tasks_lists_every_task_with_its_tags_scene_and_checker(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, text = _run(["tasks"], capsys)
    assert code == 0 and "31 Table I tasks and 9 reactive tasks" in text
    assert "25 chain tasks" in text and "open_drawer: 'open the drawer'" in text
    for word in ("banana-plate-obstacle", "obstacle awareness", "wipe-plate", "12 cm"):
        assert word in text


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--methods", "lmp,octo"], "unknown method 'octo'"),
        (["--methods", "trajgen"], "needs a model"),
        (["--methods", "lmp-jf"], "needs a model"),
        (["--methods", "lmp", "--model", "openai:gpt-5"], "refines from a judge"),
        (["--methods", "lmp", "--model", "openai:gpt-5", "--judge", "oracle"], "--judge"),
        (["--tasks", "laundry"], "unknown task(s) 'laundry'"),
        (["--trials", "0"], "--trials must be in 1..1000"),
        (["--workers", "0"], "--workers must be at least 1"),
        (["--ray-address", "ray://head:10001"], "--ray-address needs --backend ray"),
        (["--methods", "lmp-jf", "--model", "nope:x"], "unknown model provider"),
        (["--methods", "lmp-jf", "--model", "manual:-", "--workers", "2"], "console"),
    ],
)
def test_bad_eval_input_exits_2_and_runs_nothing(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, text = _run(["eval", *argv, "--out", str(tmp_path / "eval")], capsys)
    assert code == 2, text
    assert message in text
    assert not (tmp_path / "eval" / "results.jsonl").exists()


def test_a_rerun_with_other_settings_is_refused(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "eval"
    out.mkdir()
    settings = {"model": "openai:gpt-5", "judge": "none", "detector": "sim", "video_fps": None}
    (out / "eval.json").write_text(json.dumps(settings))
    code, text = _run(["eval", "--no-video", "--out", str(out)], capsys)
    assert code == 2 and "model 'openai:gpt-5' (now None)" in text


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "put the cube on the plate", "--task", "banana-on-plate"], "an instruction"),
        (["run", "--task", "banana-on-plate", "--scene", "wipe-plate"], "--scene"),
        (["run", "--task", "laundry"], "unknown task 'laundry'"),
    ],
)
def test_run_task_is_exclusive_with_an_instruction_and_a_scene(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, text = _run([*argv, "--out", str(tmp_path / "run")], capsys)
    assert code == 2 and message in text
    assert not (tmp_path / "run").exists()


def test_run_task_runs_one_episode_judged_by_its_checker(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "run"
    code, text = _run(
        ["run", "--task", "banana-on-plate", "--seed", "1", "--no-video", "--out", str(out)], capsys
    )
    assert code == 0, text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["task"] == "put the banana on the plate" and summary["seed"] == 1
    assert summary["success"] is True and "rests on the plate" in summary["check"]


def test_a_torn_last_line_is_dropped_and_the_file_stays_appendable(tmp_path: Path) -> None:
    path = tmp_path / "results.jsonl"
    whole = episode_record("banana-on-plate", "rule-based", 0, True, 0)
    path.write_text(json.dumps(whole.to_json()) + "\n" + '{"task": "wipe-pl')
    results = ResultsFile(path)
    assert ("banana-on-plate", "rule-based", 0) in results
    results.add(episode_record("wipe-plate", "rule-based", 0, False, 0))
    results.close()
    assert [(r.task, r.success) for r in read_results(path)] == [
        ("banana-on-plate", True),
        ("wipe-plate", False),
    ]
