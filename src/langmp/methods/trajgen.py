"""The TrajGen baseline (Kwon et al. 2024) as a method: the model writes Python that computes
waypoints, run in a sandbox (``langmp.baselines.trajgen``); no decomposer and no judge."""

from __future__ import annotations

from dataclasses import dataclass

from langmp.agent.loop import History, RunResult
from langmp.baselines.trajgen.agent import TrajGenAgent
from langmp.config.options import MethodOptions
from langmp.config.spec import JudgeSpec, PolicySpec
from langmp.dmp import Orientation
from langmp.errors import InvalidInputError
from langmp.methods.base import Method
from langmp.run.agents import AgentContext, AgentLoop


@dataclass(frozen=True)
class _TrajGenRun:
    """``TrajGenAgent`` behind the loop protocol: it keeps no history for a next task."""

    agent: TrajGenAgent

    def run(self, task: str, history: History | None = None) -> RunResult:
        return self.agent.run(task)


def build_trajgen_agent(context: AgentContext) -> _TrajGenRun:
    policies = context.policies
    model = policies.spec.generator.model
    if model is None:
        raise InvalidInputError("TrajGen needs a model to write its programs (--model)")
    return _TrajGenRun(
        TrajGenAgent(
            context.robot,
            policies.models[model],
            config=context.config,
            folder=context.folder,
            progress=context.progress,
            on_call=policies.notify,
            on_restore=context.on_restore,
        )
    )


TRAJGEN_LOOP = AgentLoop(
    "trajgen",
    build_trajgen_agent,
    ablation="trajgen",
    decomposer="none (TrajGen)",
    carries_history=False,
)


def check_trajgen_policies(spec: PolicySpec) -> None:
    """TrajGen's programs come from a model, with yaw waypoints, and nothing else plans.

    Raises:
        InvalidInputError: the policies give TrajGen what it does not take.
    """
    if spec.orientation is not Orientation.EULER:
        raise InvalidInputError(
            "--orientation quaternion sets the DMPs' orientation; TrajGen writes waypoints "
            "with yaw (--orientation euler)"
        )
    if spec.generator.rule_based or spec.decomposer is not None or spec.judge.enabled:
        raise InvalidInputError(
            "TrajGen needs a model to write its programs (--model PROVIDER:MODEL) and takes "
            "no decomposer and no judge"
        )


@dataclass(frozen=True)
class TrajGenMethod(Method):
    def make_spec(self, options: MethodOptions) -> PolicySpec:
        spec = PolicySpec(
            None,
            options.source(),
            JudgeSpec("none"),
            options.detector,
        )
        check_trajgen_policies(spec)
        return spec

    def loop(self, policies: PolicySpec, options: MethodOptions) -> AgentLoop:
        return TRAJGEN_LOOP


METHOD = TrajGenMethod(
    "trajgen",
    "TrajGen",
    "TrajGen (Kwon et al. 2024): the model writes Python that computes waypoints, run in a "
    "sandbox (no judge)",
    uses_model=True,
    uses_judge=False,
    orientation=Orientation.EULER,
)
