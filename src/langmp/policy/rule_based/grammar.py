"""A small grammar for tabletop instructions: verbs, object references and spatial qualifiers.

``parse_instruction`` turns free text into ``Intent`` clauses (verb, object reference,
destination reference and relation, shape, direction); ``resolve`` picks the scene object a
reference means, using only the perceived ``SceneState`` (labels and positions). Paraphrases are
handled by synonym tables and word-level matching, not by a list of known sentences.

Conventions: "left" is +y and "right" is -y (the robot's left and right, which is how the scene
description numbers duplicates), "near"/"nearest" alone means nearest to the robot's base, the
origin of the base frame (``langmp.robot``), measured in the table plane.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from enum import StrEnum
from typing import Final

import numpy as np

from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.subtask import Direction, Relation, Shape


class InstructionParseError(PlanningError):
    """The instruction has no verb or object the rule-based planner understands."""


class UnresolvedReferenceError(PlanningError):
    """A reference matches no object (or nothing fits its qualifiers) in the scene."""


# Canonical verbs and the phrases that mean them (longest phrases are tried first).
VERB_PHRASES: Final[dict[str, tuple[str, ...]]] = {
    "knock_over": ("knock over", "knock down", "tip over", "topple", "push over", "knock"),
    "pick": (
        "pick up",
        "pick",
        "grab",
        "grasp",
        "take out",
        "take",
        "lift",
        "raise",
        "get",
        "hold",
        "seize",
    ),
    "place": ("place", "put", "set", "lay", "position", "stack", "return"),
    "move": ("move", "bring", "carry", "transfer", "transport", "relocate", "deliver", "fetch"),
    "drop": ("drop", "throw", "toss", "release", "let go of", "dump"),
    "insert": ("insert", "plug", "slot", "stick", "fit"),
    "push": ("push", "shove", "nudge", "poke"),
    "wipe": ("wipe", "clean", "scrub", "polish", "dust", "rub", "mop", "sweep"),
    "stir": ("stir", "mix", "whisk", "swirl"),
    "hang": ("hang", "hook", "suspend"),
    "open": ("open", "pull open", "pull out", "unplug", "uncap", "unscrew", "twist off"),
    "close": ("close", "shut", "push in", "cap"),
    "slide": ("slide", "drag", "scoot"),
    "press": ("press", "push down", "tap", "click", "hit", "poke down"),
    "draw": ("draw", "sketch", "trace", "write", "doodle", "paint"),
}

PLACE_VERBS: Final = frozenset({"place", "move", "drop", "insert", "hang"})

STOP_WORDS: Final = frozenset(
    [
        "the",
        "a",
        "an",
        "some",
        "any",
        "this",
        "that",
        "these",
        "those",
        "please",
        "robot",
        "you",
        "could",
        "would",
        "will",
        "kindly",
        "now",
        "then",
        "up",
        "down",
        "object",
        "thing",
        "item",
        "one",
        "it",
        "its",
        "of",
        "with",
        "using",
        "from",
        "for",
        "and",
        "by",
        "to",
        "me",
        "my",
        "your",
        "which",
        "is",
        "are",
        "be",
        "there",
        "here",
    ]
)

CATEGORIES: Final[dict[str, frozenset[str]]] = {
    "fruit": frozenset(
        [
            "apple",
            "banana",
            "pear",
            "orange",
            "lemon",
            "lime",
            "peach",
            "plum",
            "strawberry",
            "grape",
            "mango",
            "kiwi",
            "cherry",
            "melon",
            "pineapple",
            "apricot",
        ]
    ),
    "vegetable": frozenset(
        ["carrot", "tomato", "potato", "cucumber", "pepper", "onion", "eggplant"]
    ),
    "food": frozenset(
        [
            "apple",
            "banana",
            "pear",
            "orange",
            "lemon",
            "bread",
            "toast",
            "chip",
            "bag",
            "chips",
            "cookie",
            "sandwich",
        ]
    ),
    "container": frozenset(
        ["bowl", "cup", "mug", "pan", "pot", "box", "basket", "bin", "jar", "plate", "tray"]
    ),
    "dish": frozenset(["plate", "bowl", "dish", "tray"]),
    "drink": frozenset(["can", "bottle", "cup", "mug", "soda"]),
    "utensil": frozenset(["spoon", "fork", "knife", "ladle", "spatula", "whisk"]),
    "cutlery": frozenset(["spoon", "fork", "knife"]),
    "toy": frozenset(["ball", "cube", "block", "box"]),
    "tool": frozenset(["sponge", "towel", "cloth", "rag", "brush", "marker", "pen", "spoon"]),
}

SYNONYMS: Final[dict[str, frozenset[str]]] = {
    "cube": frozenset({"box", "block"}),
    "block": frozenset({"box", "cube"}),
    "box": frozenset({"cube", "block"}),
    "dish": frozenset({"plate"}),
    "cloth": frozenset({"towel", "rag", "sponge"}),
    "rag": frozenset({"towel", "cloth", "sponge"}),
    "towel": frozenset({"cloth", "rag"}),
    "pen": frozenset({"marker"}),
    "marker": frozenset({"pen"}),
    "soda": frozenset({"can"}),
    "tin": frozenset({"can"}),
    "chips": frozenset({"chip bag"}),
    "bag": frozenset({"chip bag"}),
    "glass": frozenset({"cup"}),
    "toast": frozenset({"bread"}),
    "drawer": frozenset({"drawer"}),
    "stand": frozenset({"hanger"}),
    "rack": frozenset({"hanger"}),
}

WIPING_TOOLS: Final = ("sponge", "towel", "cloth", "rag", "brush", "tissue")
STIRRING_TOOLS: Final = ("spoon", "ladle", "whisk", "stick", "spatula", "fork")
DRAWING_TOOLS: Final = ("marker", "pen", "pencil", "crayon", "chalk")
SHAPES: Final = tuple(shape.lower() for shape in Shape)


class Preposition(StrEnum):
    """How a destination phrase relates the object to the destination."""

    ON = "on"
    CENTER = "center"
    IN = "in"
    TO = "to"
    TOWARDS = "towards"
    NEAR = "near"
    LEFT_OF = "left_of"
    RIGHT_OF = "right_of"
    FRONT_OF = "front_of"
    BEHIND = "behind"

    @property
    def relation(self) -> Relation | None:
        """The placement beside the destination this means, None for on/in/to: "towards" is
        near it (carried that way and set down short of it)."""
        if self is Preposition.TOWARDS:
            return Relation.NEAR
        return Relation.__members__.get(self.name)


# Destination phrases, longest first: phrase -> preposition.
DESTINATIONS: Final[tuple[tuple[str, str], ...]] = (
    ("to the center of", "center"),
    ("to the centre of", "center"),
    ("to the middle of", "center"),
    ("in the center of", "center"),
    ("in the centre of", "center"),
    ("in the middle of", "center"),
    ("on top of", "on"),
    ("to the left of", "left_of"),
    ("to the right of", "right_of"),
    ("in front of", "front_of"),
    ("next to", "near"),
    ("close to", "near"),
    ("beside", "near"),
    ("near", "near"),
    ("onto", "on"),
    ("into", "in"),
    ("inside", "in"),
    ("on", "on"),
    ("in", "in"),
    ("over", "on"),
    ("towards", "towards"),
    ("toward", "towards"),
    ("to", "to"),
    ("behind", "behind"),
    ("at", "on"),
)

TABLE_WORDS: Final = frozenset({"table", "tabletop", "surface", "counter", "desk"})
"""Words naming the table itself: a place to set things down, or to say where on it an object
is ("the chip bag on the left of the table"), never an object to find."""
SURFACES: Final = TABLE_WORDS | {"paper"}
"""Surfaces to wipe or draw on: the table, or paper lying on it; no scene object either."""
GROUP_WORDS: Final = frozenset({"other", "others", "rest", "group", "remaining"})
"""Words naming the scene's other objects as a group ("move the lonely object to the others")."""

DIRECTIONS: Final[dict[str, Direction]] = {
    "left": Direction.LEFT,
    "right": Direction.RIGHT,
    "forward": Direction.FORWARD,
    "forwards": Direction.FORWARD,
    "away": Direction.FORWARD,
    "back": Direction.BACK,
    "backward": Direction.BACK,
    "backwards": Direction.BACK,
}
"""Direction words, in the robot base frame."""


class Superlative(StrEnum):
    """Picks one object of a pool by position: "the leftmost can", "the nearest fruit"."""

    LEFTMOST = "leftmost"
    RIGHTMOST = "rightmost"
    MIDDLE = "middle"
    NEAREST = "nearest"
    FARTHEST = "farthest"
    LONELY = "lonely"


@dataclass(frozen=True)
class Ordinal:
    """ "the second can": 1-based, counted left to right like the scene description; -1 last."""

    n: int


@dataclass(frozen=True)
class Relative:
    """ "the can left of the bowl": the nearest object on that side of ``anchor``."""

    relation: Relation
    anchor: Reference


Qualifier = Superlative | Ordinal | Relative


@dataclass(frozen=True)
class Reference:
    """Words naming an object ("red can"), its qualifiers, and whether it is a pronoun ("it")."""

    words: tuple[str, ...]
    qualifiers: tuple[Qualifier, ...] = ()
    pronoun: bool = False

    @property
    def text(self) -> str:
        return " ".join(self.words) if self.words else ("it" if self.pronoun else "object")


@dataclass(frozen=True)
class Intent:
    """One clause: a canonical verb with its references."""

    verb: str
    obj: Reference | None
    destination: Reference | None = None
    relation: Preposition | None = None
    tool: Reference | None = None
    shape: Shape | None = None
    direction: Direction | None = None
    closed_gripper: bool = False
    """Said how to move, not what to hold: "with the gripper closed"."""


def normalize(text: str) -> str:
    text = text.lower().replace("’", "'")
    text = re.sub(r"[^a-z0-9' ]+", " ", text)
    text = re.sub(
        r"\b(pick|lift|take|get)\s+(the\s+|a\s+|an\s+)?(\w+(?:\s\w+)?)\s+up\b", r"\1 \3", text
    )
    text = re.sub(r"^(?:please |robot |can you |could you |would you |will you )+", "", text)
    # "the bag on the left" / "the fruit in the middle": a qualifier, not a destination
    text = re.sub(
        r"\b(?:on|at|in) the (far )?(left|right)\b(?!(?: side| part| half| end)? of)",
        r"\2most",
        text,
    )
    text = re.sub(r"\b(?:in|at) the (middle|center|centre)\b(?! of)", "middle", text)
    return re.sub(r"\s+", " ", text).strip()


def _find_verb(clause: str) -> tuple[str, str] | None:
    """(canonical verb, rest of the clause) for the earliest verb phrase in the clause."""
    best: tuple[int, int, str] | None = None
    for verb, phrases in VERB_PHRASES.items():
        for phrase in phrases:
            match = re.search(rf"\b{re.escape(phrase)}\b", clause)
            if match is None:
                continue
            key = (match.start(), -len(phrase), verb)
            if best is None or key < best:
                best = key
    if best is None:
        return None
    start, negative_length, verb = best
    return verb, clause[start - negative_length :].strip()


_CLAUSE_SPLIT = re.compile(r"\b(?:and then|then|after that|afterwards|and finally|finally)\b|,")


def _split_clauses(text: str) -> list[str]:
    parts: list[str] = []
    for piece in _CLAUSE_SPLIT.split(text):
        # "pick up the apple and put it in the bowl": split on "and" before a verb.
        sub = re.split(r"\band\b(?=\s+(?:" + "|".join(_all_verb_words()) + r")\b)", piece)
        parts.extend(s.strip() for s in sub if s.strip())
    return parts


def _all_verb_words() -> list[str]:
    words = {phrase.split()[0] for phrases in VERB_PHRASES.values() for phrase in phrases}
    return sorted(words, key=len, reverse=True)


_SUPERLATIVES: Final = {
    "leftmost": Superlative.LEFTMOST,
    "left": Superlative.LEFTMOST,
    "rightmost": Superlative.RIGHTMOST,
    "right": Superlative.RIGHTMOST,
    "middle": Superlative.MIDDLE,
    "center": Superlative.MIDDLE,
    "central": Superlative.MIDDLE,
    "centre": Superlative.MIDDLE,
    "nearest": Superlative.NEAREST,
    "closest": Superlative.NEAREST,
    "near": Superlative.NEAREST,
    "farthest": Superlative.FARTHEST,
    "furthest": Superlative.FARTHEST,
    "far": Superlative.FARTHEST,
    "lonely": Superlative.LONELY,
    "isolated": Superlative.LONELY,
    "alone": Superlative.LONELY,
    "single": Superlative.LONELY,
}
_ORDINALS: Final = {"first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "last": -1}


def _qualifiers(words: list[str]) -> tuple[list[str], list[Qualifier]]:
    """Pull ordinal and superlative qualifiers out of a word list."""
    keep: list[str] = []
    found: list[Qualifier] = []
    for word in words:
        if word in _ORDINALS:
            found.append(Ordinal(_ORDINALS[word]))
        elif word in _SUPERLATIVES:
            found.append(_SUPERLATIVES[word])
        else:
            keep.append(word)
    return keep, found


_RELATIVE = re.compile(
    r"\b(?:which|that|who)?\s*(?:is|are|sits|stands|lies)?\s*"
    r"(?P<rel>(?:(?:to|on|at|in) the )?(?:left|right)(?: side| part| half| end)? of|next to|near|"
    r"nearest to|closest to|close to|"
    r"in front of|behind)\s+(?P<anchor>.+)$"
)


_RELATIVE_WORDS: Final = (
    ("left", Relation.LEFT_OF),
    ("right", Relation.RIGHT_OF),
    ("front", Relation.FRONT_OF),
    ("behind", Relation.BEHIND),
)
_TABLE_PARTS: Final[dict[Relation, Superlative]] = {
    Relation.LEFT_OF: Superlative.LEFTMOST,
    Relation.RIGHT_OF: Superlative.RIGHTMOST,
    Relation.FRONT_OF: Superlative.NEAREST,
    Relation.BEHIND: Superlative.FARTHEST,
    Relation.NEAR: Superlative.MIDDLE,
}
"""The part of the table a relation to the table names, as the object's qualifier."""


def is_table(reference: Reference | None) -> bool:
    """Whether ``reference`` is the table itself ("the table", "the left of the table")."""
    return reference is not None and bool(reference.words) and set(reference.words) <= TABLE_WORDS


def is_group(reference: Reference | None) -> bool:
    """Whether ``reference`` names the other objects as a group ("the others", "the rest")."""
    return (
        reference is not None
        and bool(reference.words)
        and {_singular(w) for w in reference.words} <= GROUP_WORDS | {"object"}
    )


def parse_reference(text: str) -> Reference:
    """Words and qualifiers of one noun phrase ("the can which is to the right of the bowl")."""
    text = text.strip()
    qualifiers: list[Qualifier] = []
    table: tuple[str, ...] = ()
    relative = _RELATIVE.search(text)
    if relative is not None and relative.start() > 0:
        relation = relative.group("rel")
        kind = next(
            (r for word, r in _RELATIVE_WORDS if re.search(rf"\b{word}\b", relation)),
            Relation.NEAR,
        )
        anchor = parse_reference(relative.group("anchor"))
        if is_table(anchor):  # "on the left of the table": a part of it, not beside it
            qualifiers.append(_TABLE_PARTS[kind])
            table = anchor.words
        else:
            qualifiers.append(Relative(kind, anchor))
        text = text[: relative.start()].strip()
    words = [w for w in text.split() if w]
    pronoun = (
        any(w in ("it", "them", "that", "this") for w in words)
        and len([w for w in words if w not in STOP_WORDS]) == 0
    )
    words, ordinal = _qualifiers(words)
    qualifiers = ordinal + qualifiers
    content = tuple(w.rstrip("'s") if w.endswith("'s") else w for w in words if w not in STOP_WORDS)
    # "the left of the table" names that part of the table
    return Reference(content or table, tuple(qualifiers), pronoun)


def _split_destination(rest: str) -> tuple[str, Preposition | None, str | None]:
    """(object text, preposition, destination text), split at the first destination phrase."""
    best: tuple[int, int, str, str] | None = None
    for phrase, relation in DESTINATIONS:
        for match in re.finditer(rf"\b{re.escape(phrase)}\b", rest):
            start = match.start()
            before = rest[:start]
            # a relative clause qualifies the object instead: "the can which is to the right of"
            if re.search(r"\b(which|that|who)\s+(is|are)?\s*$", before) or re.search(
                r"\b(is|are)\s*$", before
            ):
                continue
            if start == 0:
                continue
            key = (start, -len(phrase), phrase, relation)
            if best is None or key < best:
                best = key
            break
    if best is None:
        return rest, None, None
    start, negative_length, _, relation = best
    return rest[:start].strip(), Preposition(relation), rest[start - negative_length :].strip()


_CLOSED_GRIPPER: Final = re.compile(
    r"\b(?:with|using)\s+(?:the\s+|a\s+|its\s+)?(?:gripper|fingers|hand|grippers)\s+"
    r"(?:closed|shut)\b|\b(?:with|using)\s+(?:the\s+|a\s+)?(?:closed|shut)\s+"
    r"(?:gripper|fingers|hand)\b"
)
"""A manner phrase: "with the gripper closed", "using closed fingers"."""


def _strip_manner(text: str) -> tuple[str, bool]:
    match = _CLOSED_GRIPPER.search(text)
    if match is None:
        return text, False
    return f"{text[: match.start()]} {text[match.end() :]}".strip(), True


def _strip_tool(text: str) -> tuple[str, str | None]:
    match = re.search(r"\b(?:with|using)\s+(?P<tool>.+)$", text)
    if match is None:
        return text, None
    return text[: match.start()].strip(), match.group("tool").strip()


SOURCE_VERBS: Final = frozenset({"pick", "open"})
"""Verbs whose object may say where it comes from: "take the tissue out of the dispenser"."""


def _strip_source(text: str) -> str:
    """The object without where it is taken from ("from the dispenser", "out of the box"):
    perception shows where it is, and the source's words would name the wrong object."""
    match = re.search(r"\b(?:out of|from)\s+\S", text)
    return text if match is None or match.start() == 0 else text[: match.start()].strip()


def parse_clause(clause: str) -> Intent:
    found = _find_verb(clause)
    if found is None:
        raise InstructionParseError(
            f"no action I know in {clause!r}; known verbs: " + ", ".join(sorted(VERB_PHRASES))
        )
    verb, rest = found
    rest, closed_gripper = _strip_manner(rest)
    rest, tool_text = _strip_tool(rest)
    if verb in SOURCE_VERBS:
        rest = _strip_source(rest)
    tool = parse_reference(tool_text) if tool_text else None
    shape = next((s for s in SHAPES if re.search(rf"\b{s}s?\b", rest)), None)
    direction = None
    direction_word = re.search(
        r"\b(?:to the |towards the |toward the )?(left|right|forward|forwards|away|back|backward|"
        r"backwards)\s*$",
        rest,
    )
    if verb in ("push", "slide", "move") and direction_word is not None:
        direction = DIRECTIONS[direction_word.group(1)]
        rest = rest[: direction_word.start()].strip()
    if verb == "draw":
        if shape is not None:
            rest = re.sub(rf"\b(?:a |an )?{shape}s?\b", " ", rest).strip()
        obj_text, relation, dest_text = _split_destination(" " + rest if rest else "")
        destination = parse_reference(dest_text) if dest_text else None
        return Intent(
            "draw",
            None,
            destination,
            relation,
            tool,
            Shape((shape or "circle").upper()),
            None,
            closed_gripper,
        )
    obj_text, relation, dest_text = _split_destination(rest)
    obj = parse_reference(obj_text) if obj_text else None
    destination = parse_reference(dest_text) if dest_text else None
    if destination is not None and not destination.words and not destination.pronoun:
        # "pick the can to the left": the qualifiers belong to the object
        if obj is not None:
            obj = Reference(obj.words, obj.qualifiers + destination.qualifiers, obj.pronoun)
        destination, relation = None, None
    if verb == "pick" and obj is not None and is_table(destination):
        # "pick the can in the center of the table": where it is, not where it goes
        assert destination is not None
        middle = (Superlative.MIDDLE,) if relation is Preposition.CENTER else ()
        obj = Reference(obj.words, obj.qualifiers + middle + destination.qualifiers, obj.pronoun)
        destination, relation = None, None
    placing = (
        Preposition.ON,
        Preposition.CENTER,
        Preposition.IN,
        Preposition.TO,
        Preposition.NEAR,
    )
    if verb == "pick" and destination is not None and relation in placing:
        verb = "place"
    if verb == "press" and obj is None:
        raise InstructionParseError(f"what should I press in {clause!r}?")
    return Intent(verb, obj, destination, relation, tool, None, direction, closed_gripper)


@functools.lru_cache(maxsize=256)
def parse_instruction(text: str) -> tuple[Intent, ...]:
    """Every clause of ``text`` as an ``Intent``; raises ``InstructionParseError`` if none.

    Cached: the command line checks the instruction before the run and the decomposer reads it
    at every step, and the result (frozen data) is parsed once."""
    normalized = normalize(text)
    if not normalized:
        if text.strip():
            raise InstructionParseError(
                f"the rule-based planner reads English instructions only, and {text!r} has no "
                "English words; write it in English (for example 'put the banana on the "
                "plate') or use a model with --decomposer MODEL"
            )
        raise InstructionParseError(
            "the instruction is empty; say what the robot should do, for example "
            "'put the banana on the plate'"
        )
    intents = []
    errors = []
    for clause in _split_clauses(normalized):
        try:
            intents.append(parse_clause(clause))
        except InstructionParseError as error:
            errors.append(str(error))
    if not intents:
        raise InstructionParseError(
            f"cannot understand {text!r}: {'; '.join(errors)}. Try for example "
            "'put the banana on the plate' or 'wipe the plate with the sponge'"
        )
    return tuple(intents)


# --- resolution against the scene -------------------------------------------------------------


def _singular(word: str) -> str:
    if word.endswith("ies") and len(word) > 4:
        return word[:-3] + "y"
    if word.endswith(("ches", "shes", "xes", "sses")):
        return word[:-2]
    if word.endswith("s") and not word.endswith("ss") and len(word) > 3:
        return word[:-1]
    return word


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
    singular = [_singular(w) for w in words]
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


def _apply(qualifier: Qualifier, pool: list[SceneObject], scene: SceneState) -> list[SceneObject]:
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


def _describe(qualifier: Qualifier) -> str:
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
