"""The subtask template: parsing, validation against the scene, and the errors a model reads."""

from __future__ import annotations

import pytest
from scenes import banana_scene, fruit_scene

from langmp.errors import UnknownObjectError
from langmp.policy.subtask import (
    SubtaskFormatError,
    normalize_action,
    parse_and_validate,
    parse_subtask,
)


@pytest.mark.parametrize(
    ("text", "action", "obj", "target"),
    [
        ("GRASP(banana)", "GRASP", "banana", None),
        ("carry(banana) TO (plate)", "CARRY", "banana", "plate"),
        ("  Knock Over( bottle )  ", "KNOCK_OVER", "bottle", None),
        ("PLACE(banana) to (plate).", "PLACE", "banana", "plate"),
        ("`PUSH(can 1) TO (orange)`", "PUSH", "can 1", "orange"),
    ],
)
def test_parse_template_forms(text: str, action: str, obj: str, target: str | None) -> None:
    subtask = parse_subtask(text)
    assert (subtask.action, subtask.object, subtask.target, subtask.done) == (
        action,
        obj,
        target,
        False,
    )
    assert subtask.goal_object == (target or obj)
    assert parse_subtask(subtask.text) == subtask


@pytest.mark.parametrize("text", ["done", "DONE", " Done. "])
def test_done(text: str) -> None:
    subtask = parse_subtask(text, reason="all placed")
    assert subtask.done and subtask.object is None and subtask.text == "done"


@pytest.mark.parametrize(
    "text", ["", "grasp the banana", "GRASP banana", "GRASP(a) TO b", "A(b)(c)"]
)
def test_malformed_subtasks_are_refused(text: str) -> None:
    with pytest.raises(SubtaskFormatError, match="template"):
        parse_subtask(text)


def test_validation_uses_scene_names_and_lists_them_when_unknown() -> None:
    scene = banana_scene()
    assert parse_and_validate("GRASP(The Banana)", scene).object == "banana"
    with pytest.raises(UnknownObjectError) as error:
        parse_and_validate("CARRY(banana) TO (bowl)", scene)
    message = str(error.value)
    assert "bowl" in message and "banana, bottle, plate" in message


def test_validation_resolves_unique_labels_and_rejects_ambiguous_ones() -> None:
    scene = fruit_scene()
    assert parse_and_validate("GRASP(can 2)", scene).object == "can 2"
    with pytest.raises(UnknownObjectError, match="ambiguous"):
        parse_and_validate("GRASP(can)", scene)


def test_normalize_action() -> None:
    assert normalize_action("knock over") == "KNOCK_OVER"
    assert normalize_action("place-near") == "PLACE_NEAR"
