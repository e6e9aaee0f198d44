"""Which loop runs a run's instruction: Algorithm 1 by default, or a method's own.

A method (``langmp.methods``) brings its loop as an ``AgentLoop``: a name for the records and a
function that builds the agent from the run's ``AgentContext``. Nothing here knows the loops
beyond Algorithm 1's, so a new one needs no change below the method.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

from langmp.agent.config import AgentConfig
from langmp.agent.loop import History, LMPAgent, RunResult
from langmp.agent.progress import Progress
from langmp.agent.run_folder import RunFolder
from langmp.policy.judge import Judge
from langmp.robot import Robot
from langmp.run.policies import Policies


@dataclass(frozen=True)
class AgentContext:
    """What a loop is built from: the run's robot, policies (with the run's judge), agent
    configuration and folder, where progress lines go, whether attempts are plotted, and what to
    call after each scene restore (a checker that watches the run restarts)."""

    robot: Robot[Any]
    policies: Policies
    judge: Judge | None
    config: AgentConfig
    folder: RunFolder
    progress: Progress | None
    plots: bool
    on_restore: Callable[[], None] | None


class EpisodeAgent(Protocol):
    """A loop that runs one instruction on the context's robot and reports its result."""

    def run(self, task: str, history: History | None = None) -> RunResult: ...


@dataclass(frozen=True)
class AgentLoop:
    """A loop and how the run's summary names it: ``ablation`` None is the policies' LMP
    ablation (full, J/F, D/F, D/F + J/F); ``decomposer`` None describes the policies'."""

    name: str
    build: Callable[[AgentContext], EpisodeAgent]
    ablation: str | None = None
    decomposer: str | None = None
    carries_history: bool = True
    """Whether a run can hand the next task in the same scene its history (a chain)."""


def build_lmp_agent(
    context: AgentContext, agent_type: type[LMPAgent] = LMPAgent, **options: Any
) -> LMPAgent:
    """Algorithm 1 over the context's robot and policies: an ``agent_type`` (a subclass of
    ``LMPAgent``, such as LMP-Adapt's) given its own ``options`` besides."""
    policies = context.policies
    return agent_type(
        context.robot,
        policies.decomposer,
        policies.generator,
        context.judge,
        config=context.config,
        dmp=policies.dmp,
        folder=context.folder,
        progress=context.progress,
        plots=context.plots,
        on_restore=context.on_restore,
        **options,
    )


LMP_LOOP = AgentLoop("lmp", build_lmp_agent)
"""The paper's Algorithm 1: decompose, generate, execute, judge and refine."""
