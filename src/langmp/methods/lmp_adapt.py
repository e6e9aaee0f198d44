"""LMP-Adapt (the paper's Tables II and III): LMP whose running motions follow their target and
are re-generated while they run, with the model latency of ``--model-latency``."""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

from langmp.agent.adapt.agent import AdaptiveLMPAgent
from langmp.agent.adapt.settings import AdaptSettings
from langmp.agent.loop import LMPAgent
from langmp.config.options import MethodOptions, latency_s
from langmp.config.spec import PolicySpec
from langmp.dmp import Orientation
from langmp.errors import InvalidInputError
from langmp.methods.base import Method
from langmp.methods.lmp import lmp_policies
from langmp.run.agents import AgentContext, AgentLoop, build_lmp_agent


def build_adaptive_agent(settings: AdaptSettings, context: AgentContext) -> LMPAgent:
    return build_lmp_agent(context, AdaptiveLMPAgent, settings=settings)


def adapt_loop(policies: PolicySpec, options: MethodOptions) -> AgentLoop:
    """LMP-Adapt's loop over ``policies``, its latency from ``options`` (the generator's default
    when not given).

    Raises:
        InvalidInputError: the policies' DMPs are not yaw DMPs.
    """
    if policies.orientation is not Orientation.EULER:
        raise InvalidInputError(
            "--adapt steps yaw DMPs at the control rate; use it with --orientation euler"
        )
    settings = AdaptSettings(
        model_latency_s=latency_s(options.model_latency, policies.generator.model)
    )
    return AgentLoop("lmp-adapt", partial(build_adaptive_agent, settings))


@dataclass(frozen=True)
class LMPAdaptMethod(Method):
    def make_spec(self, options: MethodOptions) -> PolicySpec:
        return lmp_policies(options, decomposer=True, judge=self.uses_judge)

    def loop(self, policies: PolicySpec, options: MethodOptions) -> AgentLoop:
        return adapt_loop(policies, options)


METHODS: tuple[LMPAdaptMethod, ...] = (
    LMPAdaptMethod(
        "lmp-adapt",
        "LMP-Adapt",
        "LMP whose motions follow their target and are re-generated while they run "
        "(--model-latency)",
        uses_model=True,
        uses_judge=True,
    ),
    LMPAdaptMethod(
        "lmp-adapt-jf",
        "LMP-Adapt J/F",
        "LMP-Adapt without the judge",
        uses_model=True,
        uses_judge=False,
    ),
)
