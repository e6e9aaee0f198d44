"""The one seam every method sits behind: ``Method`` turns the command line's options into a
run's policies, names the loop that runs them, and runs one suite task on one seed.

A method that brings its own loop overrides ``loop`` (an ``AgentLoop`` built from the run's
context); one that drives the robot without Algorithm 1's records (a policy server) overrides
``run_task``. The harness, ``langmp run`` and ``langmp demos`` never look inside.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from langmp.agent.progress import Progress
from langmp.config.options import MethodOptions
from langmp.config.run import RunSpec
from langmp.config.spec import PolicySpec
from langmp.dmp import Orientation
from langmp.errors import InvalidInputError
from langmp.policy.calls import PolicyCall
from langmp.run.agents import LMP_LOOP, AgentLoop
from langmp.run.evidence import EpisodeEvidence
from langmp.run.policies import Policies
from langmp.run.task import run_task_episode
from langmp.run.wiring import RunOutcome
from langmp.tasks.task import Task


@dataclass(frozen=True)
class TaskRequest:
    """One suite task on one seed into the run folder ``out``, with the run's ``spec`` (its
    policies and options). ``video_fps`` None: no video. ``policies`` (closed by the caller)
    are built from the spec when None. The callbacks see progress lines, policy calls and the
    robot before the loop starts."""

    task: Task
    spec: RunSpec
    out: Path
    video_fps: float | None = None
    plots: bool = False
    overwrite: bool = True
    resume: bool = False
    command: tuple[str, ...] = ()
    thumbnail: Path | None = None
    policies: Policies | None = None
    progress: Progress | None = None
    on_call: Callable[[PolicyCall], None] | None = None
    on_robot: Callable[[Any], None] | None = None

    @property
    def seed(self) -> int:
        return self.spec.seed


@dataclass(frozen=True)
class TaskOutcome:
    """What a method's episode gave: the checker's verdict and line, an error that stopped
    it, its simulated seconds; ``run`` and ``evidence`` for a method whose episode is a
    langmp run folder (None for one that drives the robot itself); ``detail`` a line more."""

    success: bool | None
    check: str
    error: str | None
    sim_s: float
    run: RunOutcome | None = None
    evidence: EpisodeEvidence | None = None
    detail: str = ""


@dataclass(frozen=True)
class Method(ABC):
    """A named way to run an episode.

    ``uses_model``: it needs ``--model``; ``uses_judge``: it refines from ``--judge`` feedback
    (judge-free methods ignore ``--judge``). ``column`` is its Table I header.
    ``orientation`` is the one the method fixes (the ``*-quat`` methods); None follows
    ``--orientation``. Subclasses give ``make_spec`` and, for a loop of their own, ``loop``.
    """

    name: str
    column: str
    description: str
    uses_model: bool
    uses_judge: bool
    orientation: Orientation | None = field(default=None, kw_only=True)

    @abstractmethod
    def make_spec(self, options: MethodOptions) -> PolicySpec:
        """The run's policies from ``options`` (already checked by ``spec``)."""

    def loop(self, policies: PolicySpec, options: MethodOptions) -> AgentLoop:
        """The loop that runs ``policies`` for this method (default Algorithm 1)."""
        return LMP_LOOP

    @property
    def drives_robot_itself(self) -> bool:
        """Whether its episodes bypass the loop (``run_task`` overridden): such a method has no
        run folder of Algorithm 1's records and cannot run a chain of tasks."""
        return type(self).run_task is not Method.run_task

    def orientation_for(self, options: MethodOptions) -> Orientation:
        """What this method's DMPs use under ``options``."""
        return self.orientation or options.orientation

    def spec(self, options: MethodOptions) -> PolicySpec:
        """The run's policies, after checking that the options give what this method needs.

        Raises:
            InvalidInputError: a model or a judge the method needs is missing.
        """
        if self.uses_model and options.model is None:
            raise InvalidInputError(
                f"method {self.name!r} needs a model: pass --model PROVIDER:MODEL (or replay:, "
                "manual:DIR)"
            )
        if self.uses_judge and not options.judge.enabled:
            raise InvalidInputError(
                f"method {self.name!r} refines from a judge's feedback: pass --judge sim, "
                f"vlm:MODEL or human (got {options.judge.describe()!r}); its judge-free "
                f"ablation is {self.name + '-jf'!r}"
            )
        return replace(self.make_spec(options), prompts=options.prompts)

    def run_task(self, request: TaskRequest) -> TaskOutcome:
        """Run ``request``'s task on its seed with this method's loop.

        Returns:
            The checker's verdict, the run folder's outcome and the failure-rule evidence.
        """
        spec = request.spec
        outcome, evidence = run_task_episode(
            request.task,
            spec.policies,
            spec.seed,
            request.out,
            video_fps=request.video_fps,
            command=list(request.command),
            plots=request.plots,
            overwrite=request.overwrite,
            progress=request.progress,
            on_call=request.on_call,
            resume=request.resume,
            thumbnail=request.thumbnail,
            policies=request.policies,
            on_robot=request.on_robot,
            loop=self.loop(spec.policies, spec.options),
            run_spec=spec,
        )
        summary = outcome.summary
        return TaskOutcome(
            summary.success, summary.check, summary.error, summary.sim_s, outcome, evidence
        )
