"""The LMP agent: Algorithm 1 of the paper over any robot, plus the run folder it writes.

``LMPAgent(robot, decomposer, generator, judge, config=AgentConfig(...)).run(task)`` is the
loop; ``langmp.run.run_agent`` wires it to a robot, a run folder, a checker and a video for
``langmp run``. ``load_parameters`` / ``load_trajectories`` read an attempt's records back.
"""

from langmp.agent.config import AgentConfig, ablation_name
from langmp.agent.loop import AttemptOutcome, LMPAgent, Perceived, RunResult
from langmp.agent.records import (
    AttemptParameters,
    SavedTrajectories,
    load_parameters,
    load_trajectories,
)
from langmp.agent.run_folder import AttemptRecord, RunFolder, RunSummary, SubtaskRecord
from langmp.policy.anchored import AnchoredPlan, rollout_plan

__all__ = [
    "AgentConfig",
    "AnchoredPlan",
    "AttemptOutcome",
    "AttemptParameters",
    "AttemptRecord",
    "LMPAgent",
    "Perceived",
    "RunFolder",
    "RunResult",
    "RunSummary",
    "SavedTrajectories",
    "SubtaskRecord",
    "ablation_name",
    "load_parameters",
    "load_trajectories",
    "rollout_plan",
]
