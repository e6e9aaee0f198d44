"""TrajGen as a method: its spec, its loop and policies, and the spec that reruns one of its
episodes."""

from __future__ import annotations

from pathlib import Path

import pytest

from langmp.config.options import MethodOptions
from langmp.config.run import RunSpec
from langmp.config.spec import PolicySource, PolicySpec, parse_judge
from langmp.errors import InvalidInputError
from langmp.eval.episode import EpisodeJob, episode_spec
from langmp.methods.registry import get_method
from langmp.methods.trajgen import check_trajgen_policies
from langmp.run.policies import build_policies

MODEL = "openai-compatible:http://127.0.0.1:9/v1#test-vlm"


def test_the_method_builds_a_trajgen_spec_and_loop_with_its_programmer() -> None:
    method = get_method("trajgen")
    assert method.column == "TrajGen" and method.uses_model and not method.uses_judge
    options = MethodOptions.parse(MODEL, judge="sim")
    spec = method.spec(options)
    assert spec.decomposer is None and not spec.judge.enabled
    loop = method.loop(spec, options)
    assert loop.ablation == "trajgen" and loop.decomposer == "none (TrajGen)"
    assert not loop.carries_history
    policies = build_policies(spec)
    try:
        assert MODEL in policies.models
    finally:
        policies.close()


def test_a_trajgen_spec_takes_a_model_and_nothing_else() -> None:
    with pytest.raises(InvalidInputError, match="needs a model"):
        get_method("trajgen").spec(MethodOptions())
    with pytest.raises(InvalidInputError, match="no decomposer and no judge"):
        check_trajgen_policies(PolicySpec(None, PolicySource(MODEL), parse_judge("sim")))
    with pytest.raises(InvalidInputError, match="no decomposer and no judge"):
        check_trajgen_policies(PolicySpec(PolicySource(MODEL), PolicySource(MODEL)))


def test_the_spec_of_an_episode_reads_back_as_it_was(tmp_path: Path) -> None:
    method = get_method("trajgen")
    job = EpisodeJob("banana-on-plate", method, 3, MethodOptions.parse(MODEL), tmp_path)
    spec = episode_spec(job)
    saved = RunSpec.from_json(spec.to_json())
    assert saved == spec and saved.method == "trajgen" and saved.seed == 3
    assert saved.policies == method.spec(job.options)
