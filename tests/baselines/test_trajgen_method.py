"""TrajGen as a method: its spec, its policies, and the ``langmp run`` command that reruns one
of its episodes."""

from __future__ import annotations

from pathlib import Path

import pytest

from langmp.app.cli import build_parser, parse_run_spec
from langmp.app.compose import build_policies
from langmp.app.spec import AgentKind, PolicySource, PolicySpec, parse_judge
from langmp.errors import InvalidInputError
from langmp.eval.episode import run_command
from langmp.eval.methods import MethodOptions, get_method

MODEL = "openai-compatible:http://127.0.0.1:9/v1#test-vlm"


def test_the_method_builds_a_trajgen_spec_with_its_programmer() -> None:
    method = get_method("trajgen")
    assert method.column == "TrajGen" and method.uses_model and not method.uses_judge
    spec = method.spec(MethodOptions(MODEL, judge="sim"))
    assert spec.agent is AgentKind.TRAJGEN and spec.decomposer is None
    assert not spec.judge.enabled and spec.ablation == "trajgen"
    policies = build_policies(spec)
    try:
        assert policies.programmer is not None and policies.programmer in policies.models
    finally:
        policies.close()


def test_a_trajgen_spec_takes_a_model_and_nothing_else() -> None:
    with pytest.raises(InvalidInputError, match="needs a model"):
        PolicySpec(None, PolicySource(), agent=AgentKind.TRAJGEN)
    with pytest.raises(InvalidInputError, match="no decomposer and no judge"):
        PolicySpec(None, PolicySource(MODEL), parse_judge("sim"), agent=AgentKind.TRAJGEN)


def test_the_rerun_command_of_an_episode_parses_back_to_its_spec(tmp_path: Path) -> None:
    spec = get_method("trajgen").spec(MethodOptions(MODEL))
    argv = run_command("banana-on-plate", 3, spec, tmp_path / "run", None)
    assert argv[argv.index("--method") + 1] == "trajgen"
    args = build_parser().parse_args(argv)
    args.task = "put the banana on the plate"
    assert parse_run_spec(args).policies == spec
