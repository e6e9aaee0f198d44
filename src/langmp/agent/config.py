"""Switches of the LMP agent: refinement budget, rollout rate, camera, perception."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from langmp.agent.prompt_set import DEFAULT_PROMPT_SET, PromptSet
from langmp.dmp.oriented import Orientation
from langmp.errors import InvalidInputError
from langmp.perception.detector import Detector
from langmp.perception.pipeline import PerceptionConfig
from langmp.perception.sim_segmentation import SimSegmentationDetector


@dataclass(frozen=True)
class AgentConfig:
    """How Algorithm 1 runs.

    The paper's ablations are not switches here: an agent without a judge is judge-free (J/F),
    one without a decomposer is decomposer-free (D/F) (``ablation_name``).
    ``max_refinements`` is the paper's 3 retries per subtask. ``rollout_rate_hz`` is the fixed
    rate at which every DMP is sampled before it is checked and executed. ``detector`` is
    pi_class, what labels and segments the camera frame before back-projection places each
    object: by default the simulator's segmentation render (labels from the scene spec); for
    the paper's VLM labeler see ``langmp.perception.vlm_labeler.VLMLabelerDetector``.
    ``perception``'s table height is replaced by the robot's (``RobotDescription``).
    ``settle_tolerance`` (m, m, m, rad, closure) ends each reference once it stays that close
    to its last sample (``langmp.trajectory.without_settled_tail``): the DMP's settling horizon
    is sized for the worst case, and the rest would be the arm holding still. None executes
    the whole horizon.

    Every run ends on its own: these bounds, counted per task (``LMPAgent.run``), stop it as a
    failure (``RunBoundError``, ``summary.json``'s ``stopped_by``) before it would exceed them.
    ``max_subtasks`` bounds the subtask slots (accepted, unjudged or exhausted; a slot whose
    subtask the decomposer replaces on a retry stays one slot), ``max_attempts_total`` the
    generator's plans over the whole run, ``max_model_requests`` the model calls recorded in the
    run's ``UsageTracker`` (a call's correction and tool rounds are part of it; rule-based
    policies and the simulator judge make none). ``max_exhaustions_per_subtask``: after an
    exhaustion the run goes on, and the decomposer may propose the exhausted subtask again (a
    new slot, counted like any other), but once one subtask has been exhausted more often than
    this the run stops.
    """

    max_refinements: int = 3
    max_subtasks: int = 12
    max_attempts_total: int = 24
    max_model_requests: int = 80
    max_exhaustions_per_subtask: int = 1
    rollout_rate_hz: float = 100.0
    settle_tolerance: tuple[float, float, float, float, float] | None = (
        5e-4,
        5e-4,
        5e-4,
        1e-3,
        1e-3,
    )
    camera: str = "front"
    orientation: Orientation = Orientation.EULER
    """How each DMP sets the tool's orientation (``--orientation``): the generator's schema and
    s_G follow it; a plan carries its own, so the rollout follows the plan."""
    prompts: PromptSet = DEFAULT_PROMPT_SET
    """Which prompt templates s_G is rendered from (``--prompts``; the policies hold the rest)."""
    detector: Detector = field(default_factory=SimSegmentationDetector)
    perception: PerceptionConfig = field(default_factory=PerceptionConfig)

    def __post_init__(self) -> None:
        if self.max_refinements < 0:
            raise InvalidInputError(f"max_refinements must be >= 0, got {self.max_refinements}")
        if self.max_subtasks < 1:
            raise InvalidInputError(f"max_subtasks must be >= 1, got {self.max_subtasks}")
        for name in ("max_attempts_total", "max_model_requests"):
            if getattr(self, name) < 1:
                raise InvalidInputError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.max_exhaustions_per_subtask < 0:
            raise InvalidInputError(
                f"max_exhaustions_per_subtask must be >= 0, got {self.max_exhaustions_per_subtask}"
            )
        if not self.rollout_rate_hz > 0:
            raise InvalidInputError(f"rollout_rate_hz must be > 0, got {self.rollout_rate_hz}")
        if self.settle_tolerance is not None and not all(
            math.isfinite(v) and v >= 0 for v in self.settle_tolerance
        ):
            raise InvalidInputError(
                f"settle_tolerance must be finite and >= 0, got {self.settle_tolerance}"
            )


def ablation_name(*, decomposer: bool, judge: bool) -> str:
    """The paper's Table I name: "full", "J/F", "D/F" or "D/F + J/F"."""
    if decomposer and judge:
        return "full"
    if decomposer:
        return "J/F"
    return "D/F" if judge else "D/F + J/F"
