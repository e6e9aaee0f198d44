"""LMP-Adapt's options on the command line: bad ones exit 2 with a message and write nothing;
``--tasks moving,dynamic`` and ``--model-latency`` reach the episodes' policies."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from langmp.cli.eval import parse_eval_spec
from langmp.cli.main import EXIT_BAD_INPUT, main
from langmp.config.run import RunSpec
from langmp.eval.episode import EpisodeJob, episode_spec

CASES = [
    (["run", "--task", "banana-on-plate", "--model-latency", "2"], "goes with --adapt"),
    (["run", "--task", "banana-on-plate", "--adapt", "--model-latency", "soon"], "real"),
    (["run", "--task", "banana-on-plate", "--adapt", "--model-latency", "-1"], ">= 0"),
    (
        [
            "run",
            "--task",
            "banana-on-plate",
            "--adapt",
            "--method",
            "trajgen",
            "--model",
            "openai:x",
        ],
        "--adapt is LMP-Adapt",
    ),
    (["eval", "--tasks", "moving,flying", "--out", "OUT"], "unknown task(s) 'flying'"),
]


@pytest.mark.parametrize(("argv", "message"), CASES)
def test_bad_adapt_input_exits_2_with_a_message(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    argv = [str(out) if a == "OUT" else a for a in argv]
    if argv[0] == "run":
        argv = [*argv, "--out", str(out)]
    code = main(argv)
    text = " ".join(" ".join(capsys.readouterr()).split())
    assert code == EXIT_BAD_INPUT, text
    assert message in text and "Traceback" not in text, text
    assert not out.exists()


def test_eval_options_reach_the_adaptive_loop_and_the_episode_spec(tmp_path: Path) -> None:
    args = argparse.Namespace(
        tasks="moving,dynamic", methods="lmp-adapt-jf,lmp-jf", model="rule-based", judge="none",
        detector="sim", policy_server=None, time_limit=60.0, model_latency="3.0", trials=2,
        out=str(tmp_path), workers=1, backend="process", ray_address=None, no_video=True,
        fps=12.0, plots=False, orientation="euler", prompts="3",
    )  # fmt: skip
    spec = parse_eval_spec(args)
    assert len(spec.tasks) == 9 and [m.name for m in spec.methods] == ["lmp-adapt-jf", "lmp-jf"]
    adapt, plain = spec.methods
    job = EpisodeJob("apple-in-bowl-moving", adapt, 0, spec.options, tmp_path)
    run = episode_spec(job)
    loop = adapt.loop(run.policies, run.options)
    assert loop.name == "lmp-adapt" and plain.loop(run.policies, run.options).name == "lmp"
    saved = RunSpec.from_json(run.to_json())
    assert saved == run and saved.method == "lmp-adapt-jf" and saved.options.model_latency == 3.0
