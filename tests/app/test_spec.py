"""The command line's inputs: one parser each for the policy strings, and input limits."""

from __future__ import annotations

import pytest

from langmp.config.run import validate_fps, validate_instruction, validate_seed
from langmp.config.spec import (
    DetectorSpec,
    JudgeSpec,
    PolicySource,
    PolicySpec,
    parse_detector,
    parse_judge,
    parse_policy,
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
    assert parse_policy("rule-based", "--generator") == PolicySource()
    assert parse_policy(" Rule-Based ", "--generator").rule_based
    assert parse_policy("rule-based planner", "--generator").rule_based  # summary.json's name
    assert PolicySource().describe() == "rule-based planner"
    assert parse_policy("openai:gpt-5.2", "--generator").describe() == "openai:gpt-5.2"
    for other in ("builtin", "rules", "rule_based"):
        with pytest.raises(InvalidInputError, match="--generator"):
            parse_policy(other, "--generator")


def test_policy_spec_names_its_ablation() -> None:
    assert PolicySpec.parse().ablation == "J/F"
    assert PolicySpec.parse(judge="human").ablation == "full"
    assert PolicySpec.parse(judge="human", decomposer_free=True).ablation == "D/F"
    assert PolicySpec.parse(decomposer_free=True).ablation == "D/F + J/F"
    assert PolicySpec.parse(decomposer_free=True).decomposer is None


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty"),
        ("   ", "empty"),
        ("x" * 2001, "2001 characters"),
        ("put the cube\x1b[31m on the plate", "control characters"),
        ("put the cube\non the plate", "control characters"),
        ("put\u200b the cube on the plate", "control characters"),
    ],
)
def test_bad_instructions_are_refused_with_the_limit(text: str, message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        validate_instruction(text)


def test_instruction_limits_keep_ordinary_text() -> None:
    assert validate_instruction("  put the cube on the plate ") == "put the cube on the plate"
    assert validate_instruction("把香蕉放在盘子上") == "把香蕉放在盘子上"


@pytest.mark.parametrize("seed", [-1, 2**32, 2**64])
def test_seeds_outside_32_bits_are_refused(seed: int) -> None:
    with pytest.raises(InvalidInputError, match="--seed"):
        validate_seed(seed)
    assert validate_seed(0) == 0 and validate_seed(2**32 - 1) == 2**32 - 1


@pytest.mark.parametrize("fps", [0.0, -5.0, float("nan"), float("inf"), 1000.0])
def test_bad_frame_rates_are_refused(fps: float) -> None:
    with pytest.raises(InvalidInputError, match="--fps"):
        validate_fps(fps)
