"""``langmp eval`` on real MuJoCo episodes with the rule-based planner: killed with SIGKILL and
resumed, the same results on 1 and 2 worker processes and on a local Ray instance, and the
report rendered by a real headless Chromium."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import pytest

from langmp.config.options import MethodOptions
from langmp.eval.harness import EvalSpec, run_eval
from langmp.methods.registry import parse_methods
from langmp.tasks.suite import select_tasks

SRC = Path(__file__).resolve().parents[2] / "src"
TIMES = ("episode_s", "worker_s")
ARGS = ["--methods", "rule-based", "--tasks", "banana-on-plate", "--trials", "2", "--fps", "2"]


def _spec(out: Path, **changes: Any) -> EvalSpec:
    return EvalSpec(
        select_tasks("banana-on-plate"),
        parse_methods("rule-based"),
        MethodOptions.parse(),
        trials=2,
        out=out,
        video_fps=2.0,
        **changes,
    )


def _lines(out: Path) -> list[dict[str, Any]]:
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    for row in rows:
        for key in TIMES:
            row.pop(key)
    return rows


def _eval(out: Path) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=str(SRC), MUJOCO_GL="egl")
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "langmp.cli.main",
            "eval",
            *ARGS,
            "--out",
            str(out),
            "--no-progress",
        ],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )


@pytest.fixture(scope="module")
def resumed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, str]:
    """One worker, SIGKILLed (with its worker process) once the first episode is recorded,
    then run again on the same --out."""
    out = tmp_path_factory.mktemp("killed") / "eval"
    first = _eval(out)
    results = out / "results.jsonl"
    deadline = time.monotonic() + 240
    while not (results.is_file() and results.read_text().count("\n") >= 1):
        assert first.poll() is None, first.communicate()[0]
        assert time.monotonic() < deadline, "no episode finished in 240 s"
        time.sleep(0.2)
    os.killpg(first.pid, signal.SIGKILL)
    first.wait()
    kept = results.read_text()
    second = _eval(out)
    text, _ = second.communicate(timeout=300)
    assert second.returncode == 0, text
    return out, kept, text


@pytest.fixture(scope="module")
def parallel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("parallel") / "eval"
    run_eval(_spec(out, workers=2))
    return out


def test_a_killed_eval_resumes_and_keeps_its_finished_episodes(
    resumed: tuple[Path, str, str],
) -> None:
    out, kept, text = resumed
    assert kept.count("\n") == 1
    assert (out / "results.jsonl").read_text().startswith(kept.split("\n")[0])
    assert "ran 1 episodes, skipped 1 finished earlier" in " ".join(text.split())
    rows = _lines(out)
    assert [(r["task"], r["method"], r["seed"]) for r in rows] == [
        ("banana-on-plate", "rule-based", 0),
        ("banana-on-plate", "rule-based", 1),
    ]
    for row in rows:
        folder = out / row["run_folder"]
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["finished"] and summary["success"] == row["success"]
        spec = json.loads((folder / "spec.json").read_text())
        assert (spec["task"], spec["method"], spec["seed"]) == (
            row["task"],
            "rule-based",
            row["seed"],
        )
        assert (folder / "video.mp4").stat().st_size > 0
    for name in (
        "table.md",
        "table.csv",
        "summary.json",
        "failures.png",
        "success.png",
        "report.html",
    ):
        assert (out / name).stat().st_size > 0


def test_the_same_results_on_one_and_two_workers(
    resumed: tuple[Path, str, str], parallel: Path
) -> None:
    assert _lines(parallel) == _lines(resumed[0])
    assert all(row["success"] for row in _lines(parallel))


def test_ray_backend_gives_the_results_of_the_process_backend(
    parallel: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("ray", reason="ray is not installed (pip install 'langmp[ray]')")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    out = tmp_path / "ray"
    outcome = run_eval(_spec(out, workers=2, backend="ray"))
    assert outcome.ran == 2 and not outcome.crashed
    assert _lines(out) == _lines(parallel)


def test_a_registered_method_runs_with_the_simulator_judge(tmp_path: Path) -> None:
    """A method registered from outside the harness, judged by ``--judge sim``."""
    from eval_records import RuleBasedJudged

    from langmp.methods.registry import register_method

    method = register_method(
        RuleBasedJudged("planner-sim-judged", "planner+judge", "", False, True)
    )
    spec = EvalSpec(
        select_tasks("banana-plate-obstacle"),
        (method,),
        MethodOptions.parse(judge="sim"),
        trials=1,
        out=tmp_path / "eval",
        video_fps=None,
    )
    outcome = run_eval(spec)
    assert outcome.ran == 1 and not outcome.crashed
    (row,) = _lines(spec.out)
    summary = json.loads((spec.out / row["run_folder"] / "summary.json").read_text())
    assert "scripted" in summary["judge"] and row["method"] == "planner-sim-judged"
    assert row["success"] is True
    statuses = {s["status"] for s in summary["subtasks"]}
    assert statuses == {"accepted"}, summary["subtasks"]
    assert "scripted" in (spec.out / "table.md").read_text()


def _chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        pytest.skip("Debian's chromium is not installed (apt-get install chromium; .ci/run does)")
    return found


def test_report_renders_its_table_and_thumbnails_in_chromium(parallel: Path) -> None:
    with tempfile.TemporaryDirectory() as profile:
        dom = subprocess.run(
            [
                _chromium(),
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--disable-component-update",
                "--no-first-run",
                f"--user-data-dir={profile}",
                "--virtual-time-budget=10000",
                "--dump-dom",
                (parallel / "report.html").as_uri(),
            ],
            capture_output=True,
            text=True,
            timeout=120,
        ).stdout
    assert 'data-thumbnails-loaded="2"' in dom, dom[-2000:]
    assert '<table class="results" id="results">' in dom
    assert "<td>banana-on-plate</td>" in dom and "<td>overall</td>" in dom
    assert dom.count('class="thumbnail"') == 2 and 'href="runs/rule-based/banana-on-plate/' in dom


def test_plot_draws_the_plots_an_eval_left_out_from_its_records(
    parallel: Path, tmp_path: Path
) -> None:
    """``langmp eval`` draws no plots by default; ``langmp plot`` draws each attempt's from its
    parameters and trajectories, and points the summary at it."""
    from langmp.cli.main import main

    copy = tmp_path / "eval"
    shutil.copytree(parallel / "runs", copy / "runs")
    summaries = sorted(copy.rglob("summary.json"))
    attempts = [
        a for s in summaries for t in json.loads(s.read_text())["subtasks"] for a in t["attempts"]
    ]
    assert attempts and all(a["plot"] is None for a in attempts)
    assert not list(copy.rglob("*.png"))
    assert main(["plot", str(copy)]) == 0
    for summary in summaries:
        for subtask in json.loads(summary.read_text())["subtasks"]:
            for attempt in subtask["attempts"]:
                plot = summary.parent / attempt["plot"]
                assert plot.stat().st_size > 10_000
                assert plot.stem == Path(attempt["trajectory"]).stem
    assert len(list(copy.rglob("*.png"))) == len(attempts)
    assert main(["plot", str(tmp_path / "nothing-here")]) == 2
