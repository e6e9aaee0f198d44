"""The command line's policy strings: one parser each for --judge and --detector."""

from __future__ import annotations

import pytest

from langmp.agent.specs import (
    DetectorSpec,
    JudgeSpec,
    describe_policy,
    is_rule_based,
    parse_detector,
    parse_judge,
)
from langmp.errors import InvalidInputError


@pytest.mark.parametrize("text", ["none", "None", "off", "OFF", "", "   "])
def test_every_no_judge_string_disables_the_judge(text: str) -> None:
    spec = parse_judge(text)
    assert spec == JudgeSpec("none") and not spec.enabled


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("human", JudgeSpec("human")),
        (" Human ", JudgeSpec("human")),
        ("human:/tmp/answers", JudgeSpec("manual", "manual:/tmp/answers")),
        ("vlm:openai:gpt-5.2", JudgeSpec("vlm", "openai:gpt-5.2")),
        ("VLM:gemini:Gemini-X", JudgeSpec("vlm", "gemini:Gemini-X")),
    ],
)
def test_judges(text: str, expected: JudgeSpec) -> None:
    assert parse_judge(text) == expected and expected.enabled


@pytest.mark.parametrize("text", ["oracle", "vlm:", "human:", "openai:gpt-5.2"])
def test_bad_judge_strings_say_what_is_valid(text: str) -> None:
    with pytest.raises(InvalidInputError, match="vlm:MODEL"):
        parse_judge(text)


def test_detector_strings() -> None:
    assert parse_detector("sim") == parse_detector(" SIM ") == DetectorSpec("sim")
    assert parse_detector("vlm:gemini:gemini-robotics-er-1.5-preview") == DetectorSpec(
        "vlm", "gemini:gemini-robotics-er-1.5-preview"
    )
    for bad in ("", "yolo", "vlm:", "gemini:gemini-robotics-er-1.5-preview"):
        with pytest.raises(InvalidInputError, match="--detector"):
            parse_detector(bad)


def test_the_rule_based_planner_has_one_name() -> None:
    assert is_rule_based("rule-based") and is_rule_based(" Rule-Based ")
    assert is_rule_based("rule-based planner")  # what summary.json records
    for other in ("builtin", "rules", "rule_based", "openai:gpt-5.2"):
        assert not is_rule_based(other)
    assert describe_policy("rule-based") == "rule-based planner"
    assert describe_policy("openai:gpt-5.2") == "openai:gpt-5.2"
