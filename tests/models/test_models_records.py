"""Transcripts, replay, cache and usage, on calls that really went through the local server."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

import numpy as np
import pytest
from model_cases import GOOD, Grasp, make_model
from vlm_servers import Step, VLMServer

from langmp.errors import ReplayMismatchError
from langmp.models import ImagePart, ModelRequest, RetryPolicy, Transcript, load_model
from langmp.models.images import decode_image
from langmp.models.transcript import read_events


def request(text: str = "Grasp the red cube.", seed: int = 0) -> ModelRequest[Grasp]:
    pixels = np.random.default_rng(seed).integers(0, 256, size=(24, 32, 3), dtype=np.uint8)
    return ModelRequest(
        system="You set grasp parameters.",
        user=(text, ImagePart(pixels, label="wrist")),
        output_schema=Grasp,
        purpose="generator",
    )


def record_run(server: VLMServer, path: Path, retry: RetryPolicy) -> list[Grasp]:
    """Two calls, the first with a 500 and a corrective round, recorded to ``path``."""
    bad = '{"object_name": "red_cube", "height_m": -1, "weights": [0, 0, 0]}'
    second = '{"object_name": "plate", "height_m": 0.02, "weights": [1, 2, 3]}'
    server.script(Step(status=500), Step(text=bad), Step(text=GOOD), Step(text=second))
    with (
        Transcript(path) as transcript,
        make_model("openai", server, retry=retry, transcript=transcript) as model,
    ):
        first = model.complete(request())
        other = model.complete(request("Now the plate.", seed=1))
    return [first.value, other.value]


def test_transcript_records_everything_as_it_happens(
    server: VLMServer, fast_retry: RetryPolicy, transcript_path: Path
) -> None:
    record_run(server, transcript_path, fast_retry)
    events = list(read_events(transcript_path))
    kinds = [e["event"] for e in events]
    assert kinds == [
        "request", "attempt_error", "response", "invalid",
        "request", "response", "reply",
        "request", "response", "reply",
    ]  # fmt: skip
    first_request = events[0]
    assert first_request["purpose"] == "generator"
    image_part = first_request["request"]["messages"][0]["parts"][2]
    image_file = transcript_path.parent / image_part["file"]
    expected = np.random.default_rng(0).integers(0, 256, size=(24, 32, 3), dtype=np.uint8)
    np.testing.assert_array_equal(decode_image(image_file.read_bytes()), expected)
    assert events[1]["status_code"] == 500
    assert events[3]["problems"][0].startswith("height_m: Input should be greater than or equal")
    assert events[6]["parsed"]["object_name"] == "red_cube"
    assert events[6]["corrections"] == 1
    assert events[6]["attempts"] == 3
    assert events[5]["input_tokens"] == 11


def test_replay_reproduces_a_recorded_run(
    server: VLMServer, fast_retry: RetryPolicy, transcript_path: Path
) -> None:
    recorded = record_run(server, transcript_path, fast_retry)
    calls_to_server = len(server.received)
    replay = load_model(f"replay:{transcript_path}")
    # Order does not matter: requests are matched by content.
    second = replay.complete(request("Now the plate.", seed=1))
    first = replay.complete(request())
    assert [first.value, second.value] == recorded
    assert first.corrections == 1, "the corrective round replays too"
    assert len(server.received) == calls_to_server
    assert replay.backend.remaining() == 0  # type: ignore[attr-defined]


def test_replay_mismatch_shows_a_diff(
    server: VLMServer, fast_retry: RetryPolicy, transcript_path: Path
) -> None:
    record_run(server, transcript_path, fast_retry)
    replay = load_model(f"replay:{transcript_path}")
    with pytest.raises(ReplayMismatchError) as caught:
        replay.complete(request("Grasp the blue cube."))
    message = str(caught.value)
    assert "not in the recorded transcript" in message
    lines = message.splitlines()
    assert any(line.startswith("-") and '"Grasp the red cube."' in line for line in lines)
    assert any(line.startswith("+") and '"Grasp the blue cube."' in line for line in lines)


def test_replay_of_a_request_used_up(
    server: VLMServer, fast_retry: RetryPolicy, transcript_path: Path
) -> None:
    record_run(server, transcript_path, fast_retry)
    replay = load_model(f"replay:{transcript_path}")
    replay.complete(request("Now the plate.", seed=1))
    with pytest.raises(ReplayMismatchError, match="replayed that often already"):
        replay.complete(request("Now the plate.", seed=1))


def test_cache_answers_repeated_requests(
    server: VLMServer, fast_retry: RetryPolicy, tmp_path: Path
) -> None:
    server.script(Step(text=GOOD))
    cache_dir = tmp_path / "cache"
    with make_model("openai", server, retry=fast_retry, cache_dir=cache_dir) as model:
        fresh = model.complete(request())
    with make_model("openai", server, retry=fast_retry, cache_dir=cache_dir) as model:
        cached = model.complete(request())
        summary = model.usage.summary()
    assert len(server.received) == 1
    assert cached.value == fresh.value
    assert cached.cached and not fresh.cached
    assert summary.cached_calls == 1
    assert cached.cost_usd == 0.0


def test_usage_accounting_with_known_price(server: VLMServer, fast_retry: RetryPolicy) -> None:
    server.script(*[Step(text=GOOD, input_tokens=1000, output_tokens=500) for _ in range(5)])
    model = load_model(f"openai-compatible:{server.url}/v1#gpt-4o-mini", retry=fast_retry)

    async def run() -> None:
        async with model:
            await asyncio.gather(*(model.acomplete(request(seed=i)) for i in range(5)))

    asyncio.run(run())
    summary = model.usage.summary()
    assert summary.calls == 5
    assert (summary.input_tokens, summary.output_tokens) == (5000, 2500)
    assert summary.cost_usd == pytest.approx(5 * (1000 * 0.15 + 500 * 0.60) / 1e6)
    assert summary.calls_without_cost == 0
    assert 0 < summary.latency_p50_s <= summary.latency_p90_s <= summary.latency_max_s
    assert summary.describe().startswith("5 calls (0 failed")
    assert model.usage.summary(purpose="judge").calls == 0


def test_unknown_price_is_none(server: VLMServer, fast_retry: RetryPolicy) -> None:
    server.script(Step(text=GOOD))
    with make_model("openai", server, retry=fast_retry) as model:
        reply = model.complete(request())
    assert reply.cost_usd is None


def test_transcript_lines_are_durable_json(transcript_path: Path) -> None:
    with Transcript(transcript_path) as transcript:
        transcript.write("note", value=1.5)
        # Readable by another reader before close: each line is flushed and fsynced.
        assert json.loads(transcript_path.read_text().splitlines()[0])["value"] == 1.5
    with transcript_path.open("a") as handle:
        handle.write('{"event": "torn')
    assert [e["event"] for e in read_events(transcript_path)] == ["note"]


def test_openai_native_mode_and_text_mode_bodies(
    server: VLMServer, fast_retry: RetryPolicy
) -> None:
    server.script(Step(text=GOOD), Step(text=f"The answer: {GOOD}"))
    with load_model(
        "openai:gpt-5.2", base_url=f"{server.url}/v1", api_key="k", retry=fast_retry
    ) as native:
        native.complete(request())
    with load_model(
        f"openai-compatible:{server.url}/v1#llava", retry=fast_retry, schema_mode="text"
    ) as text_mode:
        reply = text_mode.complete(request())
    native_body, text_body = (r.body for r in server.received)
    assert native_body["response_format"]["json_schema"]["strict"] is True
    assert native_body["response_format"]["json_schema"]["schema"]["additionalProperties"] is False
    assert native_body["max_completion_tokens"] == 4096
    assert "response_format" not in text_body
    assert text_body["max_tokens"] == 4096
    assert '"maximum": 0.5' in text_body["messages"][0]["content"], "schema in the system text"
    assert reply.value.object_name == "red_cube"
