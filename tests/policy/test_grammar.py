"""The instruction grammar: paraphrases, categories and spatial qualifiers, on a hand-made scene."""

from __future__ import annotations

import pytest
from scenes import banana_scene, fruit_scene, obj, scene

from langmp.policy.rule_based.decomposer import compile_task
from langmp.policy.rule_based.grammar.parser import InstructionParseError, parse_instruction
from langmp.policy.subtask import Action


@pytest.mark.parametrize(
    "text",
    [
        "put the banana on the plate",
        "Place the banana onto the plate.",
        "please move the banana to the plate",
        "could you bring the banana over to the plate",
        "pick up the banana and put it on the plate",
        "grab the banana, then set it on top of the plate",
        "transfer the banana onto the dish",
        "put the banana in the center of the plate",
    ],
)
def test_paraphrases_of_put_banana_on_plate(text: str) -> None:
    plan = compile_task(text, banana_scene())
    assert [s.text for s in plan] == ["GRASP(banana)", "PLACE(banana) TO (plate)"]


@pytest.mark.parametrize(
    ("text", "grasped"),
    [
        ("pick up the fruit in the middle", "banana"),
        ("pick up the leftmost fruit", "apple"),
        ("grab the rightmost fruit", "orange"),
        ("take the can on the left", "can 1"),
        ("pick the right can", "can 2"),
        ("pick up the can which is to the right of the banana", "can 1"),
        ("pick the fruit that is near the pear", "banana"),
        ("pick up the nearest can", "can 2"),
        ("lift the lonely object", "plate"),
        ("pick the pear up", "pear"),
        ("get the second can", "can 2"),
        ("get the first can", "can 1"),
    ],
)
def test_qualifiers_pick_the_right_object(text: str, grasped: str) -> None:
    plan = compile_task(text, fruit_scene())
    assert plan[0].text == f"GRASP({grasped})"
    assert plan[-1].action is Action.LIFT


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("wipe the plate", ["GRASP(sponge)", "CARRY(sponge) TO (plate)", "WIPE(plate)"]),
        (
            "clean the dish with the sponge",
            ["GRASP(sponge)", "CARRY(sponge) TO (plate)", "WIPE(plate)"],
        ),
        ("wipe the table with the sponge", ["GRASP(sponge)", "WIPE(sponge)"]),
        ("stir the mug", ["GRASP(spoon)", "CARRY(spoon) TO (mug)", "STIR(mug)"]),
        ("knock over the mug", ["KNOCK_OVER(mug)"]),
        ("push the mug to the left", ["PUSH_LEFT(mug)"]),
        ("push the sponge towards the plate", ["PUSH(sponge) TO (plate)"]),
        ("slide the sponge forward", ["SLIDE_FORWARD(sponge)"]),
        ("press the button", ["PRESS(button)"]),
        ("drop the spoon into the mug", ["GRASP(spoon)", "DROP(spoon) TO (mug)"]),
        ("insert the spoon in the mug", ["GRASP(spoon)", "INSERT(spoon) TO (mug)"]),
        ("hang the spoon on the mug", ["GRASP(spoon)", "HANG(spoon) TO (mug)"]),
        ("open the mug", ["GRASP(mug)", "OPEN(mug)"]),
        ("close the mug", ["CLOSE(mug)"]),
        (
            "draw a square on the plate",
            ["GRASP(marker)", "CARRY(marker) TO (plate)", "DRAW_SQUARE(plate)"],
        ),
        ("draw a circle", ["GRASP(marker)", "DRAW_CIRCLE(marker)"]),
        ("put the spoon next to the plate", ["GRASP(spoon)", "PLACE_NEAR(spoon) TO (plate)"]),
    ],
)
def test_verbs_expand_into_subtasks(text: str, expected: list[str]) -> None:
    kitchen = scene(
        obj("sponge", (0.45, 0.2), (0.09, 0.06, 0.03), 0.0),
        obj("plate", (0.6, -0.15), (0.22, 0.22, 0.015), None),
        obj("mug", (0.4, -0.2), (0.08, 0.08, 0.09), None),
        obj("spoon", (0.6, 0.15), (0.15, 0.035, 0.012), 0.5),
        obj("button", (0.35, 0.3), (0.04, 0.04, 0.02), None),
        obj("marker", (0.5, 0.0), (0.018, 0.018, 0.13), None),
    )
    assert [s.text for s in compile_task(text, kitchen)] == expected


def test_already_held_object_is_not_grasped_again() -> None:
    held = banana_scene()
    held = scene(*held.objects, pose=(0.55, 0.2, 0.06, 0.3, 1.0), held="banana")
    assert [s.text for s in compile_task("put the banana on the plate", held)] == [
        "PLACE(banana) TO (plate)"
    ]


@pytest.mark.parametrize("text", ["", "dance", "sing a song about the plate"])
def test_unparseable_instructions_say_what_is_known(text: str) -> None:
    with pytest.raises(InstructionParseError, match="put the banana on the plate"):
        parse_instruction(text)


def test_unknown_object_lists_the_scene() -> None:
    with pytest.raises(Exception, match="objects are: banana, bottle, plate"):
        compile_task("put the kiwi on the plate", banana_scene())


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("move the banana to the center of the table", "PLACE(banana) TO (table)"),
        ("put the pear in the middle of the table", "PLACE(pear) TO (table)"),
        ("put the pear on the left side of the table", "PLACE_LEFT_OF(pear) TO (table)"),
        ("set the apple on the right of the table", "PLACE_RIGHT_OF(apple) TO (table)"),
        ("move the apple to the others", "PLACE_NEAR(apple) TO (banana)"),
        ("bring the lonely object to the rest", "PLACE_NEAR(plate) TO (banana)"),
        ("move the banana towards the plate", "PLACE_NEAR(banana) TO (plate)"),
    ],
)
def test_places_that_are_not_objects_are_destinations(text: str, expected: str) -> None:
    """The table (its center or a side) and "the others" as a group are places to go, not
    objects to find; "towards" ends beside the target, not on it."""
    assert compile_task(text, fruit_scene())[-1].text == expected


@pytest.mark.parametrize(
    ("text", "grasped"),
    [
        ("pick the can on the right of the table", "can 2"),
        ("pick the fruit on the left side of the table", "apple"),
        ("pick the can which is on the left of the table", "can 1"),
        ("pick up the fruit in the middle of the table", "banana"),
    ],
)
def test_a_part_of_the_table_says_which_object_to_pick(text: str, grasped: str) -> None:
    assert [s.text for s in compile_task(text, fruit_scene())] == [
        f"GRASP({grasped})",
        f"LIFT({grasped})",
    ]
