"""What the failure-mode rules read about one episode, gathered while it runs: plain data,
JSON-able, stored with the episode's result."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass(frozen=True)
class AttemptEvidence:
    """The last attempt at one subtask: ``goal_object`` the generator aimed at, ``end_xy_m``
    where the measured motion ended (None: it did not run), ``contacts`` the pairs of bodies
    that touched while it ran, ``unsafe`` the safety check refused it."""

    subtask: str
    goal_object: str
    end_xy_m: tuple[float, float] | None
    contacts: tuple[tuple[str, str], ...] = ()
    unsafe: bool = False


@dataclass(frozen=True)
class EpisodeEvidence:
    """Everything the rules read about one episode (JSON-able; stored in ``results.jsonl``)."""

    task_objects: tuple[str, ...]
    scene_objects: tuple[str, ...]
    labels: Mapping[str, str]
    """Each scene object's label: what a detector calls it, and so what subtasks may say."""
    true_xy_m: Mapping[str, tuple[float, float]]
    """Every object's true position when the episode started."""
    seen_xy_m: Mapping[str, tuple[float, float]]
    """Where the first scene description placed each object it reported."""
    subtasks: tuple[str, ...]
    attempts: tuple[AttemptEvidence, ...]
    finished: bool
    success: bool | None
    check: str
    check_metrics: Mapping[str, float] = field(default_factory=dict)
    error: str | None = None
    stopped_by: str | None = None
    """The ``AgentConfig`` bound that stopped the run (``RunSummary.stopped_by``), if one did."""

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> EpisodeEvidence:
        values = dict(data)
        values["attempts"] = tuple(
            AttemptEvidence(
                a["subtask"],
                a["goal_object"],
                tuple(a["end_xy_m"]) if a["end_xy_m"] is not None else None,
                tuple(tuple(c) for c in a["contacts"]),
                a["unsafe"],
            )
            for a in data["attempts"]
        )
        for key in ("task_objects", "scene_objects", "subtasks"):
            values[key] = tuple(data[key])
        values["labels"] = dict(data["labels"])
        for key in ("true_xy_m", "seen_xy_m"):
            values[key] = {k: tuple(v) for k, v in data[key].items()}
        return cls(**values)
