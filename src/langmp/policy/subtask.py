"""The paper's subtask template: ``ACTION(object)``, ``ACTION(object) TO (object)``, ``done``.

Inside the project a subtask is typed: an ``Action`` (or an ``UnknownVerb`` a model proposed,
kept for model generators), and at most one qualifier: a push ``Direction``, a placement
``Relation`` or a drawn ``Shape``. Text exists only at the model boundary: ``Subtask.text``
writes it (``PUSH_LEFT(mug)``, ``PLACE_NEAR(spoon) TO (plate)``) and ``parse_subtask`` reads
it. Validation checks names against the scene, so a model that names an object the scene lacks
is told exactly which names exist (the decomposer's corrective retry sends that message back).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from enum import Enum, StrEnum
from typing import Final

import numpy as np
from numpy.typing import NDArray

from langmp.errors import PlanningError, UnknownObjectError
from langmp.perception.scene import SceneState
from langmp.policy.goal import TABLE_NAME, resolve_name, table_place, table_place_names

DONE: Final = "done"
TABLE: Final = TABLE_NAME
"""The target that is the robot's table, not a scene object: ``PLACE(can) TO (table)`` sets the
can down at the table's center, ``PLACE_LEFT_OF(can) TO (table)`` on the table's left half.
The table's named places (``TablePoint``: "table center", "table far-left corner") are targets
too, and the table is the object of ``DRAW(table)`` and ``WIPE(table)``."""
TABLE_OBJECT_ACTIONS: Final = frozenset({"DRAW", "WIPE"})
"""Verbs whose object may be the table or one of its places (they act on its surface)."""

_TEMPLATE = re.compile(
    r"^\s*(?P<action>[A-Za-z][A-Za-z _-]*?)\s*\(\s*(?P<object>[^()]+?)\s*\)"
    r"(?:\s+(?:TO|to|To)\s*\(\s*(?P<target>[^()]+?)\s*\))?\s*\.?\s*$"
)


class SubtaskFormatError(PlanningError):
    """Text that is not ``ACTION(object)``, ``ACTION(object) TO (object)`` or ``done``."""


class Action(StrEnum):
    """The verbs the project knows; the value is the template's upper-case spelling."""

    GRASP = "GRASP"
    PICK = "PICK"
    LIFT = "LIFT"
    MOVE = "MOVE"
    CARRY = "CARRY"
    PLACE = "PLACE"
    PUT = "PUT"
    DROP = "DROP"
    INSERT = "INSERT"
    HANG = "HANG"
    RELEASE = "RELEASE"
    PUSH = "PUSH"
    PULL = "PULL"
    SLIDE = "SLIDE"
    KNOCK_OVER = "KNOCK_OVER"
    WIPE = "WIPE"
    STIR = "STIR"
    POUR = "POUR"
    ROTATE = "ROTATE"
    PRESS = "PRESS"
    OPEN = "OPEN"
    CLOSE = "CLOSE"
    DRAW = "DRAW"
    DONE = "DONE"


ACTION_ALIASES: Final[dict[str, Action]] = {
    "GRAB": Action.PICK,
    "TAKE": Action.PICK,
    "RAISE": Action.LIFT,
    "BRING": Action.MOVE,
    "TRANSFER": Action.MOVE,
    "SET": Action.PLACE,
    "CLEAN": Action.WIPE,
    "KNOCK": Action.KNOCK_OVER,
    "TOPPLE": Action.KNOCK_OVER,
    "TIP_OVER": Action.KNOCK_OVER,
    "TURN": Action.ROTATE,
}
"""Paraphrases a model writes, read as the project's verb (the text then uses that verb)."""


@dataclass(frozen=True)
class UnknownVerb:
    """A verb a model decomposer proposed that the project has no ``Action`` for ("FLIP").

    Model generators only need its text; the rule-based generator refuses it by name.
    """

    verb: str

    def __str__(self) -> str:
        return self.verb


class Direction(Enum):
    """A direction on the table as a unit (x, y) vector in the robot base frame."""

    LEFT = (0.0, 1.0)
    RIGHT = (0.0, -1.0)
    FORWARD = (1.0, 0.0)
    BACK = (-1.0, 0.0)

    @property
    def unit_xy(self) -> NDArray[np.float64]:
        return np.asarray(self.value, dtype=np.float64)


class Relation(StrEnum):
    """Where beside the target a placement goes (``PLACE_LEFT_OF(a) TO (b)``)."""

    NEAR = "NEAR"
    LEFT_OF = "LEFT_OF"
    RIGHT_OF = "RIGHT_OF"
    FRONT_OF = "FRONT_OF"
    BEHIND = "BEHIND"

    @property
    def side(self) -> Direction | None:
        """The side of the target, in the base frame; None for NEAR (the caller picks)."""
        return _RELATION_SIDES[self]


_RELATION_SIDES: Final[dict[Relation, Direction | None]] = {
    Relation.NEAR: None,
    Relation.LEFT_OF: Direction.LEFT,
    Relation.RIGHT_OF: Direction.RIGHT,
    Relation.FRONT_OF: Direction.BACK,  # in front of = between it and the robot
    Relation.BEHIND: Direction.FORWARD,
}


class Shape(StrEnum):
    """Shapes a DRAW subtask can trace."""

    CIRCLE = "CIRCLE"
    SQUARE = "SQUARE"
    RECTANGLE = "RECTANGLE"
    TRIANGLE = "TRIANGLE"
    LINE = "LINE"
    ZIGZAG = "ZIGZAG"
    STAR = "STAR"
    WAVE = "WAVE"


Qualifier = Direction | Relation | Shape
"""The one optional qualifier of a subtask's action."""


@dataclass(frozen=True)
class Subtask:
    """One step of a task.

    ``action`` is the verb; ``qualifier`` its direction, relation or shape, if any; ``object``
    the scene name of the manipulated object; ``target`` the scene name of the second object of
    ``ACTION(a) TO (b)``, else None. ``done`` marks the end of the task (no object then).
    """

    action: Action | UnknownVerb
    object: str | None
    target: str | None = None
    done: bool = False
    reason: str = ""
    qualifier: Qualifier | None = None

    @property
    def goal_object(self) -> str | None:
        """What anchors the DMP goal: the ``TO`` target if any, else the object. The table or
        one of its places anchors at that point of the table (``goal.goal_anchor_of``)."""
        return self.target if self.target is not None else self.object

    @property
    def direction(self) -> Direction | None:
        return self.qualifier if isinstance(self.qualifier, Direction) else None

    @property
    def relation(self) -> Relation | None:
        return self.qualifier if isinstance(self.qualifier, Relation) else None

    @property
    def shape(self) -> Shape | None:
        return self.qualifier if isinstance(self.qualifier, Shape) else None

    @property
    def verb(self) -> str:
        """The template's verb: the action and its qualifier ("PUSH_LEFT", "PLACE_NEAR")."""
        if self.qualifier is None:
            return str(self.action)
        suffix = self.qualifier.name if isinstance(self.qualifier, Direction) else self.qualifier
        return f"{self.action}_{suffix}"

    @property
    def text(self) -> str:
        """The template form, for prompts and logs."""
        if self.done:
            return DONE
        if self.target is not None:
            return f"{self.verb}({self.object}) TO ({self.target})"
        return f"{self.verb}({self.object})"

    def __str__(self) -> str:
        return self.text


def done_subtask(reason: str = "") -> Subtask:
    return Subtask(action=Action.DONE, object=None, done=True, reason=reason)


def normalize_action(action: str) -> str:
    """Upper case, words joined by underscores: "knock over" -> "KNOCK_OVER"."""
    words = re.split(r"[\s_-]+", action.strip())
    return "_".join(word.upper() for word in words if word)


def _qualifier(text: str) -> Qualifier | None:
    for kind in (Relation, Shape):
        if text in kind.__members__:
            return kind[text]
    if text in Direction.__members__:
        return Direction[text]
    return None


def parse_action(verb: str) -> tuple[Action | UnknownVerb, Qualifier | None]:
    """The action and qualifier of a template verb: "push left" -> (PUSH, LEFT).

    Known verbs and their aliases are tried longest first, so "KNOCK_OVER" is one action; a
    verb with an unknown word is kept whole as an ``UnknownVerb``.
    """
    name = normalize_action(verb)
    words = name.split("_")
    for cut in range(len(words), 0, -1):
        head, tail = "_".join(words[:cut]), "_".join(words[cut:])
        action = Action.__members__.get(head) or ACTION_ALIASES.get(head)
        if action is None or action is Action.DONE:
            continue
        if not tail:
            return action, None
        qualifier = _qualifier(tail)
        if qualifier is not None:
            return action, qualifier
    return UnknownVerb(name), None


def parse_subtask(text: str, reason: str = "") -> Subtask:
    """Parse the template without a scene; object names are kept as written (stripped)."""
    stripped = text.strip().strip("`").strip()
    if stripped.rstrip(".").lower() == DONE:
        return done_subtask(reason)
    match = _TEMPLATE.match(stripped)
    if match is None:
        raise SubtaskFormatError(
            f"subtask {text!r} does not fit the template; write ACTION(object), "
            "ACTION(object) TO (object), or done"
        )
    target = match.group("target")
    action, qualifier = parse_action(match.group("action"))
    return Subtask(
        action=action,
        object=match.group("object").strip(),
        target=target.strip() if target else None,
        reason=reason,
        qualifier=qualifier,
    )


def validate_subtask(subtask: Subtask, scene: SceneState) -> Subtask:
    """Use the scene's names (or ``TABLE``); raise ``UnknownObjectError`` listing the valid ones
    if unknown."""
    if subtask.done:
        return subtask
    if subtask.object is None:
        raise SubtaskFormatError(f"subtask {subtask.text!r} has no object")
    names = ", ".join((*scene.names, *table_place_names()))
    try:
        obj = place_name(subtask.object, scene)
        if obj is None:
            obj = resolve_name(subtask.object, scene)
        elif str(subtask.action) not in TABLE_OBJECT_ACTIONS:
            raise SubtaskFormatError(
                f"subtask {subtask.text!r}: the table is the object only of "
                + ", ".join(f"{verb}(table)" for verb in sorted(TABLE_OBJECT_ACTIONS))
                + "; otherwise it is a place to move an object TO, as in PLACE(object) TO "
                "(table center)"
            )
        target = subtask.target
        if target is not None:
            target = place_name(target, scene) or resolve_name(target, scene)
    except UnknownObjectError as error:
        raise UnknownObjectError(
            f"subtask {subtask.text!r}: {error}. Use one of these names exactly: {names}"
        ) from None
    return replace(subtask, object=obj, target=target)


def place_name(name: str, scene: SceneState) -> str | None:
    """The canonical name of the table or a table place ``name`` is ("table", "table center"),
    or None when it names no such place (or names a scene object)."""
    point = table_place(name, scene)
    if point is None:
        return None
    return TABLE if " ".join(name.lower().split()).removeprefix("the ") == TABLE else point.text


def parse_and_validate(text: str, scene: SceneState, reason: str = "") -> Subtask:
    """``parse_subtask`` then ``validate_subtask``."""
    return validate_subtask(parse_subtask(text, reason), scene)
