"""Every bad ``langmp run`` input: a clear message, exit 2, no traceback, and nothing written.

Each case runs the real command line up to the point where it refuses; none of them may create
the run folder, and a refused ``--overwrite`` run must leave the earlier run as it was.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from langmp.cli.main import EXIT_BAD_INPUT, main

TASK = "put the banana on the plate"


def _scene(tmp_path: Path, objects: object, name: str = "scene.json") -> str:
    path = tmp_path / name
    path.write_text(json.dumps({"name": "mine", "objects": objects}))
    return str(path)


def _cases(tmp_path: Path) -> list[tuple[list[str], str]]:
    cube = {"name": "cube", "kind": "cube", "xy_m": [0.5, 0.1]}
    plate = {"name": "plate", "kind": "plate", "xy_m": [0.45, -0.15]}
    garbage = tmp_path / "garbage.jsonl"
    garbage.write_bytes(bytes(range(256)) * 4)
    unanswered = tmp_path / "unanswered.jsonl"
    unanswered.write_text('{"event": "request", "call_id": "1", "request_hash": "x"}\n')
    other_task = tmp_path / "other-task.jsonl"
    request = {"messages": [{"role": "user", "parts": [{"text": "wipe the plate"}]}]}
    other_task.write_text(
        json.dumps({"event": "request", "call_id": "1", "request_hash": "h", "request": request})
        + "\n"
        + json.dumps({"event": "response", "call_id": "1", "request_hash": "h", "raw_text": "{}"})
        + "\n"
    )
    not_json = tmp_path / "bad.json"
    not_json.write_text("{objects: [")
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    return [
        (["run", "dance a little"], "cannot understand"),
        (["run", ""], "empty"),
        (["run", "   "], "empty"),
        (["run", "把香蕉放在盘子上"], "English"),
        (["run", "put the banana " * 8000], "characters"),
        (["run", "put the banana\x1b[31m on the plate"], "control characters"),
        (["run", "put the banana\non the plate"], "control characters"),
        (["run", "put the banana\x07 on the plate"], "control characters"),
        (["run", "put the unicorn on the plate"], "unicorn"),
        (["run", "put the banana on the unicorn"], "unicorn"),
        (["run", "dance a little", "--decomposer-free"], "cannot understand"),
        (["run", TASK, "--scene", "mars"], "unknown scene"),
        (["run", TASK, "--scene", str(tmp_path)], "is a directory"),
        (["run", TASK, "--scene", str(tmp_path / "missing.json")], "does not exist"),
        (["run", TASK, "--scene", str(not_json)], "not valid JSON"),
        (["run", TASK, "--scene", _scene(tmp_path, None, "none.json")], '"objects" list'),
        (["run", TASK, "--scene", _scene(tmp_path, [], "empty.json")], "no objects"),
        (["run", TASK, "--scene", _scene(tmp_path, [{"name": "x"}], "k.json")], "'kind'"),
        (
            ["run", TASK, "--scene", _scene(tmp_path, [{"name": "x", "kind": "yeti"}], "y.json")],
            "unknown object kind",
        ),
        (
            ["run", TASK, "--scene", _scene(tmp_path, [{**cube, "mass_kg": -5}], "m.json")],
            "mass_kg",
        ),
        (
            ["run", TASK, "--scene", _scene(tmp_path, [{**cube, "mass_kg": "heavy"}], "h.json")],
            "mass_kg",
        ),
        (
            ["run", TASK, "--scene", _scene(tmp_path, [{**cube, "xy_m": [5, 5]}], "far.json")],
            "outside the reachable",
        ),
        (
            ["run", TASK, "--scene", _scene(tmp_path, [{**cube, "xy_m": [1e9, 0]}], "e.json")],
            "outside the reachable",
        ),
        (
            ["run", TASK, "--scene", _scene(tmp_path, [{**cube, "xy_m": [0.5]}], "short.json")],
            "xy_m",
        ),
        (
            ["run", TASK, "--scene", _scene(tmp_path, [{**cube, "yaw_rad": "x"}], "yaw.json")],
            "yaw_rad",
        ),
        (
            ["run", TASK, "--scene", _scene(tmp_path, [{**cube, "size_m": [0.1, -1, 0.1]}])],
            "size_m",
        ),
        (
            ["run", TASK, "--scene", _scene(tmp_path, [{**cube, "colour": "red"}], "u.json")],
            "unknown fields",
        ),
        (
            ["run", TASK, "--scene", _scene(tmp_path, [cube, {**cube}], "dup.json")],
            "unique",
        ),
        (
            [
                "run",
                "put the cube on the plate",
                "--scene",
                _scene(tmp_path, [cube, {**plate, "xy_m": [0.5, 0.12]}], "overlap.json"),
            ],
            "overlap",
        ),
        (["run", TASK, "--seed", "-1"], "--seed"),
        (["run", TASK, "--seed", str(2**32)], "--seed"),
        (["run", TASK, "--seed", str(2**64)], "--seed"),
        (["run", TASK, "--fps", "0"], "--fps"),
        (["run", TASK, "--fps", "-5"], "--fps"),
        (["run", TASK, "--fps", "nan"], "--fps"),
        (["run", TASK, "--fps", "inf"], "--fps"),
        (["run", TASK, "--judge", "oracle"], "--judge"),
        (["run", TASK, "--judge", "vlm:"], "--judge"),
        (["run", TASK, "--judge", "human:"], "--judge"),
        (["run", TASK, "--judge", "vlm:nope:model"], "unknown model provider"),
        (["run", TASK, "--decomposer", "openai:gpt-5.2"], "OPENAI_API_KEY"),
        (["run", TASK, "--generator", "anthropic:claude-x"], "ANTHROPIC_API_KEY"),
        (["run", TASK, "--generator", "gemini:gemini-x"], "GEMINI_API_KEY"),
        (["run", TASK, "--generator", "nope:model"], "unknown model provider"),
        (["run", TASK, "--decomposer", "builtin"], "provider:model"),
        (["run", TASK, "--generator", "openai-compatible:localhost"], "BASE_URL#MODEL"),
        (["run", TASK, "--generator", f"replay:{tmp_path / 'none.jsonl'}"], "does not exist"),
        (["run", TASK, "--generator", f"replay:{garbage}"], "replay transcript"),
        (["run", TASK, "--generator", f"replay:{unanswered}"], "no answered requests"),
        (["run", TASK, "--generator", f"replay:{other_task}"], "was not recorded for"),
        (["run", TASK, "--model", "openai:gpt-5.2"], "--model goes with --method"),
        (["run", TASK, "--method", "trajgen"], "needs a model"),
        (["run", TASK, "--method", "octo"], "unknown method"),
        (
            ["run", TASK, "--method", "trajgen", "--model", "openai:x", "--generator", "openai:y"],
            "sets the policies itself",
        ),
        (["run", TASK, "--method", "trajgen", "--model", "openai:gpt-5.2"], "OPENAI_API_KEY"),
        (["run", "--task", "banana-on-plate", "--method", "openpi"], "pass --policy-server"),
        (
            ["run", "--task", "banana-on-plate", "--method", "trajgen", "--policy-server", "h:1"],
            "drop --method trajgen",
        ),
        (["run", TASK, "--detector", "yolo"], "--detector"),
        (["run", TASK, "--detector", "vlm:nope:model"], "unknown model provider"),
        (["run", TASK, "--robot", "no_such_module:factory"], "cannot import"),
        (["run", TASK, "--robot", "langmp:no_such_factory"], "has no"),
        (["run", TASK, "--robot", "no-colon"], "module:factory"),
        (["run", TASK, "--robot", "langmp.constants:X"], "not callable"),
        (["run", TASK, "--out", str(a_file)], "is a file"),
        (["run", TASK, "--out", "/proc/1/langmp-run"], "cannot be written"),
        (["dmp-demo", "--duration", "0"], "--duration"),
    ]


N_CASES = 66
"""The number of cases in ``_cases``; the parametrized test below runs each one."""


def test_the_matrix_has_every_case_parametrized(tmp_path: Path) -> None:
    assert len(_cases(tmp_path)) == N_CASES >= 51


@pytest.mark.parametrize("index", range(N_CASES))
def test_bad_input_exits_2_with_a_message_and_writes_nothing(
    index: int,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    for key in ("OPENAI_API_KEY", "ANTHROPIC_API_KEY", "GEMINI_API_KEY", "GOOGLE_API_KEY"):
        monkeypatch.delenv(key, raising=False)
    argv, message = _cases(tmp_path)[index]
    out = tmp_path / "run"
    if argv[0] == "run" and "--out" not in argv:
        argv = [*argv, "--out", str(out)]
    code = main(argv)
    captured = capsys.readouterr()
    text = " ".join((captured.out + captured.err).split())
    assert code == EXIT_BAD_INPUT, text
    assert message in text, text
    assert "Traceback" not in text
    assert not out.exists(), "a refused run made its folder"


def test_a_refused_overwrite_keeps_the_earlier_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    out = tmp_path / "run"
    (out / "attempts").mkdir(parents=True)
    (out / "summary.json").write_text('{"task": "earlier"}')
    (out / "attempts" / "01-0-GRASP.json").write_text("{}")
    for bad in (["--generator", "openai:gpt-5.2"], ["--seed", "-3"], ["--scene", "mars"]):
        code = main(["run", TASK, *bad, "--out", str(out), "--overwrite"])
        assert code == EXIT_BAD_INPUT, capsys.readouterr()
    assert json.loads((out / "summary.json").read_text()) == {"task": "earlier"}
    assert (out / "attempts" / "01-0-GRASP.json").exists()


@pytest.mark.parametrize("argv", [["run", TASK, "--seed", "abc"], ["run", TASK, "--fps", "x"]])
def test_unparsable_numbers_are_usage_errors(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as stopped:
        main(argv)
    assert stopped.value.code == EXIT_BAD_INPUT
    assert "invalid" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({"xy_m": (5.0, 5.0)}, "off the table"),
        ({"xy_m": (float("nan"), 0.0)}, "finite"),
        ({"yaw_rad": float("inf")}, "finite"),
        ({"mass_kg": -5.0}, "mass_kg"),
    ],
)
def test_the_simulator_refuses_impossible_poses_through_the_api(
    spec: dict[str, object], message: str
) -> None:
    """With no seed nothing re-draws a pose, so ``SimRobot`` itself must refuse it."""
    from langmp.errors import InvalidInputError
    from langmp.sim import ObjectSpec, SceneSpec, SimRobot

    with pytest.raises(InvalidInputError, match=message):
        SimRobot(SceneSpec(objects=(ObjectSpec("cube", "cube", **spec),)))  # type: ignore[arg-type]
