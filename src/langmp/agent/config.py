"""Switches of the LMP agent: refinement budget, rollout rate and the paper's ablations."""

from __future__ import annotations

from dataclasses import dataclass, field

from langmp.errors import InvalidInputError
from langmp.perception.detector import Detector
from langmp.perception.sim_segmentation import SimSegmentationDetector


@dataclass(frozen=True)
class AgentConfig:
    """How Algorithm 1 runs.

    ``use_judge`` False is the judge-free ablation (J/F); ``use_decomposer`` False is the
    decomposer-free ablation (D/F: the generator plans the whole task as a sequence of DMPs).
    ``max_refinements`` is the paper's 3 retries per subtask. ``rollout_rate_hz`` is the fixed
    rate at which every DMP is sampled before it is checked and executed. ``detector`` is
    pi_class, what labels and segments the camera frame before back-projection places each
    object: by default the simulator's segmentation render (labels from the scene spec); for
    the paper's VLM labeler see ``langmp.perception.vlm_labeler.VLMLabelerDetector``.
    """

    max_refinements: int = 3
    max_subtasks: int = 12
    rollout_rate_hz: float = 100.0
    use_judge: bool = True
    use_decomposer: bool = True
    camera: str = "front"
    detector: Detector = field(default_factory=SimSegmentationDetector)

    def __post_init__(self) -> None:
        if self.max_refinements < 0:
            raise InvalidInputError(f"max_refinements must be >= 0, got {self.max_refinements}")
        if self.max_subtasks < 1:
            raise InvalidInputError(f"max_subtasks must be >= 1, got {self.max_subtasks}")
        if not self.rollout_rate_hz > 0:
            raise InvalidInputError(f"rollout_rate_hz must be > 0, got {self.rollout_rate_hz}")

    @property
    def ablation(self) -> str:
        """The paper's Table I name: "full", "J/F", "D/F" or "D/F + J/F"."""
        if self.use_decomposer and self.use_judge:
            return "full"
        if self.use_decomposer:
            return "J/F"
        return "D/F" if self.use_judge else "D/F + J/F"
