"""A method that brings its own loop, written as a third party would: only langmp's public
seams (``Method``, ``AgentLoop``, ``AgentContext``), registered by its package's
``langmp.methods`` entry point. Its loop looks once and says done."""

from __future__ import annotations

from dataclasses import dataclass

from langmp.agent.loop import History, RunResult
from langmp.config.options import MethodOptions
from langmp.config.spec import PolicySpec
from langmp.methods.base import Method
from langmp.run.agents import AgentContext, AgentLoop


@dataclass(frozen=True)
class _LookOnce:
    context: AgentContext

    def run(self, task: str, history: History | None = None) -> RunResult:
        frames = self.context.robot.observe().frames
        self.context.folder.record("look-once.looked", cameras=sorted(frames), task=task)
        return RunResult((), True, 0)


@dataclass(frozen=True)
class LookOnceMethod(Method):
    def make_spec(self, options: MethodOptions) -> PolicySpec:
        return PolicySpec(decomposer=None, detector=options.detector)

    def loop(self, policies: PolicySpec, options: MethodOptions) -> AgentLoop:
        return AgentLoop("look-once", _LookOnce, ablation="look-once", decomposer="none")


def method() -> Method:
    """The entry point's target."""
    return LookOnceMethod(
        "look-once", "look once", "looks once and says done", uses_model=False, uses_judge=False
    )
