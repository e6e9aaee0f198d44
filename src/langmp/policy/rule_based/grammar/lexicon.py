"""The grammar's vocabulary: the canonical verbs and the phrases that mean them, the words
that name objects (categories, synonyms, tools) and places (destinations, the table, directions),
and the words of the qualifiers that pick one object of several.

"left" is +y and "right" is -y, the robot's left and right, as the scene description numbers
duplicates.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Final

from langmp.policy.subtask import Direction, Relation, Shape


class Verb(StrEnum):
    """The grammar's canonical verbs: what one clause asks for. They are not the template's
    ``Action``s: the decomposer compiles each into subtasks (PICK into GRASP then LIFT, MOVE a
    way into a PUSH, OPEN into GRASP then OPEN). The value is the word messages use."""

    KNOCK_OVER = "knock_over"
    PICK = "pick"
    PLACE = "place"
    MOVE = "move"
    DROP = "drop"
    INSERT = "insert"
    PUSH = "push"
    WIPE = "wipe"
    STIR = "stir"
    HANG = "hang"
    OPEN = "open"
    CLOSE = "close"
    SLIDE = "slide"
    PRESS = "press"
    DRAW = "draw"


# Canonical verbs and the phrases that mean them (longest phrases are tried first).
VERB_PHRASES: Final[dict[Verb, tuple[str, ...]]] = {
    Verb.KNOCK_OVER: ("knock over", "knock down", "tip over", "topple", "push over", "knock"),
    Verb.PICK: (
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
    Verb.PLACE: ("place", "put", "set", "lay", "position", "stack", "return"),
    Verb.MOVE: ("move", "bring", "carry", "transfer", "transport", "relocate", "deliver", "fetch"),
    Verb.DROP: ("drop", "throw", "toss", "release", "let go of", "dump"),
    Verb.INSERT: ("insert", "plug", "slot", "stick", "fit"),
    Verb.PUSH: ("push", "shove", "nudge", "poke"),
    Verb.WIPE: ("wipe", "clean", "scrub", "polish", "dust", "rub", "mop", "sweep"),
    Verb.STIR: ("stir", "mix", "whisk", "swirl"),
    Verb.HANG: ("hang", "hook", "suspend"),
    Verb.OPEN: ("open", "pull open", "pull out", "unplug", "uncap", "unscrew", "twist off"),
    Verb.CLOSE: ("close", "shut", "push in", "cap"),
    Verb.SLIDE: ("slide", "drag", "scoot"),
    Verb.PRESS: ("press", "push down", "tap", "click", "hit", "poke down"),
    Verb.DRAW: ("draw", "sketch", "trace", "write", "doodle", "paint"),
}

PLACE_VERBS: Final = frozenset({Verb.PLACE, Verb.MOVE, Verb.DROP, Verb.INSERT, Verb.HANG})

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
DESTINATIONS: Final[tuple[tuple[str, Preposition], ...]] = (
    ("to the center of", Preposition.CENTER),
    ("to the centre of", Preposition.CENTER),
    ("to the middle of", Preposition.CENTER),
    ("in the center of", Preposition.CENTER),
    ("in the centre of", Preposition.CENTER),
    ("in the middle of", Preposition.CENTER),
    ("on top of", Preposition.ON),
    ("to the left of", Preposition.LEFT_OF),
    ("to the right of", Preposition.RIGHT_OF),
    ("in front of", Preposition.FRONT_OF),
    ("next to", Preposition.NEAR),
    ("close to", Preposition.NEAR),
    ("beside", Preposition.NEAR),
    ("near", Preposition.NEAR),
    ("onto", Preposition.ON),
    ("into", Preposition.IN),
    ("inside", Preposition.IN),
    ("on", Preposition.ON),
    ("in", Preposition.IN),
    ("over", Preposition.ON),
    ("towards", Preposition.TOWARDS),
    ("toward", Preposition.TOWARDS),
    ("to", Preposition.TO),
    ("behind", Preposition.BEHIND),
    ("at", Preposition.ON),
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


SUPERLATIVE_WORDS: Final = {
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
ORDINAL_WORDS: Final = {"first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "last": -1}


SOURCE_VERBS: Final = frozenset({Verb.PICK, Verb.OPEN})
"""Verbs whose object may say where it comes from: "take the tissue out of the dispenser"."""


def to_singular(word: str) -> str:
    if word.endswith("ies") and len(word) > 4:
        return word[:-3] + "y"
    if word.endswith(("ches", "shes", "xes", "sses")):
        return word[:-2]
    if word.endswith("s") and not word.endswith("ss") and len(word) > 3:
        return word[:-1]
    return word
