"""Each scene object's kind and the other names a task may call it by.

A user says "cube" where the detector says "box". The model prompts list both, from the same
synonym and category tables the rule-based grammar reads, so both policies share one vocabulary.
"""

from __future__ import annotations

from langmp.perception.scene import SceneState
from langmp.policy.rule_based.grammar.lexicon import CATEGORIES, SYNONYMS


def other_names(label: str) -> tuple[str, ...]:
    """Words that may name an object labelled ``label`` ("cube" and "block" for "box")."""
    return tuple(
        sorted(word for word, meant in SYNONYMS.items() if label in meant and word != label)
    )


def kinds_of(label: str) -> tuple[str, ...]:
    """The categories ``label`` belongs to ("fruit" for "banana")."""
    return tuple(sorted(kind for kind, members in CATEGORIES.items() if label in members))


def describe_names(scene: SceneState) -> str:
    """One line per label in ``scene``: its kinds and its other names, for the prompts."""
    lines = ["Object kinds and other names (the task may use any of them):"]
    for label in sorted({obj.label for obj in scene.objects}):
        kinds = kinds_of(label)
        names = other_names(label)
        parts = [f"a {' or '.join(kinds)}" if kinds else f"a {label}"]
        if names:
            parts.append("also called " + ", ".join(names))
        lines.append(f"- {label}: " + "; ".join(parts) + ".")
    if len(lines) == 1:
        return "Object kinds and other names: no objects."
    return "\n".join(lines)
