"""Every malformed answer ends in a typed error within the call's time budget plus 1 s.

Each case goes through the real SDK of each provider to the local wire-protocol server: 200
bodies of the wrong shape (a ``ProviderError``), and well-formed bodies whose reply text is
degenerate: nested 1,000 deep, 16k unmatched braces, megabytes long, off-schema, non-finite
(a ``ReplyValidationError`` once the corrections run out, or at once where a limit is hit).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass

import pytest
from model_cases import GOOD, PROVIDER_KINDS, Grasp, make_model
from vlm_servers import Step, VLMServer, success_body, texts_sent

from langmp.errors import (
    ModelError,
    ProviderError,
    ProviderTimeoutError,
    ReplyValidationError,
)
from langmp.models import ModelRequest, RetryPolicy

SLACK_S = 1.0
"""How far past its total budget a call may end (the floor the model layer promises)."""

PATHS = {
    "openai": "/v1/chat/completions",
    "gemini": "/v1beta/models/gemini-test:generateContent",
    "anthropic": "/v1/messages",
}


@dataclass(frozen=True)
class Body:
    """A 200 response body, sent as is, and the error it must end in."""

    raw: str
    expected: type[ModelError] = ProviderError
    content_type: str = "application/json"


def _truncated(kind: str) -> str:
    whole = json.dumps(success_body(PATHS[kind], {}, Step(text=GOOD)))
    return whole[: len(whole) // 2]


COMMON_BODIES = {
    "empty object": Body("{}"),
    "unknown keys": Body('{"foo": 1}'),
    "a list": Body("[]"),
    "null": Body("null"),
    "a string": Body('"hello"'),
    "a number": Body("42"),
    "not JSON": Body("not json at all"),
    "HTML": Body("<html><body>502 Bad Gateway</body></html>", content_type="text/html"),
    "HTML labelled JSON": Body("<html><body>502 Bad Gateway</body></html>"),
    "deep body": Body("[" * 1000 + "]" * 1000),
    "deep field": Body('{"x": ' + "[" * 990 + "]" * 990 + "}"),
}

BODIES: dict[str, dict[str, Body]] = {
    "openai": {
        "no choices": Body('{"choices": []}'),
        "choices not a list": Body('{"choices": "x"}'),
        "choice not an object": Body('{"choices": [1]}'),
        "choice without message": Body('{"choices": [{"index": 0}]}'),
        "null message": Body('{"choices": [{"index": 0, "message": null}]}'),
        "content a number": Body('{"choices": [{"message": {"role": "assistant", "content": 5}}]}'),
        "null content": Body(
            '{"choices": [{"message": {"role": "assistant", "content": null}}]}',
            ReplyValidationError,
        ),
    },
    "anthropic": {
        "null content": Body('{"type": "message", "content": null}'),
        "content a string": Body('{"type": "message", "content": "hi"}'),
        "empty content": Body('{"type": "message", "content": []}', ReplyValidationError),
        "block not an object": Body('{"content": [1]}', ReplyValidationError),
        "tool call without input": Body('{"content": [{"type": "tool_use", "name": "Grasp"}]}'),
        "tool input a string": Body('{"content": [{"type": "tool_use", "input": "x"}]}'),
        "text a number": Body('{"content": [{"type": "text", "text": 5}]}', ReplyValidationError),
    },
    "gemini": {
        "no candidates": Body('{"candidates": []}'),
        "blocked prompt": Body('{"promptFeedback": {"blockReason": "SAFETY"}}'),
        # google-genai turns this into one empty Candidate: an empty answer, sent back
        "candidates not a list": Body('{"candidates": "x"}', ReplyValidationError),
        "null content": Body('{"candidates": [{"content": null}]}', ReplyValidationError),
        "text a number": Body('{"candidates": [{"content": {"parts": [{"text": 5}]}}]}'),
    },
}

BODY_CASES = [
    pytest.param(kind, body, id=f"{kind}-{name}")
    for kind in PROVIDER_KINDS
    for name, body in {
        "truncated JSON": Body(_truncated(kind)),
        **COMMON_BODIES,
        **BODIES[kind],
    }.items()
]


def grasp_request() -> ModelRequest[Grasp]:
    return ModelRequest(system="You set grasp parameters.", user=("Grasp.",), output_schema=Grasp)


def _fails_in_time(
    kind: str, server: VLMServer, retry: RetryPolicy, expected: type[ModelError]
) -> ModelError:
    model = make_model(kind, server, retry=retry, max_corrections=2)
    started = time.monotonic()
    with model, pytest.raises(ModelError) as caught:
        model.complete(grasp_request())
    elapsed_s = time.monotonic() - started
    assert isinstance(caught.value, expected), repr(caught.value)
    assert elapsed_s < retry.total_timeout_s + SLACK_S
    assert model.usage.summary().failed_calls == 1
    return caught.value


@pytest.mark.parametrize(("kind", "body"), BODY_CASES)
def test_wrong_shaped_200_ends_typed(
    kind: str, body: Body, server: VLMServer, fast_retry: RetryPolicy
) -> None:
    step = Step(raw_body=body.raw, content_type=body.content_type)
    server.script(step, step, step)
    error = _fails_in_time(kind, server, fast_retry, body.expected)
    if body.expected is ProviderError:
        assert len(server.received) == 1, "a malformed 200 is final, not retried"
        assert kind in str(error)


DEEP_OBJECT = '{"a": ' * 900 + "1" + "}" * 900
HUGE = '{"object_name": "' + "a" * 4_000_000 + '", "height_m": 0.1, "weights": [0, 0, 0]}'

TEXT_CASES = {
    "nested 1000 deep": ("[" * 1000, "max_depth=32"),
    "object nested 900 deep": (DEEP_OBJECT, "max_depth=32"),
    "16k unmatched braces": ("{" * 16384, "no JSON object"),
    "several MB": (HUGE, "max_reply_chars=262144"),
    "fails the schema": (
        '{"object_name": "c", "height_m": 2.5, "weights": [0, 0, 0]}',
        "less than or equal to 0.5",
    ),
    "NaN": ('{"object_name": "c", "height_m": NaN, "weights": [0, 0, 0]}', "height_m"),
    "Infinity": (
        '{"object_name": "c", "height_m": 0.1, "weights": [0, -Infinity, 0]}',
        "weights.1: number must be finite",
    ),
    "5000-digit integer": (
        '{"object_name": "c", "height_m": ' + "1" * 5000 + ', "weights": [0, 0, 0]}',
        "no JSON object",
    ),
}


SDK_READS_TEXT = {("gemini", "nested 1000 deep")}
"""google-genai json-decodes the reply text itself in schema mode; its RecursionError there is
a ``ProviderError`` before our reader sees the text."""


@pytest.mark.parametrize("kind", PROVIDER_KINDS)
@pytest.mark.parametrize("case", TEXT_CASES)
def test_degenerate_reply_ends_typed(
    kind: str, case: str, server: VLMServer, fast_retry: RetryPolicy
) -> None:
    text, named = TEXT_CASES[case]
    server.script(Step(text=text), Step(text=text), Step(text=text))
    if (kind, case) in SDK_READS_TEXT:
        error = _fails_in_time(kind, server, fast_retry, ProviderError)
        assert "RecursionError" in str(error)
        return
    error = _fails_in_time(kind, server, fast_retry, ReplyValidationError)
    assert named in str(error)
    if case == "several MB":
        assert len(server.received) == 1, "an over-long reply is neither parsed nor sent back"
    else:
        assert len(server.received) == 3, "problems go back to the model max_corrections times"
        assert named in "\n".join(texts_sent(server.received[-1]))


@pytest.mark.parametrize("kind", PROVIDER_KINDS)
def test_wrongly_typed_metadata_is_dropped_not_fatal(kind: str, server: VLMServer) -> None:
    body = success_body(PATHS[kind], {}, Step(text=GOOD))
    if kind == "openai":
        body["usage"] = {"prompt_tokens": "many", "completion_tokens": -1}
        body["model"] = 7
    elif kind == "anthropic":
        del body["usage"]
    else:
        body["usageMetadata"] = {"promptTokenCount": None}
    server.script(Step(raw_body=json.dumps(body)))
    with make_model(kind, server) as model:
        reply = model.complete(grasp_request())
    assert reply.value.object_name == "red_cube"
    assert reply.input_tokens is None


@pytest.mark.parametrize("kind", PROVIDER_KINDS)
def test_parsing_counts_inside_the_time_budget(kind: str, server: VLMServer) -> None:
    """Reading a long reply of many brace pairs outlasts a 0.2 s budget: the call still ends
    within budget + 1 s, typed (the search stops, or no time is left for a correction)."""
    retry = RetryPolicy(max_attempts=1, request_timeout_s=0.2, total_timeout_s=0.2)
    text = "{x}" * 87_000
    server.script(Step(text=text), Step(text=text))
    model = make_model(kind, server, retry=retry)
    started = time.monotonic()
    with model, pytest.raises((ReplyValidationError, ProviderTimeoutError)) as caught:
        model.complete(grasp_request())
    assert time.monotonic() - started < retry.total_timeout_s + SLACK_S
    assert "total_timeout_s=0.2" in str(caught.value)
