"""Crafted ``results.jsonl`` records for the table and results tests."""

from __future__ import annotations

from dataclasses import dataclass

from langmp.config.options import MethodOptions
from langmp.config.spec import PolicySource, PolicySpec
from langmp.eval.episode import EpisodeRecord
from langmp.methods.base import Method
from langmp.tasks.suite import get_task


def episode_record(task: str, method: str, seed: int, success: bool, rounds: int) -> EpisodeRecord:
    return EpisodeRecord(
        task=task,
        tags=get_task(task).tag_names,
        method=method,
        seed=seed,
        success=success,
        feedback_rounds=rounds,
        failure_mode=None if success else "perception",
        failure_rule=None if success else "perception",
        failure_reason=None if success else "the banana was not seen",
        episode_s=1.0,
        worker_s=1.0,
        sim_s=5.0,
        cost_usd=None,
        model_usage=None,
        run_folder=f"runs/{method}/{task}/seed-{seed}",
        thumbnail=None,
        check="",
        error=None,
    )


@dataclass(frozen=True)
class RuleBasedJudged(Method):
    """A method from outside the harness: the rule-based planner refined by ``--judge``."""

    def make_spec(self, options: MethodOptions) -> PolicySpec:
        return PolicySpec(PolicySource(), PolicySource(), options.judge, options.detector)
