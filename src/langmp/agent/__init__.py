"""The LMP agent: Algorithm 1 of the paper over any robot, plus the run folder it writes.

``LMPAgent(robot, decomposer, generator, judge, config=AgentConfig(...)).run(task)`` is the
loop; ``run_scene`` (``langmp.agent.session``) wires it to the simulator for ``langmp run``.
``load_parameters`` / ``load_trajectories`` read an attempt's records back from a run folder.
"""

from langmp.agent.config import AgentConfig
from langmp.agent.execution import AnchoredPlan, SafetyCheck, envelope_check, rollout_plan
from langmp.agent.loop import LMPAgent, Perceived, RunResult
from langmp.agent.records import (
    AttemptParameters,
    SavedTrajectories,
    load_parameters,
    load_trajectories,
)
from langmp.agent.run_folder import AttemptRecord, RunFolder, RunSummary, SubtaskRecord

__all__ = [
    "AgentConfig",
    "AnchoredPlan",
    "AttemptParameters",
    "AttemptRecord",
    "LMPAgent",
    "Perceived",
    "RunFolder",
    "RunResult",
    "RunSummary",
    "SafetyCheck",
    "SavedTrajectories",
    "SubtaskRecord",
    "envelope_check",
    "load_parameters",
    "load_trajectories",
    "rollout_plan",
]
