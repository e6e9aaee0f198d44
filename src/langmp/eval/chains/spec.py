"""What ``langmp eval --suite chains`` runs: chains x methods, and where the records go."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

from langmp.config.options import MethodOptions
from langmp.errors import InvalidInputError
from langmp.eval.chains.runner import ChainJob
from langmp.methods.registry import Method

MAX_CHAINS: Final = 1000
RESULTS: Final = "chains.jsonl"


@dataclass(frozen=True)
class ChainSpec:
    """One ``langmp eval --suite chains``: the chains of seeds 0..chains-1 for every method."""

    methods: tuple[Method, ...]
    options: MethodOptions
    chains: int
    out: Path
    workers: int = 1
    video_fps: float | None = None
    plots: bool = False

    def __post_init__(self) -> None:
        if not self.methods:
            raise InvalidInputError("an evaluation needs at least one method")
        if not 1 <= self.chains <= MAX_CHAINS:
            raise InvalidInputError(f"--chains must be in 1..{MAX_CHAINS}, got {self.chains}")
        if self.workers < 1:
            raise InvalidInputError(f"--workers must be at least 1, got {self.workers}")
        driving = [m.name for m in self.methods if m.drives_robot_itself]
        if driving:
            raise InvalidInputError(
                f"{', '.join(driving)} drive the robot themselves for one task and cannot run "
                "a chain of tasks; chains run the LMP methods, the rule-based planner and trajgen"
            )

    def jobs(self) -> list[ChainJob]:
        return [
            ChainJob(seed, m, self.options, self.out, self.video_fps, self.plots)
            for m in self.methods
            for seed in range(self.chains)
        ]

    def settings(self) -> dict[str, Any]:
        return {
            "suite": "chains",
            "model": self.options.model,
            "judge": self.options.judge.flag(),
            "detector": self.options.detector.describe(),
            "video_fps": self.video_fps,
        }
