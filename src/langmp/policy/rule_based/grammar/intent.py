"""What the parser makes of an instruction: one ``Intent`` per clause, whose object
references (``Reference``) carry the qualifiers that pick one object of several.
"""

from __future__ import annotations

from dataclasses import dataclass

from langmp.policy.rule_based.grammar.lexicon import (
    GROUP_WORDS,
    TABLE_WORDS,
    Preposition,
    Superlative,
    Verb,
    to_singular,
)
from langmp.policy.subtask import Direction, Relation, Shape


@dataclass(frozen=True)
class Ordinal:
    """ "the second can": 1-based, counted left to right like the scene description; -1 last."""

    n: int


@dataclass(frozen=True)
class Relative:
    """ "the can left of the bowl": the nearest object on that side of ``anchor``."""

    relation: Relation
    anchor: Reference


ReferenceQualifier = Superlative | Ordinal | Relative


@dataclass(frozen=True)
class Reference:
    """Words naming an object ("red can"), its qualifiers, and whether it is a pronoun ("it")."""

    words: tuple[str, ...]
    qualifiers: tuple[ReferenceQualifier, ...] = ()
    pronoun: bool = False

    @property
    def text(self) -> str:
        return " ".join(self.words) if self.words else ("it" if self.pronoun else "object")


@dataclass(frozen=True)
class Intent:
    """One clause: a canonical verb with its references."""

    verb: Verb
    obj: Reference | None
    destination: Reference | None = None
    relation: Preposition | None = None
    tool: Reference | None = None
    shape: Shape | None = None
    direction: Direction | None = None
    closed_gripper: bool = False
    """Said how to move, not what to hold: "with the gripper closed"."""


def is_table(reference: Reference | None) -> bool:
    """Whether ``reference`` is the table itself ("the table", "the left of the table")."""
    return reference is not None and bool(reference.words) and set(reference.words) <= TABLE_WORDS


def is_group(reference: Reference | None) -> bool:
    """Whether ``reference`` names the other objects as a group ("the others", "the rest")."""
    return (
        reference is not None
        and bool(reference.words)
        and {to_singular(w) for w in reference.words} <= GROUP_WORDS | {"object"}
    )
