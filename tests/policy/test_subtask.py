"""The subtask template: parsing, validation against the scene, and the errors a model reads."""

from __future__ import annotations

import pytest
from scenes import banana_scene, fruit_scene

from langmp.errors import PlanningError, UnknownObjectError
from langmp.policy.rule_based.grammar.intent import Ordinal, Relative
from langmp.policy.rule_based.grammar.lexicon import Superlative
from langmp.policy.rule_based.grammar.parser import parse_reference
from langmp.policy.rule_based.motions.registry import builder_for
from langmp.policy.subtask import (
    Action,
    Direction,
    Relation,
    Shape,
    SubtaskFormatError,
    UnknownVerb,
    normalize_action,
    parse_and_validate,
    parse_subtask,
)


@pytest.mark.parametrize(
    ("text", "action", "obj", "target"),
    [
        ("GRASP(banana)", Action.GRASP, "banana", None),
        ("carry(banana) TO (plate)", Action.CARRY, "banana", "plate"),
        ("  Knock Over( bottle )  ", Action.KNOCK_OVER, "bottle", None),
        ("PLACE(banana) to (plate).", Action.PLACE, "banana", "plate"),
        ("`PUSH(can 1) TO (orange)`", Action.PUSH, "can 1", "orange"),
    ],
)
def test_parse_template_forms(text: str, action: Action, obj: str, target: str | None) -> None:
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


@pytest.mark.parametrize(
    ("text", "action", "qualifier"),
    [
        ("grab(banana)", Action.PICK, None),
        ("Take (banana)", Action.PICK, None),
        ("bring(banana) TO (plate)", Action.MOVE, None),
        ("tip over(bottle)", Action.KNOCK_OVER, None),
        ("PUSH_LEFT(mug)", Action.PUSH, Direction.LEFT),
        ("slide forward(sponge)", Action.SLIDE, Direction.FORWARD),
        ("PLACE_NEAR(spoon) TO (plate)", Action.PLACE, Relation.NEAR),
        ("place-left-of(spoon) TO (plate)", Action.PLACE, Relation.LEFT_OF),
        ("DRAW_SQUARE(plate)", Action.DRAW, Shape.SQUARE),
        ("KNOCK_OVER(bottle)", Action.KNOCK_OVER, None),
    ],
)
def test_paraphrases_and_qualifiers_parse_to_typed_actions(
    text: str, action: Action, qualifier: object
) -> None:
    subtask = parse_subtask(text)
    assert subtask.action is action and subtask.qualifier is qualifier
    assert parse_subtask(subtask.text) == subtask


def test_directions_are_base_frame_unit_vectors() -> None:
    assert Direction.LEFT.unit_xy.tolist() == [0.0, 1.0]
    assert Direction.FORWARD.unit_xy.tolist() == [1.0, 0.0]
    assert Relation.FRONT_OF.side is Direction.BACK and Relation.NEAR.side is None
    assert parse_subtask("PUSH_BACK(mug)").direction is Direction.BACK


@pytest.mark.parametrize(
    ("text", "verb"), [("FLIP(cup)", "FLIP"), ("push sideways(cup)", "PUSH_SIDEWAYS")]
)
def test_unknown_verbs_are_kept_for_model_generators(text: str, verb: str) -> None:
    subtask = parse_subtask(text)
    assert subtask.action == UnknownVerb(verb) and subtask.qualifier is None
    assert subtask.text == f"{verb}(cup)"


def test_the_rule_based_generator_refuses_an_unknown_verb_by_name() -> None:
    with pytest.raises(PlanningError, match=r"no motion for action 'FLIP'; it knows .*GRASP"):
        builder_for(UnknownVerb("FLIP"))


def test_ordinals_and_superlatives_are_typed() -> None:
    reference = parse_reference("the second can")
    assert reference.qualifiers == (Ordinal(2),) and reference.words == ("can",)
    assert parse_reference("the last can").qualifiers == (Ordinal(-1),)
    assert parse_reference("the leftmost fruit").qualifiers == (Superlative.LEFTMOST,)
    left_of = parse_reference("the can left of the bowl").qualifiers
    assert left_of == (Relative(Relation.LEFT_OF, parse_reference("the bowl")),)
