"""The paper's subtask template: ``ACTION(object)``, ``ACTION(object) TO (object)``, ``done``.

A subtask is what the decomposer hands the generator. Parsing is strict about the shape and
checked against the scene's object names, so a model that names an object the scene lacks is
told exactly which names exist (the decomposer's corrective retry sends that message back).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Final

from langmp.errors import PlanningError, UnknownObjectError
from langmp.perception.scene import SceneState

DONE: Final = "done"

_TEMPLATE = re.compile(
    r"^\s*(?P<action>[A-Za-z][A-Za-z _-]*?)\s*\(\s*(?P<object>[^()]+?)\s*\)"
    r"(?:\s+(?:TO|to|To)\s*\(\s*(?P<target>[^()]+?)\s*\))?\s*\.?\s*$"
)


class SubtaskFormatError(PlanningError):
    """Text that is not ``ACTION(object)``, ``ACTION(object) TO (object)`` or ``done``."""


@dataclass(frozen=True)
class Subtask:
    """One step of a task.

    ``action`` is an upper-case verb with underscores ("GRASP", "KNOCK_OVER"); ``object`` the
    scene name of the manipulated object; ``target`` the scene name of the second object of
    ``ACTION(a) TO (b)``, else None. ``done`` marks the end of the task (no object then).
    """

    action: str
    object: str | None
    target: str | None = None
    done: bool = False
    reason: str = ""

    @property
    def goal_object(self) -> str | None:
        """The object whose pose anchors the DMP goal: the ``TO`` target if any, else the object."""
        return self.target if self.target is not None else self.object

    @property
    def text(self) -> str:
        """The template form, for prompts and logs."""
        if self.done:
            return DONE
        if self.target is not None:
            return f"{self.action}({self.object}) TO ({self.target})"
        return f"{self.action}({self.object})"

    def __str__(self) -> str:
        return self.text


def done_subtask(reason: str = "") -> Subtask:
    return Subtask(action="DONE", object=None, done=True, reason=reason)


def normalize_action(action: str) -> str:
    """Upper case, words joined by underscores: "knock over" -> "KNOCK_OVER"."""
    words = re.split(r"[\s_-]+", action.strip())
    return "_".join(word.upper() for word in words if word)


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
    return Subtask(
        action=normalize_action(match.group("action")),
        object=match.group("object").strip(),
        target=target.strip() if target else None,
        reason=reason,
    )


def resolve_name(name: str, scene: SceneState) -> str:
    """The scene's unique name for ``name``: exact name, case-insensitive name, or unique label."""
    if name in scene.names:
        return name
    lowered = name.strip().lower().removeprefix("the ").strip()
    for candidate in scene.names:
        if candidate.lower() == lowered:
            return candidate
    return scene.get(lowered).name


def validate_subtask(subtask: Subtask, scene: SceneState) -> Subtask:
    """Use the scene's names; raise ``UnknownObjectError`` listing the valid ones if unknown."""
    if subtask.done:
        return subtask
    if subtask.object is None:
        raise SubtaskFormatError(f"subtask {subtask.text!r} has no object")
    try:
        obj = resolve_name(subtask.object, scene)
        target = resolve_name(subtask.target, scene) if subtask.target is not None else None
    except UnknownObjectError as error:
        raise UnknownObjectError(
            f"subtask {subtask.text!r}: {error}. Use one of these names exactly: "
            + ", ".join(scene.names)
        ) from None
    return Subtask(subtask.action, obj, target, False, subtask.reason)


def parse_and_validate(text: str, scene: SceneState, reason: str = "") -> Subtask:
    """``parse_subtask`` then ``validate_subtask``."""
    return validate_subtask(parse_subtask(text, reason), scene)
