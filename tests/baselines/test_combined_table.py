"""Issue 14's floor: one ``langmp eval`` runs LMP, TrajGen, openpi and the rule-based planner on
the same task and prints one table with a column each. LMP and TrajGen answer from one
``replay:`` transcript (their calls recorded first through the model layer's local
wire-protocol server), openpi from the stand-in policy server; the checkers decide."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from openpi_stand_in import StandIn, send_chunk, still
from trajgen_programs import pick_and_place, program_reply, success_reply
from vlm_servers import Step, VLMServer, plan_reply

from langmp.cli.main import main
from langmp.config.options import MethodOptions
from langmp.methods.registry import get_method
from langmp.perception import perceive
from langmp.policy.generator import SequenceRequest
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.run.task import run_task_episode
from langmp.sim import SimRobot
from langmp.tasks.suite import get_task

TASK = get_task("banana-on-plate")
COLUMNS = ("LMP", "TrajGen", "pi-0.5", "rule-based")


def _lmp_steps() -> list[Step]:
    """A model's answers for LMP: the subtasks, and the rule-based planner's DMPs from the first
    look (what a model could have answered)."""
    with SimRobot(TASK.scene(0)) as robot:
        observation = robot.observe()
    scene = perceive(observation.frames["front"], observation.end_effector)
    grasp, place = RuleBasedGenerator().generate_sequence(
        SequenceRequest(TASK.instruction, scene, "", "")
    )

    def subtask(text: str) -> Step:
        return Step(json.dumps({"reasoning": "next", "subtask": text}))

    return [
        subtask("GRASP(banana)"),
        Step(plan_reply(grasp)),
        subtask("PLACE(banana) TO (plate)"),
        Step(plan_reply(place)),
        subtask("done"),
    ]


def _record(tmp_path: Path) -> Path:
    """LMP's and TrajGen's episodes through the wire-protocol server; their transcripts as one."""
    transcripts = []
    with VLMServer() as server:
        model = f"openai-compatible:{server.url}/v1#test-vlm"
        scripts = {
            "lmp": _lmp_steps(),
            "trajgen": [
                Step(program_reply(pick_and_place("banana", "plate"))),
                Step(success_reply(True)),
            ],
        }
        for name, steps in scripts.items():
            server.script(*steps)
            method, options = get_method(name), MethodOptions.parse(model, judge="sim")
            spec = method.spec(options)
            folder = tmp_path / "recorded" / name
            outcome, _ = run_task_episode(
                TASK, spec, 0, folder, video_fps=None, command=[], loop=method.loop(spec, options)
            )
            assert outcome.summary.success, (name, outcome.summary.check, outcome.summary.error)
            assert server.remaining_steps() == 0, name
            transcripts.append((folder / "transcript.jsonl").read_text())
    combined = tmp_path / "lmp-and-trajgen.jsonl"
    combined.write_text("".join(transcripts))
    return combined


@pytest.mark.slow  # two recorded episodes, then four in the harness and its report: about 1 min
def test_one_eval_prints_one_table_with_lmp_trajgen_openpi_and_the_planner(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    transcript = _record(tmp_path)
    policy_server = StandIn([send_chunk(still())])
    out = tmp_path / "eval"
    try:
        code = main(
            [
                "eval", "--methods", "lmp,trajgen,openpi,rule-based",
                "--model", f"replay:{transcript}", "--judge", "sim",
                "--policy-server", policy_server.address, "--time-limit", "0.5",
                "--tasks", TASK.name, "--trials", "1", "--out", str(out),
                "--no-video", "--no-progress",
            ]
        )  # fmt: skip
    finally:
        policy_server.server.shutdown()
    printed = capsys.readouterr().out
    assert code == 0, printed
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    verdicts = {r["method"]: r["success"] for r in rows}
    assert verdicts == {"lmp": True, "trajgen": True, "openpi": False, "rule-based": True}
    assert policy_server.observations, "openpi's episode never asked the policy server"
    openpi = next(r for r in rows if r["method"] == "openpi")
    record = json.loads((out / openpi["run_folder"] / "openpi.json").read_text())
    assert record["time_limit_s"] == 0.5 and 0.5 <= openpi["sim_s"] < 1.0  # --time-limit held

    table = (out / "table.md").read_text()
    header = next(line for line in table.splitlines() if line.startswith("| task"))
    cells = [c.strip() for c in header.strip("|").split("|")]
    assert cells[-4:] == list(COLUMNS)
    row = next(line for line in table.splitlines() if line.startswith(f"| {TASK.name} "))
    values = [c.strip() for c in row.strip("|").split("|")][-4:]
    # LMP's cell counts feedback rounds (the sim judge accepted both subtasks); the others (-)
    assert values == ["100 (0.0)", "100 (-)", "0 (-)", "100 (-)"], row
    shown = " ".join(printed.split())  # the console wraps long lines at spaces
    assert " ".join(header.split()) in shown and " ".join(row.split()) in shown
    assert "model: replay:" in table and "rule-based: the rule-based planner" in table
