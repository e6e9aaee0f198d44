"""Pure pieces of the model layer: JSON extraction, checks, backoff, Retry-After, images."""

from __future__ import annotations

import email.utils
import io
import math
import random

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from model_cases import Grasp
from PIL import Image
from pydantic import BaseModel, Field

from langmp.errors import InvalidInputError, ReplyValidationError
from langmp.models import ImageOptions, ModelRequest, ReplyLimits, RetryPolicy
from langmp.models.images import capped_size, decode_image, encode_image
from langmp.models.retry import Deadline, backoff_delay_s, parse_retry_after_s
from langmp.models.structured import (
    JSONNotFoundError,
    JSONTooDeepError,
    extract_json,
    non_finite_paths,
    parse_reply,
)
from langmp.models.usage import KNOWN_PRICES, price_for


@pytest.mark.parametrize(
    "text",
    [
        '{"a": 1, "b": [1, 2]}',
        'Sure, here it is:\n```json\n{"a": 1, "b": [1, 2]}\n```\nAnything else?',
        'I think {"a": 1, "b": [1, 2],} is right.',
        '```\n{"a": 1,\n "b": [1, 2,],\n}\n```',
        'The set {x} is empty. {"a": 1, "b": [1, 2]}',
    ],
)
def test_extract_json_finds_the_object(text: str) -> None:
    assert extract_json(text) == {"a": 1, "b": [1, 2]}


def test_extract_json_skips_braces_inside_strings() -> None:
    assert extract_json('note: {"why": "a } brace", "n": 2} done') == {"why": "a } brace", "n": 2}


@pytest.mark.parametrize("text", ["", "no json here", "[1, 2, 3]", '{"a": '])
def test_extract_json_reports_absence(text: str) -> None:
    with pytest.raises(JSONNotFoundError):
        extract_json(text)


def test_extract_json_tries_inner_objects_of_a_broken_outer_one() -> None:
    assert extract_json('{ broken {"a": 1} and {"b": 2} }') == {"a": 1}


@pytest.mark.parametrize(
    "text", ["[" * 1000, '{"a": ' * 900 + "1" + "}" * 900, '{"a": ' + "[" * 40 + "]" * 40 + "}"]
)
def test_extract_json_refuses_deep_nesting(text: str) -> None:
    with pytest.raises(JSONTooDeepError, match="max_depth=32"):
        extract_json(text)


def test_extract_json_accepts_nesting_up_to_the_limit() -> None:
    text = '{"a": ' + "[" * 3 + "1" + "]" * 3 + "}"
    assert extract_json(text, ReplyLimits(max_depth=4)) == {"a": [[[1]]]}
    with pytest.raises(JSONTooDeepError, match="max_depth=3"):
        extract_json(text, ReplyLimits(max_depth=3))


def test_extract_json_refuses_long_replies_unread() -> None:
    with pytest.raises(ReplyValidationError, match="101 chars, over max_reply_chars=100"):
        extract_json('{"a": "' + "x" * 92 + '"}', ReplyLimits(max_reply_chars=100))


def test_extract_json_stops_at_the_deadline() -> None:
    spent = Deadline(0.0)
    with pytest.raises(ReplyValidationError, match=r"time budget \(total_timeout_s=0\)"):
        extract_json("{x}" * 1000, deadline=spent)
    assert extract_json('{"a": 1}', deadline=spent) == {"a": 1}, "a clean reply is still read"


def test_reply_limits_reject_non_positive_values() -> None:
    with pytest.raises(InvalidInputError, match="max_depth=0"):
        ReplyLimits(max_depth=0)


def test_problems_are_capped_for_the_model() -> None:
    outcome = parse_reply('{"inner": [' + ", ".join(["1"] * 50) + '], "gain": 1}', Nested)
    assert len(outcome.problems) == 21
    assert outcome.problems[-1] == "... and 30 more problems of the same kinds"


def test_non_finite_paths() -> None:
    value = {"a": 1.0, "b": [0.0, math.inf], "c": {"d": math.nan}, "e": "nan"}
    assert non_finite_paths(value) == ["b.1", "c.d"]


class Nested(BaseModel):
    inner: list[Grasp]
    gain: float = Field(gt=0.0)


def test_parse_reply_names_every_problem() -> None:
    text = '{"inner": [{"object_name": "a", "height_m": 0.9, "weights": [1, 2]}], "gain": 0}'
    outcome = parse_reply(text, Nested)
    assert not outcome.ok
    joined = "\n".join(outcome.problems)
    assert "inner.0.height_m: Input should be less than or equal to 0.5 (got 0.9)" in joined
    assert "inner.0.weights" in joined
    assert "gain: Input should be greater than 0" in joined


def test_model_request_checks_its_inputs() -> None:
    with pytest.raises(InvalidInputError, match="not a pydantic BaseModel"):
        ModelRequest("s", ("u",), dict)  # type: ignore[type-var]
    with pytest.raises(InvalidInputError, match="expected str, TextPart or ImagePart"):
        ModelRequest("s", (3,), Grasp)  # type: ignore[arg-type]


@given(st.integers(0, 30), st.floats(0, 1))
def test_backoff_grows_within_bounds(retry_index: int, jitter: float) -> None:
    policy = RetryPolicy(initial_backoff_s=0.5, max_backoff_s=8.0, jitter=jitter)
    delay = backoff_delay_s(policy, retry_index, None, random.Random(retry_index))
    base = min(8.0, 0.5 * 2.0**retry_index)
    assert base * (1 - jitter) - 1e-12 <= delay <= base


def test_backoff_honours_retry_after_as_a_floor() -> None:
    policy = RetryPolicy(initial_backoff_s=0.5, max_backoff_s=8.0)
    assert backoff_delay_s(policy, 0, 3.0, random.Random(0)) == 3.0
    assert backoff_delay_s(policy, 5, 0.1, random.Random(0)) >= 4.0


def test_parse_retry_after_forms() -> None:
    assert parse_retry_after_s({"Retry-After": "2"}) == 2.0
    assert parse_retry_after_s({"retry-after-ms": "250", "retry-after": "9"}) == 0.25
    now = 1_700_000_000.0
    date = email.utils.formatdate(now + 30, usegmt=True)
    assert parse_retry_after_s({"retry-after": date}, now_unix_s=now) == pytest.approx(30, abs=1)
    assert parse_retry_after_s({"retry-after": "soon"}) is None
    assert parse_retry_after_s({}) is None


def test_retry_policy_rejects_bad_limits() -> None:
    with pytest.raises(InvalidInputError, match="max_attempts=0"):
        RetryPolicy(max_attempts=0)
    with pytest.raises(InvalidInputError, match="total_timeout_s=inf"):
        RetryPolicy(total_timeout_s=math.inf)


def test_png_bytes_within_cap_pass_through_unchanged() -> None:
    buffer = io.BytesIO()
    Image.fromarray(np.zeros((10, 20, 3), dtype=np.uint8)).save(buffer, format="PNG")
    data = buffer.getvalue()
    encoded = encode_image(data, ImageOptions(format="png", max_side_px=64))
    assert encoded.data == data
    assert (encoded.width_px, encoded.height_px) == (20, 10)


def test_jpeg_option_and_resize() -> None:
    pixels = np.full((300, 100, 3), 90, dtype=np.uint8)
    encoded = encode_image(pixels, ImageOptions(format="jpeg", max_side_px=150))
    assert encoded.mime_type == "image/jpeg"
    decoded = decode_image(encoded.data)
    assert decoded.shape == (150, 50, 3)
    assert np.abs(decoded.astype(int) - 90).max() <= 2


@pytest.mark.parametrize(
    "bad",
    [np.zeros((4, 4), dtype=np.uint8), np.zeros((4, 4, 3), dtype=np.float32), b"not an image"],
)
def test_bad_images_are_rejected(bad: object) -> None:
    with pytest.raises(InvalidInputError):
        encode_image(bad, ImageOptions())  # type: ignore[arg-type]


def test_capped_size_never_upscales() -> None:
    assert capped_size(640, 480, 1024) == (640, 480)
    assert capped_size(1280, 720, 640) == (640, 360)


def test_prices_match_exact_names_and_dated_snapshots_only() -> None:
    assert price_for("gpt-4o-mini", KNOWN_PRICES) == KNOWN_PRICES["gpt-4o-mini"]
    assert price_for("gpt-4o-2024-08-06", KNOWN_PRICES) == KNOWN_PRICES["gpt-4o"]
    assert price_for("gpt-5.2", KNOWN_PRICES) is None, "no guessing from a prefix"
    assert price_for("models/gemini-2.5-flash", KNOWN_PRICES) == KNOWN_PRICES["gemini-2.5-flash"]
