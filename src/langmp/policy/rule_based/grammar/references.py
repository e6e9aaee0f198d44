"""Which scene object a reference means (``resolve``), from the perceived ``SceneState`` only
(labels and positions), and the check before a run that every object an instruction names can
be one of the scene's.

"near"/"nearest" alone means nearest to the robot's base, the origin of the base frame
(``langmp.robot``), measured in the table plane.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.rule_based.grammar.intent import (
    Ordinal,
    Reference,
    ReferenceQualifier,
    is_group,
    is_table,
)
from langmp.policy.rule_based.grammar.lexicon import (
    CATEGORIES,
    SURFACES,
    SYNONYMS,
    Superlative,
    to_singular,
)
from langmp.policy.rule_based.grammar.parser import InstructionParseError, parse_instruction


class UnresolvedReferenceError(PlanningError):
    """A reference matches no object (or nothing fits its qualifiers) in the scene."""


def _match_score(words: tuple[str, ...], obj: SceneObject) -> float:
    """How well the words name ``obj``: 3 exact name, 2 label words, 1 category/synonym, 0 none."""
    return _name_score(words, obj.name, obj.label)


def _name_score(words: tuple[str, ...], name: str, label: str) -> float:
    if not words:
        return 0.5
    phrase = " ".join(words)
    if phrase == name.lower():
        return 3.0
    label = label.lower()
    label_words = set(label.split())
    singular = [to_singular(w) for w in words]
    if " ".join(singular) == label or label in " ".join(singular):
        return 2.5
    nouns = [w for w in singular if not w.isdigit()]
    numbers = [w for w in words if w.isdigit()]
    if numbers and name.lower() != f"{label} {numbers[0]}":
        return 0.0
    best = 0.0
    for word in nouns:
        if word in label_words:
            best = max(best, 2.0)
        elif any(label == syn or syn in label_words for syn in SYNONYMS.get(word, ())):
            best = max(best, 1.5)
        elif word in CATEGORIES and (label in CATEGORIES[word] or label_words & CATEGORIES[word]):
            best = max(best, 1.0)
    return best


def candidates(
    reference: Reference, scene: SceneState, exclude: tuple[str, ...] = ()
) -> list[SceneObject]:
    objects = [o for o in scene.objects if o.name not in exclude]
    if not reference.words:
        return objects
    scores = [(_match_score(reference.words, o), o) for o in objects]
    top = max((s for s, _ in scores), default=0.0)
    if top <= 0.0:
        return []
    return [o for s, o in scores if s == top]


def _nearest_neighbor_gap(obj: SceneObject, scene: SceneState) -> float:
    others = [o for o in scene.objects if o.name != obj.name]
    if not others:
        return float("inf")
    return min(float(np.linalg.norm(obj.position_m[:2] - o.position_m[:2])) for o in others)


BASE_XY_M: Final = np.zeros(2)
"""The robot base in the table plane: the base frame's origin (``langmp.robot``)."""


def _apply(
    qualifier: ReferenceQualifier, pool: list[SceneObject], scene: SceneState
) -> list[SceneObject]:
    if not pool:
        return pool
    y = lambda o: float(o.position_m[1])  # noqa: E731
    from_base = lambda o: float(np.linalg.norm(o.position_m[:2] - BASE_XY_M))  # noqa: E731
    if isinstance(qualifier, Ordinal):
        # numbered like the scene description: left to right (decreasing y)
        ordered = sorted(pool, key=lambda o: -y(o))
        index = qualifier.n - 1 if qualifier.n > 0 else len(ordered) + qualifier.n
        return [ordered[index]] if 0 <= index < len(ordered) else []
    if isinstance(qualifier, Superlative):
        if qualifier is Superlative.LEFTMOST:
            return [max(pool, key=y)]
        if qualifier is Superlative.RIGHTMOST:
            return [min(pool, key=y)]
        if qualifier is Superlative.MIDDLE:
            ordered = sorted(pool, key=y)
            return [ordered[len(ordered) // 2]]
        if qualifier is Superlative.NEAREST:
            return [min(pool, key=from_base)]
        if qualifier is Superlative.FARTHEST:
            return [max(pool, key=from_base)]
        return [max(pool, key=lambda o: _nearest_neighbor_gap(o, scene))]
    anchor = resolve(qualifier.anchor, scene)
    rest = [o for o in pool if o.name != anchor.name]
    offset = lambda o: o.position_m[:2] - anchor.position_m[:2]  # noqa: E731
    side = qualifier.relation.side
    chosen = [o for o in rest if side is None or float(offset(o) @ side.unit_xy) > 0]
    if not chosen:
        return []
    return [min(chosen, key=lambda o: float(np.linalg.norm(offset(o))))]


def _describe(qualifier: ReferenceQualifier) -> str:
    if isinstance(qualifier, Ordinal):
        return "last" if qualifier.n == -1 else f"number {qualifier.n}"
    if isinstance(qualifier, Superlative):
        return qualifier.value
    return f"{qualifier.relation.value.lower().replace('_', ' ')} {qualifier.anchor.text!r}"


def resolve(
    reference: Reference,
    scene: SceneState,
    *,
    previous: SceneObject | None = None,
    exclude: tuple[str, ...] = (),
) -> SceneObject:
    """The one scene object ``reference`` means; ``UnresolvedReferenceError`` lists what exists."""
    if reference.pronoun and not reference.words:
        if previous is None:
            raise UnresolvedReferenceError(f"{reference.text!r} refers to nothing mentioned before")
        return previous
    pool = candidates(reference, scene, exclude)
    if not pool:
        raise UnresolvedReferenceError(
            f"no object matching {reference.text!r} in the scene; objects are: "
            + (", ".join(scene.names) or "none")
        )
    for qualifier in reference.qualifiers:
        pool = _apply(qualifier, pool, scene)
        if not pool:
            raise UnresolvedReferenceError(
                f"no {reference.text!r} is {_describe(qualifier)}"
                + f"; objects are: {', '.join(scene.names)}"
            )
    if len(pool) > 1:
        # Several equal matches and no qualifier: prefer the nearest to the gripper.
        tool = scene.end_effector.position_m[:2]
        pool = [min(pool, key=lambda o: float(np.linalg.norm(o.position_m[:2] - tool)))]
    return pool[0]


def find_tool(scene: SceneState, names: tuple[str, ...]) -> SceneObject | None:
    """The first scene object whose label is one of ``names`` (a sponge for wiping...)."""
    for name in names:
        for obj in scene.objects:
            if name in obj.label.lower().split() or obj.label.lower() == name:
                return obj
    return None


def check_instruction(text: str, labels: tuple[str, ...], names: tuple[str, ...]) -> None:
    """Refuse, before anything runs, an instruction the planner cannot parse or that names an
    object no scene object can be (by name, label, synonym or category)."""
    for intent in parse_instruction(text):
        for reference in (intent.obj, intent.destination, intent.tool):
            if reference is None or not reference.words or set(reference.words) & SURFACES:
                continue
            if reference is intent.destination and (is_table(reference) or is_group(reference)):
                continue
            if not any(
                _name_score(reference.words, name, label) > 0
                for name, label in zip(names, labels, strict=True)
            ):
                raise InstructionParseError(
                    f"nothing in the scene is a {reference.text!r}; its objects are: "
                    + ", ".join(names)
                )
