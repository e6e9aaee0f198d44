"""The command line's policy strings, parsed in one place for the CLI and the session alike.

``--decomposer`` / ``--generator``: "rule-based" (the rule-based planner) or a model string.
``--judge``: "none" (also "off" or empty: judge-free, J/F), "human", "human:DIR" (the manual
provider) or "vlm:MODEL". ``--detector``: "sim" (labels and masks from the simulator's
segmentation render) or "vlm:MODEL" (``VLMLabelerDetector``: the model names and points at
objects). Both the CLI (to set the ablation) and ``build_policies`` (to build the judge) read
``parse_judge``, so a judge string can never mean "no judge" to one and "full" to the other.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

from langmp.errors import InvalidInputError

RULE_BASED: Final = "rule-based"
"""What the command line calls the rule-based planner; summary.json calls it by its full name."""
RULE_BASED_NAME: Final = "rule-based planner"
_RULE_NAMES: Final = frozenset({RULE_BASED, RULE_BASED_NAME})

JudgeKind = Literal["none", "human", "manual", "vlm"]
_NO_JUDGE: Final = frozenset({"none", "off", ""})

DetectorKind = Literal["sim", "vlm"]
SIM_DETECTOR: Final = "sim"


def is_rule_based(name: str) -> bool:
    """Whether a --decomposer/--generator string names the rule-based planner."""
    return name.strip().lower() in _RULE_NAMES


def describe_policy(name: str) -> str:
    return RULE_BASED_NAME if is_rule_based(name) else name


@dataclass(frozen=True)
class JudgeSpec:
    """A parsed --judge: its kind and, for "manual" and "vlm", the model string to load."""

    kind: JudgeKind
    model: str | None = None

    @property
    def enabled(self) -> bool:
        return self.kind != "none"


def parse_judge(text: str) -> JudgeSpec:
    """Parse a --judge string (case-insensitive kind; the model part is kept as written)."""
    stripped = text.strip()
    lowered = stripped.lower()
    if lowered in _NO_JUDGE:
        return JudgeSpec("none")
    if lowered == "human":
        return JudgeSpec("human")
    kind, _, rest = stripped.partition(":")
    if kind.lower() in ("human", "vlm") and rest.strip():
        if kind.lower() == "human":
            return JudgeSpec("manual", "manual:" + rest.strip())
        return JudgeSpec("vlm", rest.strip())
    raise InvalidInputError(
        f"--judge {text!r} is not valid; use none (or off), human, human:DIR (manual provider) "
        "or vlm:MODEL (for example vlm:openai:gpt-5.2)"
    )


@dataclass(frozen=True)
class DetectorSpec:
    """A parsed --detector: "sim", or "vlm" with the model string of the labeler."""

    kind: DetectorKind
    model: str | None = None


def describe_detector(detector: object) -> str:
    """How summary.json names the detector an agent perceives with."""
    from langmp.perception.sim_segmentation import SimSegmentationDetector
    from langmp.perception.vlm_labeler import VLMLabelerDetector

    if isinstance(detector, SimSegmentationDetector):
        return "sim (labels from the scene spec, masks from the segmentation render)"
    if isinstance(detector, VLMLabelerDetector):
        vocabulary = f"{len(detector.labels)} labels" if detector.labels else "open"
        return f"vlm:{detector.model.name} (VLM labeler, vocabulary: {vocabulary})"
    return type(detector).__name__


def parse_detector(text: str) -> DetectorSpec:
    """Parse a --detector string: "sim" or "vlm:MODEL"."""
    stripped = text.strip()
    if stripped.lower() == SIM_DETECTOR:
        return DetectorSpec("sim")
    kind, _, rest = stripped.partition(":")
    if kind.lower() == "vlm" and rest.strip():
        return DetectorSpec("vlm", rest.strip())
    raise InvalidInputError(
        f"--detector {text!r} is not valid; use sim (the simulator's segmentation render) or "
        "vlm:MODEL (a VLM names and points at the objects, for example "
        "vlm:gemini:gemini-robotics-er-1.5-preview)"
    )
