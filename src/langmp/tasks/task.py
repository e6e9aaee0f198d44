"""A Table I task as typed data: instruction, tags, scene generator and checker.

The checker is built from the drawn scene, because what the words mean depends on it: "the chip
bag on the left" is whichever chip bag the seed put on the left.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass

from langmp.checkers.base import TaskChecker
from langmp.errors import UnknownNameError
from langmp.sim.scene_script import SceneScript
from langmp.sim.scene_spec import SceneSpec


class Dynamics(enum.Enum):
    """The reactive-adaptation families (the paper's Tables II and III): ``--tasks moving``,
    ``--tasks dynamic``."""

    MOVING = "moving"
    """A target moves while the arm moves (Table II)."""
    DYNAMIC = "dynamic"
    """An obstacle appears on the path, or is removed, while the arm moves (Table III)."""


class Tag(enum.Enum):
    """Table I's category tags."""

    SEMANTIC = "semantic understanding"
    OBSTACLE = "obstacle awareness"
    SPATIAL = "spatial reasoning"

    @classmethod
    def parse(cls, text: str) -> Tag:
        """A tag by its words or its short name (``semantic``, ``obstacle``, ``spatial``)."""
        lowered = text.strip().lower()
        for tag in cls:
            if lowered in (tag.value, tag.name.lower(), tag.value.split()[0]):
                return tag
        raise UnknownNameError(
            f"unknown tag {text!r}; tags: " + ", ".join(repr(t.value) for t in cls)
        )


@dataclass(frozen=True)
class Task:
    """One row of Table I.

    ``scene(seed)`` draws the scene; ``make_checker(scene)`` builds a fresh checker for one
    episode in that scene, whose rule ``checker_line`` states in one line. ``objects(scene)``
    are the scene objects the instruction is about (the failure-mode rules compare perception
    and subtasks against them); ``paper_row`` is the Table I row it stands for, as the paper
    words it (None: not a row of the paper); ``approximations`` says what the simulation
    simplifies, or is empty. ``tags`` are the row's ticks in Table I's category columns; some
    rows (place the apple in the bowl) have none. ``script`` (a reactive task of ``dynamics``)
    draws what changes while the episode runs (``langmp.sim.scene_script``).
    """

    name: str
    instruction: str
    tags: frozenset[Tag]
    scene_name: str
    scene: Callable[[int], SceneSpec]
    make_checker: Callable[[SceneSpec], TaskChecker]
    checker_line: str
    objects: Callable[[SceneSpec], tuple[str, ...]]
    paper_row: str | None = None
    approximations: str = ""
    dynamics: Dynamics | None = None
    script: Callable[[SceneSpec, int], SceneScript] | None = None

    @property
    def tag_names(self) -> tuple[str, ...]:
        """The tags' words, in Table I's column order."""
        return tuple(t.value for t in Tag if t in self.tags)
