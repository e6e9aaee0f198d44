"""What the model layer costs on top of the bare SDK, against the local test server.

    .venv/bin/python bench/models_overhead.py              # 200 sequential calls per variant
    .venv/bin/python bench/models_overhead.py --calls 50

Variants, each with the same request (system text, one sentence, optionally a 640x480 RGB
frame) to the same 127.0.0.1 chat-completions server (tests/models/vlm_servers.py):
- ``sdk``: ``AsyncOpenAI.chat.completions.create`` with a ready-made body (the floor);
- ``layer``: ``StructuredModel.acomplete`` (encode, hash, retry wrapper, validate);
- ``layer+transcript``: the same with a JSONL transcript (fsync per line, image files).
Also: image encoding time per format, sync ``complete`` (background-loop hop), wall time of
64 concurrent calls to a server that takes 0.2 s each (they must overlap, not queue), and the
time ``parse_reply`` takes on degenerate replies at two sizes (it must grow linearly).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import sys
import tempfile
import time
from collections.abc import Awaitable, Callable
from pathlib import Path

import numpy as np
from pydantic import BaseModel, Field

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "models"))
import openai
from vlm_servers import Step, VLMServer

from langmp.models import (
    ImageOptions,
    ImagePart,
    ModelRequest,
    RetryPolicy,
    Transcript,
    load_model,
)
from langmp.models.images import encode_image
from langmp.models.structured import parse_reply

ANSWER = '{"object_name": "red_cube", "height_m": 0.12, "weights": [0.1, -0.2, 0.3]}'


class Grasp(BaseModel):
    object_name: str
    height_m: float = Field(ge=0.0, le=0.5)
    weights: list[float] = Field(min_length=3, max_length=3)


async def time_calls(call: Callable[[], Awaitable[object]], n: int) -> list[float]:
    await call()  # warm up: connection, imports
    out = []
    for _ in range(n):
        start = time.perf_counter()
        await call()
        out.append(time.perf_counter() - start)
    return out


def summary_ms(samples: list[float]) -> dict[str, float]:
    ms = sorted(s * 1000 for s in samples)
    return {
        "median_ms": statistics.median(ms),
        "p90_ms": ms[int(0.9 * (len(ms) - 1))],
        "mean_ms": statistics.fmean(ms),
    }


async def run_variants(
    server: VLMServer, calls: int, frame: np.ndarray | None
) -> dict[str, object]:
    parts: tuple[str | ImagePart, ...] = ("Grasp the red cube.",)
    if frame is not None:
        parts = (*parts, ImagePart(frame))
    request = ModelRequest(system="You set grasp parameters.", user=parts, output_schema=Grasp)
    retry = RetryPolicy(request_timeout_s=10, total_timeout_s=30)
    results: dict[str, object] = {}

    model = load_model(f"openai-compatible:{server.url}/v1#bench", retry=retry)
    body = model.backend.request_body(  # type: ignore[attr-defined]
        _wire(model, request)
    )
    client = openai.AsyncOpenAI(api_key="x", base_url=f"{server.url}/v1", max_retries=0)
    server.script(*[Step(text=ANSWER) for _ in range(calls + 1)])
    results["sdk"] = summary_ms(
        await time_calls(lambda: client.chat.completions.create(model="bench", **body), calls)
    )
    await client.close()

    server.script(*[Step(text=ANSWER) for _ in range(calls + 1)])
    results["layer"] = summary_ms(await time_calls(lambda: model.acomplete(request), calls))
    await model.aclose()

    with tempfile.TemporaryDirectory() as tmp, Transcript(Path(tmp) / "t.jsonl") as transcript:
        recorded = load_model(
            f"openai-compatible:{server.url}/v1#bench", retry=retry, transcript=transcript
        )
        server.script(*[Step(text=ANSWER) for _ in range(calls + 1)])
        results["layer+transcript"] = summary_ms(
            await time_calls(lambda: recorded.acomplete(request), calls)
        )
        await recorded.aclose()
    return results


def _wire(model: object, request: ModelRequest[Grasp]) -> object:
    """The wire request the layer would send, built the way ``StructuredModel`` builds it."""
    from langmp.models.base import WireMessage, WireRequest
    from langmp.models.structured import schema_for

    parts = model._encode_parts(request.user)  # type: ignore[attr-defined]
    return WireRequest(
        system=request.system,
        messages=(WireMessage("user", parts),),
        schema_name="Grasp",
        json_schema=schema_for(Grasp),
        temperature=None,
        max_output_tokens=request.max_output_tokens,
    )


def sync_calls(server: VLMServer, calls: int) -> dict[str, float]:
    model = load_model(f"openai-compatible:{server.url}/v1#bench")
    request = ModelRequest(system="s", user=("u",), output_schema=Grasp)
    server.script(*[Step(text=ANSWER) for _ in range(calls + 1)])
    model.complete(request)
    samples = []
    for _ in range(calls):
        start = time.perf_counter()
        model.complete(request)
        samples.append(time.perf_counter() - start)
    model.close()
    return summary_ms(samples)


async def concurrent_wall_s(server: VLMServer, n: int, delay_s: float) -> float:
    request = ModelRequest(system="s", user=("u",), output_schema=Grasp)
    server.script(*[Step(text=ANSWER, delay_s=delay_s) for _ in range(n)])
    async with load_model(f"openai-compatible:{server.url}/v1#bench") as model:
        start = time.perf_counter()
        await asyncio.gather(*(model.acomplete(request) for _ in range(n)))
        return time.perf_counter() - start


def encode_ms(frame: np.ndarray) -> dict[str, float]:
    out = {}
    for fmt in ("png", "jpeg"):
        options = ImageOptions(format=fmt, max_side_px=1024)
        samples = []
        for _ in range(20):
            start = time.perf_counter()
            encoded = encode_image(frame, options)
            samples.append(time.perf_counter() - start)
        out[f"{fmt}_median_ms"] = statistics.median(samples) * 1000
        out[f"{fmt}_kib"] = len(encoded.data) / 1024
    return out


DEGENERATE = {
    "unmatched_braces": "{",
    "brace_pairs_around_text": "{x}",
    "nested_brackets_30": "[" * 30 + "]" * 30,
    "prose": "the cube is left of the plate. ",
}


def parse_ms() -> dict[str, dict[str, float]]:
    """Median ms of ``parse_reply`` per degenerate reply at 16k and 256k chars."""
    out: dict[str, dict[str, float]] = {}
    for name, unit in DEGENERATE.items():
        out[name] = {}
        for chars in (16_384, 262_144):
            text = (unit * (chars // len(unit) + 1))[:chars]
            samples = []
            for _ in range(5):
                start = time.perf_counter()
                parse_reply(text, Grasp)
                samples.append(time.perf_counter() - start)
            out[name][f"{chars}_chars"] = round(1e3 * statistics.median(samples), 2)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    # A camera-like frame: smooth gradient plus mild noise (pure noise would flatter JPEG).
    yy, xx = np.mgrid[0:480, 0:640]
    frame = np.stack([xx % 256, yy % 256, (xx + yy) % 256], axis=-1).astype(np.int16)
    frame = np.clip(frame + rng.integers(-8, 9, size=frame.shape), 0, 255).astype(np.uint8)

    with VLMServer() as server:
        text_only = asyncio.run(run_variants(server, args.calls, None))
        with_image = asyncio.run(run_variants(server, max(20, args.calls // 4), frame))
        sync = sync_calls(server, args.calls)
        wall = asyncio.run(concurrent_wall_s(server, 64, 0.2))
    results = {
        "calls": args.calls,
        "text_only": text_only,
        "with_640x480_png": with_image,
        "sync_complete_text_only": sync,
        "concurrent_64_calls_0.2s_each_wall_s": wall,
        "encode_640x480": encode_ms(frame),
        "parse_degenerate_ms": parse_ms(),
    }
    print(json.dumps(results, indent=2))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "models_overhead.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
