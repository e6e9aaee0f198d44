"""Prompt sets: which version of each prompt template a run sends (``--prompts``).

A recording replays only with the prompts it was made with, so each change to what the models
are told is a new set, and the earlier sets stay selectable. A set names one version per
template family: the decomposer's, the generator's, the judge's and the grounding s_G's.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from langmp.errors import InvalidInputError
from langmp.policy.decomposer import DECOMPOSER_PROMPT_VERSION
from langmp.policy.templates import (
    GENERATOR_PROMPT_VERSION,
    GROUNDING_PROMPT_VERSION,
    JUDGE_PROMPT_VERSION,
)


@dataclass(frozen=True)
class PromptVersions:
    """One version per template family (``prompts/NAME.VERSION.md``)."""

    decomposer: str
    generator: str
    judge: str
    grounding: str


class PromptSet(IntEnum):
    """The prompt sets, numbered in the order they were made; the newest is the default."""

    ORIGINAL = 1
    """Every template's v1: the prompts of the first recordings."""
    EXHAUSTED_APART = 2
    """Issue 29: decomposer v2 shows exhausted subtasks apart from completed ones; others v1."""
    LABELED_FEEDBACK = 3
    """Issue 22: decomposer v3, generator, judge and grounding v2 (feedback labeled by subtask
    and attempt, exhausted subtasks shown to the generator too)."""

    @property
    def versions(self) -> PromptVersions:
        if self is PromptSet.ORIGINAL:
            return PromptVersions("v1", "v1", "v1", "v1")
        if self is PromptSet.EXHAUSTED_APART:
            return PromptVersions("v2", "v1", "v1", "v1")
        return PromptVersions(
            DECOMPOSER_PROMPT_VERSION,
            GENERATOR_PROMPT_VERSION,
            JUDGE_PROMPT_VERSION,
            GROUNDING_PROMPT_VERSION,
        )

    def describe(self) -> str:
        """``3 (decomposer v3, generator v2, judge v2, grounding v2)``, for the summary."""
        v = self.versions
        return (
            f"{self.value} (decomposer {v.decomposer}, generator {v.generator}, judge {v.judge}, "
            f"grounding {v.grounding})"
        )

    @classmethod
    def parse(cls, text: str | int) -> PromptSet:
        """A ``--prompts`` value: the set's number."""
        try:
            return cls(int(str(text).strip()))
        except ValueError:
            choices = "; ".join(s.describe() for s in cls)
            raise InvalidInputError(
                f"--prompts {text!r} is not a prompt set; use one of {choices}"
            ) from None


DEFAULT_PROMPT_SET = PromptSet.LABELED_FEEDBACK
"""What a run sends unless told otherwise: the newest set."""
