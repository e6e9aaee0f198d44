"""Each provider's real SDK against the local server: replies, corrections, retries, limits."""

from __future__ import annotations

import asyncio
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from model_cases import GOOD, PROVIDER_KINDS, Grasp, make_model
from vlm_servers import Step, VLMServer, images_sent, texts_sent

from langmp.errors import ProviderError, ProviderTimeoutError, ReplyValidationError
from langmp.models import ImageOptions, ImagePart, ModelRequest, RetryPolicy, Transcript
from langmp.models.images import decode_image

pytestmark = pytest.mark.parametrize("kind", PROVIDER_KINDS)


def grasp_request(*extra: str | ImagePart) -> ModelRequest[Grasp]:
    return ModelRequest(
        system="You set grasp parameters.",
        user=("Grasp the red cube.", *extra),
        output_schema=Grasp,
        purpose="generator",
    )


def schema_sent(kind: str, body: dict[str, object]) -> object:
    """Where each wire format carries the native JSON schema."""
    if kind == "openai":
        return body["response_format"]["json_schema"]["schema"]  # type: ignore[index]
    if kind == "gemini":
        return body["generationConfig"]["responseJsonSchema"]  # type: ignore[index]
    return body["tools"][0]["input_schema"]  # type: ignore[index]


def test_good_reply(kind: str, server: VLMServer, fast_retry: RetryPolicy) -> None:
    server.script(Step(text=GOOD, input_tokens=120, output_tokens=30))
    with make_model(kind, server, retry=fast_retry) as model:
        reply = model.complete(grasp_request())
    assert reply.value == Grasp(object_name="red_cube", height_m=0.12, weights=[0.1, -0.2, 0.3])
    assert (reply.input_tokens, reply.output_tokens) == (120, 30)
    assert reply.attempts == 1
    assert reply.corrections == 0
    assert 0 < reply.latency_s < 5
    assert reply.provider == model.backend.provider
    (received,) = server.received
    assert "Grasp the red cube." in texts_sent(received)
    schema = schema_sent(kind, received.body)
    assert schema["properties"]["height_m"]["maximum"] == 0.5  # type: ignore[index]
    assert "You set grasp parameters." in json.dumps(received.body)
    assert model.usage.summary().calls == 1


def test_malformed_json_then_corrected(
    kind: str, server: VLMServer, fast_retry: RetryPolicy
) -> None:
    server.script(Step(text='Sure! ```json\n{"object_name": "red_cube", "height_m": \n```'))
    server.script(Step(text=f"Here you go:\n```json\n{GOOD}\n```"))
    with make_model(kind, server, retry=fast_retry) as model:
        reply = model.complete(grasp_request())
    assert reply.value.object_name == "red_cube"
    assert reply.corrections == 1
    assert reply.attempts == 2
    _first, second = server.received
    texts = texts_sent(second)
    assert any("could not be accepted" in t and "no JSON object" in t for t in texts)
    assert any('"height_m": ' in t for t in texts), "the bad reply goes back as context"
    assert reply.input_tokens == 22, "tokens add up over both rounds"


def test_reply_that_stays_invalid(kind: str, server: VLMServer, fast_retry: RetryPolicy) -> None:
    bad = '{"object_name": "red_cube", "height_m": 2.5, "weights": [0.1, 0.2, 0.3]}'
    server.script(Step(text=bad), Step(text=bad), Step(text=bad))
    model = make_model(kind, server, retry=fast_retry, max_corrections=2)
    with model, pytest.raises(ReplyValidationError) as caught:
        model.complete(grasp_request())
    message = str(caught.value)
    assert "height_m" in message
    assert "less than or equal to 0.5" in message
    assert "2.5" in message, "the error quotes the reply"
    assert len(server.received) == 3
    assert model.usage.summary().failed_calls == 1


def test_non_finite_numbers_are_sent_back(
    kind: str, server: VLMServer, fast_retry: RetryPolicy
) -> None:
    server.script(
        Step(text='{"object_name": "c", "height_m": 0.1, "weights": [0.1, Infinity, 0.3]}'),
        Step(text=GOOD),
    )
    with make_model(kind, server, retry=fast_retry) as model:
        reply = model.complete(grasp_request())
    assert reply.corrections == 1
    assert any("weights.1: number must be finite" in t for t in texts_sent(server.received[1]))


def test_429_honours_retry_after(kind: str, server: VLMServer, fast_retry: RetryPolicy) -> None:
    server.script(Step(status=429, text="slow down", headers={"retry-after": "0.4"}))
    server.script(Step(text=GOOD))
    with make_model(kind, server, retry=fast_retry) as model:
        reply = model.complete(grasp_request())
    assert reply.attempts == 2
    first, second = server.received
    assert second.at_s - first.at_s >= 0.4, "waited at least Retry-After (backoff alone is 10 ms)"


def test_500_then_success(kind: str, server: VLMServer, fast_retry: RetryPolicy) -> None:
    server.script(Step(status=500), Step(status=503), Step(text=GOOD))
    with make_model(kind, server, retry=fast_retry, transcript=None) as model:
        reply = model.complete(grasp_request())
    assert reply.attempts == 3
    assert reply.value.height_m == pytest.approx(0.12)


def test_client_error_is_not_retried(kind: str, server: VLMServer, fast_retry: RetryPolicy) -> None:
    server.script(Step(status=400, text="bad request body"), Step(text=GOOD))
    model = make_model(kind, server, retry=fast_retry)
    with model, pytest.raises(ProviderError, match="400"):
        model.complete(grasp_request())
    assert len(server.received) == 1


def test_garbage_body_is_a_provider_error(
    kind: str, server: VLMServer, fast_retry: RetryPolicy
) -> None:
    server.script(Step(raw_body="<html>proxy error</html>"))
    model = make_model(kind, server, retry=fast_retry)
    with model, pytest.raises(ProviderError):
        model.complete(grasp_request())


def test_dropped_connection_is_retried(
    kind: str, server: VLMServer, fast_retry: RetryPolicy
) -> None:
    server.script(Step(drop=True), Step(text=GOOD))
    with make_model(kind, server, retry=fast_retry) as model:
        reply = model.complete(grasp_request())
    assert reply.attempts == 2


def test_timeout(kind: str, server: VLMServer, fast_retry: RetryPolicy) -> None:
    server.script(Step(text=GOOD, delay_s=5.0))
    policy = replace(fast_retry, max_attempts=1, request_timeout_s=0.3)
    with make_model(kind, server, retry=policy) as model:
        started = time.monotonic()
        with pytest.raises(ProviderTimeoutError):
            model.complete(grasp_request())
    assert time.monotonic() - started < 2.5, "the full reply would take 5 s or more"


def test_total_time_is_bounded(kind: str, server: VLMServer, fast_retry: RetryPolicy) -> None:
    server.script(*[Step(text=GOOD, delay_s=5.0) for _ in range(10)])
    policy = replace(fast_retry, max_attempts=10, request_timeout_s=0.25, total_timeout_s=0.6)
    with make_model(kind, server, retry=policy) as model:
        started = time.monotonic()
        with pytest.raises(ProviderTimeoutError, match="total_timeout_s"):
            model.complete(grasp_request())
    assert time.monotonic() - started < 2.0, "each server reply would take 5 s"
    assert 2 <= len(server.received) <= 4


def test_slow_stream_within_timeout(kind: str, server: VLMServer, fast_retry: RetryPolicy) -> None:
    server.script(Step(text=GOOD, trickle_s=0.001))
    with make_model(kind, server, retry=fast_retry) as model:
        reply = model.complete(grasp_request())
    assert reply.value.object_name == "red_cube"


def test_slow_stream_past_timeout(kind: str, server: VLMServer, fast_retry: RetryPolicy) -> None:
    """Each byte arrives well inside a socket read timeout; only a wall-clock bound stops it."""
    server.script(Step(text=GOOD, trickle_s=0.05))
    policy = replace(fast_retry, max_attempts=1, request_timeout_s=0.5)
    with make_model(kind, server, retry=policy) as model:
        started = time.monotonic()
        with pytest.raises(ProviderTimeoutError):
            model.complete(grasp_request())
    assert time.monotonic() - started < 2.5, "the full reply would take 5 s or more"


def test_images_arrive_intact(kind: str, server: VLMServer, fast_retry: RetryPolicy) -> None:
    rng = np.random.default_rng(3)
    pixels = rng.integers(0, 256, size=(30, 40, 3), dtype=np.uint8)
    large = rng.integers(0, 256, size=(100, 200, 3), dtype=np.uint8)
    server.script(Step(text=GOOD))
    images = ImageOptions(format="png", max_side_px=64)
    with make_model(kind, server, retry=fast_retry, images=images) as model:
        model.complete(grasp_request(ImagePart(pixels, label="front camera"), ImagePart(large)))
    (received,) = server.received
    (mime_a, data_a), (mime_b, data_b) = images_sent(received)
    assert mime_a == mime_b == "image/png"
    np.testing.assert_array_equal(decode_image(data_a), pixels)
    assert decode_image(data_b).shape == (32, 64, 3), "longest side capped at 64 px"
    texts = texts_sent(received)
    assert texts.index("front camera") > texts.index("Grasp the red cube.")


def test_async_calls_run_concurrently(
    kind: str, server: VLMServer, fast_retry: RetryPolicy, tmp_path: Path
) -> None:
    server.script(*[Step(text=GOOD, delay_s=0.5) for _ in range(4)])

    async def main() -> list[float]:
        async with make_model(kind, server, retry=fast_retry) as model:
            replies = await asyncio.gather(*(model.acomplete(grasp_request()) for _ in range(4)))
            return [r.latency_s for r in replies]

    started = time.monotonic()
    latencies = asyncio.run(main())
    assert len(latencies) == 4
    assert time.monotonic() - started < 1.6, "four 0.5 s calls overlap instead of queueing"


def test_cancellation_stops_the_call(
    kind: str, server: VLMServer, fast_retry: RetryPolicy, transcript_path: Path
) -> None:
    server.script(Step(text=GOOD, delay_s=5.0))

    async def main() -> float:
        with Transcript(transcript_path) as transcript:
            async with make_model(kind, server, retry=fast_retry, transcript=transcript) as model:
                task = asyncio.create_task(model.acomplete(grasp_request()))
                await asyncio.sleep(0.2)
                cancelled_at = time.monotonic()
                task.cancel()
                with pytest.raises(asyncio.CancelledError):
                    await task
                return time.monotonic() - cancelled_at

    assert asyncio.run(main()) < 1.0, "the server would answer after 5 s"
    events = [json.loads(line) for line in transcript_path.read_text().splitlines()]
    assert events[-1]["event"] == "failure"
    assert events[-1]["error_type"] == "CancelledError"
