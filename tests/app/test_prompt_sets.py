"""``--prompts``: a run is prompted with one prompt set, recorded with it, and replays only with
it; ``--resume`` keeps the set the run was started with."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from vlm_servers import Step, VLMServer

from langmp.agent.prompt_set import PromptSet
from langmp.cli.main import EXIT_BAD_INPUT, main
from langmp.cli.resume import resume_spec
from langmp.config import PolicySpec, RunSpec
from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP
from langmp.errors import InvalidInputError

TASK = "put the cube on the plate"


def _replies() -> list[str]:
    """GRASP(box) as a slow move above the box, accepted, then done."""
    plan: dict[str, object] = {"reasoning": "above it"}
    for dof in CARTESIAN_DOFS:
        plan[f"{dof}_weights"] = [0.0] * CartesianDMP().n_basis
    plan.update(dz_m=0.15, dyaw_rad=0.0, duration_s=5.0)
    return [
        json.dumps({"reasoning": "first", "subtask": "GRASP(box)"}),
        json.dumps(plan),
        json.dumps({"reasoning": "it is above", "success": True, "feedback": ""}),
        json.dumps({"reasoning": "enough", "subtask": "done"}),
    ]


def _run(model: str, judge_model: str, out: Path, prompts: str) -> dict[str, object]:
    argv = ["run", TASK, "--scene", "pick-and-place", "--decomposer", model]
    argv += ["--generator", model, "--judge", f"vlm:{judge_model}", "--prompts", prompts]
    main([*argv, "--no-video", "--no-plots", "--out", str(out)])
    summary: dict[str, object] = json.loads((out / "summary.json").read_text("utf-8"))
    return summary


def test_a_recording_replays_with_its_prompt_set_only(tmp_path: Path) -> None:
    with VLMServer() as server:
        server.script(*(Step(text) for text in _replies()))
        model = f"openai-compatible:{server.url}/v1#test-vlm"
        recorded = _run(model, model, tmp_path / "recorded", "2")
        assert server.remaining_steps() == 0
    assert recorded["error"] is None and recorded["finished"] and recorded["prompts"] == 2
    spec = json.loads((tmp_path / "recorded" / "spec.json").read_text("utf-8"))
    assert spec["policies"]["prompts"] == 2 == spec["options"]["prompts"]
    replay = f"replay:{tmp_path / 'recorded' / 'transcript.jsonl'}"

    same = _run(replay, replay, tmp_path / "same", "2")
    assert same["error"] is None and same["finished"], same["error"]
    assert [s["subtask"] for s in same["subtasks"]] == ["GRASP(box)"]  # type: ignore[attr-defined]

    newer = _run(replay, replay, tmp_path / "newer", "3")
    assert not newer["finished"] and "not in the recorded transcript" in str(newer["error"])
    assert newer["prompts"] == 3


def _stopped_run(folder: Path, spec: RunSpec, drop_prompts: bool = False) -> None:
    folder.mkdir()
    data = json.loads(spec.to_json())
    if drop_prompts:
        del data["policies"]["prompts"], data["options"]["prompts"]
    (folder / "spec.json").write_text(json.dumps(data), "utf-8")
    (folder / "summary.json").write_text(json.dumps({"finished": False, "error": "x"}), "utf-8")


def test_resume_keeps_the_runs_prompt_set(tmp_path: Path) -> None:
    spec = RunSpec(TASK, "pick-and-place", 0, PolicySpec.parse(prompts=1), tmp_path, cwd=tmp_path)
    _stopped_run(tmp_path / "set-1", spec)
    assert resume_spec(tmp_path / "set-1")[0].policies.prompts is PromptSet.ORIGINAL
    # a spec.json from before prompt sets had names was prompted with what is now set 2
    _stopped_run(tmp_path / "unnamed", spec, drop_prompts=True)
    resumed = resume_spec(tmp_path / "unnamed")[0]
    assert resumed.policies.prompts is PromptSet.EXHAUSTED_APART
    assert resumed.options.prompts is PromptSet.EXHAUSTED_APART


def test_an_unknown_prompt_set_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(InvalidInputError, match="1 \\(decomposer v1"):
        PromptSet.parse("4")
    with pytest.raises(SystemExit) as stopped:
        main(["run", TASK, "--prompts", "4"])
    assert stopped.value.code == EXIT_BAD_INPUT
    assert "--prompts" in capsys.readouterr().err
