"""``StructuredModel``: a ``Backend`` plus retries, validation with corrective rounds, and records.

Every provider gets the same behaviour from here: images encoded once, each round trip written
to the transcript before it is sent and after it returns, transport retries under one
``RetryPolicy``, the reply read within ``ReplyLimits`` and the call's time budget, validated
against the request's schema and then by the caller's ``validate`` hook, problems of either
sent back to the model at most ``max_corrections`` times, and one ``CallRecord`` per call.
A request's tools run here too, between round trips, each call and result recorded as a
``tool_call`` event; calls past ``max_tool_calls`` are refused and use up correction rounds.
"""

from __future__ import annotations

import asyncio
import json
import random
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, overload

from langmp.errors import InvalidInputError, LangmpError, ReplyValidationError
from langmp.models._loops import run_sync
from langmp.models.base import (
    Backend,
    CheckedReply,
    ImagePart,
    ModelReply,
    ModelRequest,
    R,
    RawReply,
    T,
    TextPart,
    Tool,
    ToolCall,
    ToolResult,
    UserPart,
    WireMessage,
    WirePart,
    WireRequest,
)
from langmp.models.cache import ReplyCache
from langmp.models.images import ImageOptions, encode_image
from langmp.models.retry import Deadline, RetryPolicy, acall_with_retries
from langmp.models.structured import (
    ReplyLimits,
    correction_message,
    parse_reply,
    quote,
    schema_for,
)
from langmp.models.transcript import Transcript
from langmp.models.usage import CallRecord, UsageTracker


@dataclass(frozen=True)
class _RoundTrip:
    raw: RawReply
    attempts: int
    cached: bool
    request_hash: str


class StructuredModel:
    """The ``VisionLanguageModel`` every provider string resolves to (see ``registry.py``)."""

    def __init__(
        self,
        backend: Backend,
        *,
        retry: RetryPolicy | None = None,
        max_corrections: int = 2,
        images: ImageOptions | None = None,
        transcript: Transcript | None = None,
        cache: ReplyCache | None = None,
        usage: UsageTracker | None = None,
        seed: int | None = None,
        owns_transcript: bool = False,
        limits: ReplyLimits | None = None,
    ) -> None:
        """``owns_transcript``: close the transcript with the model (set when built from a path)."""
        if max_corrections < 0:
            raise InvalidInputError(f"max_corrections={max_corrections}; must be >= 0")
        self.backend = backend
        self.retry = retry or RetryPolicy()
        self.max_corrections = max_corrections
        self.limits = limits or ReplyLimits()
        self.images = images or ImageOptions()
        self.transcript = transcript
        self.cache = cache
        self.usage = usage or UsageTracker()
        self._rng = random.Random(seed)
        self._owns_transcript = owns_transcript

    @property
    def name(self) -> str:
        return f"{self.backend.provider}:{self.backend.model}"

    @overload
    def complete(self, request: ModelRequest[T]) -> ModelReply[T]: ...

    @overload
    def complete(
        self, request: ModelRequest[T], validate: Callable[[T], R]
    ) -> CheckedReply[T, R]: ...

    def complete(
        self, request: ModelRequest[T], validate: Callable[[T], R] | None = None
    ) -> ModelReply[T] | CheckedReply[T, R]:
        """Blocking call for sync code; runs on a private loop so limits are enforced hard."""
        return run_sync(self._complete(request, validate))

    @overload
    async def acomplete(self, request: ModelRequest[T]) -> ModelReply[T]: ...

    @overload
    async def acomplete(
        self, request: ModelRequest[T], validate: Callable[[T], R]
    ) -> CheckedReply[T, R]: ...

    async def acomplete(
        self, request: ModelRequest[T], validate: Callable[[T], R] | None = None
    ) -> ModelReply[T] | CheckedReply[T, R]:
        """Ask, validate, correct; raise ``ReplyValidationError`` when corrections run out."""
        return await self._complete(request, validate)

    async def _complete(
        self, request: ModelRequest[T], validate: Callable[[T], R] | None
    ) -> ModelReply[T] | CheckedReply[T, R]:
        reply, result = await self._ask(request, validate)
        return reply if validate is None else CheckedReply(reply, result)

    async def _ask(
        self, request: ModelRequest[T], validate: Callable[[T], Any] | None
    ) -> tuple[ModelReply[T], Any]:
        call_id = uuid.uuid4().hex[:12]
        started = time.monotonic()
        deadline = Deadline(self.retry.total_timeout_s)
        schema = schema_for(request.output_schema)
        if any(isinstance(p, ImagePart) for p in request.user):
            # PNG encoding of a camera frame takes tens of ms: keep it off the event loop.
            first = await asyncio.to_thread(self._encode_parts, request.user)
        else:
            first = self._encode_parts(request.user)
        messages = [WireMessage("user", first)]
        tools = {t.spec.name: t for t in request.tools}
        attempts = 0
        tool_calls = 0
        tokens_in: int | None = None
        tokens_out: int | None = None
        billed_in: int | None = None
        billed_out: int | None = None
        cached = True
        rejected: list[str] = []
        correction = 0
        try:
            while correction <= self.max_corrections:
                wire = WireRequest(
                    system=request.system,
                    messages=tuple(messages),
                    schema_name=request.output_schema.__name__,
                    json_schema=schema,
                    temperature=request.temperature,
                    max_output_tokens=request.max_output_tokens,
                    tools=tuple(t.spec for t in request.tools),
                )
                trip = await self._round_trip(wire, call_id, request.purpose, correction, deadline)
                attempts += trip.attempts
                cached = cached and trip.cached
                tokens_in = _add(tokens_in, trip.raw.input_tokens)
                tokens_out = _add(tokens_out, trip.raw.output_tokens)
                if not trip.cached:
                    billed_in = _add(billed_in, trip.raw.input_tokens)
                    billed_out = _add(billed_out, trip.raw.output_tokens)
                if trip.raw.tool_calls:
                    results = []
                    for call in trip.raw.tool_calls:
                        allowed = tool_calls < request.max_tool_calls
                        results.append(
                            await self._call_tool(tools, call, allowed, request, call_id)
                        )
                        tool_calls += 1
                    text = (trip.raw.text,) if trip.raw.text else ()
                    messages.append(WireMessage("assistant", text, tool_calls=trip.raw.tool_calls))
                    messages.append(WireMessage("user", (), tool_results=tuple(results)))
                    refused = [r.content for r in results if r.is_error and r.name not in tools]
                    if tool_calls > request.max_tool_calls or refused:
                        # Calls past the budget (or of tools never offered) are the model's
                        # mistake: they use up correction rounds, so the loop stays bounded.
                        problems = tuple(refused) or (_budget_note(request.max_tool_calls),)
                        rejected.append("; ".join(problems))
                        correction += 1
                    continue
                outcome = parse_reply(trip.raw.text, request.output_schema, self.limits, deadline)
                problems, check = outcome.problems, "schema"
                result: Any = None
                if outcome.value is not None and validate is not None:
                    try:
                        result = validate(outcome.value)
                    except LangmpError as error:
                        problems, check = (str(error),), "validate"
                if outcome.value is not None and not problems:
                    latency_s = time.monotonic() - started
                    cost = self._cost(cached, billed_in, billed_out)
                    self._write(
                        "reply",
                        call_id=call_id,
                        request_hash=trip.request_hash,
                        parsed=outcome.value.model_dump(mode="json"),
                        attempts=attempts,
                        corrections=correction,
                        tool_calls=tool_calls,
                        latency_s=latency_s,
                        input_tokens=tokens_in,
                        output_tokens=tokens_out,
                        cost_usd=cost,
                    )
                    self._record(request, True, latency_s, attempts, tokens_in, tokens_out, cost)
                    reply = ModelReply(
                        value=outcome.value,
                        provider=self.backend.provider,
                        model=trip.raw.model or self.backend.model,
                        latency_s=latency_s,
                        input_tokens=tokens_in,
                        output_tokens=tokens_out,
                        cost_usd=cost,
                        attempts=attempts,
                        corrections=correction,
                        raw_text=trip.raw.text,
                        request_hash=trip.request_hash,
                        call_id=call_id,
                        cached=cached,
                        rejected=tuple(rejected),
                        tool_calls=tool_calls,
                    )
                    return reply, result
                self._write(
                    "invalid",
                    call_id=call_id,
                    request_hash=trip.request_hash,
                    check=check,
                    problems=list(problems),
                )
                rejected.append("; ".join(problems))
                messages.append(WireMessage("assistant", (trip.raw.text,)))
                messages.append(WireMessage("user", (correction_message(problems),)))
                correction += 1
            raise ReplyValidationError(
                f"{self.name} reply for {request.output_schema.__name__} stayed invalid after "
                f"{self.max_corrections} corrective retries (max_corrections). Problems:\n"
                + "\n".join(f"  - {p}" for p in problems)
                + "\nLast reply:\n"
                + quote(trip.raw.text or _calls_text(trip.raw.tool_calls))
            )
        except (Exception, asyncio.CancelledError) as exc:
            latency_s = time.monotonic() - started
            self._write(
                "failure",
                call_id=call_id,
                error_type=type(exc).__name__,
                message=str(exc),
                latency_s=latency_s,
            )
            cost = self._cost(cached and attempts == 0, billed_in, billed_out)
            self._record(request, False, latency_s, attempts, tokens_in, tokens_out, cost)
            raise

    async def _call_tool(
        self,
        tools: dict[str, Tool],
        call: ToolCall,
        allowed: bool,
        request: ModelRequest[Any],
        call_id: str,
    ) -> ToolResult:
        """Run one tool call (off the event loop: a tool may simulate), record it, and return
        what the model reads; a refusal or a ``LangmpError`` becomes an error result."""
        started = time.monotonic()
        tool = tools.get(call.name)
        if tool is None:
            offered = ", ".join(tools) or "none"
            content, is_error = f"no tool named {call.name!r}; tools offered: {offered}", True
        elif not allowed:
            content, is_error = _budget_note(request.max_tool_calls), True
        else:
            content, is_error = await asyncio.to_thread(_run_tool, tool, call)
        self._write(
            "tool_call",
            call_id=call_id,
            tool_call_id=call.id,
            name=call.name,
            arguments=call.arguments,
            result=content,
            is_error=is_error,
            latency_s=time.monotonic() - started,
        )
        return ToolResult(call.id, call.name, content, is_error)

    async def _round_trip(
        self, wire: WireRequest, call_id: str, purpose: str, correction: int, deadline: Deadline
    ) -> _RoundTrip:
        if self.transcript is not None:
            fields = self.transcript.request_fields(wire)
        else:
            fields = {"request_hash": wire.content_hash()}
        request_hash = str(fields["request_hash"])
        self._write(
            "request",
            call_id=call_id,
            provider=self.backend.provider,
            model=self.backend.model,
            purpose=purpose,
            correction=correction,
            **fields,
        )
        cache_key = ReplyCache.key(self.backend.provider, self.backend.model, request_hash)
        hit = self.cache.get(cache_key) if self.cache is not None else None
        if hit is not None:
            self._write_response(call_id, request_hash, hit, 0.0, 0, cached=True)
            return _RoundTrip(hit, 0, True, request_hash)

        def on_failure(number: int, error: BaseException, delay_s: float | None) -> None:
            self._write(
                "attempt_error",
                call_id=call_id,
                request_hash=request_hash,
                attempt=number,
                error_type=type(error).__name__,
                message=str(error),
                status_code=getattr(error, "status_code", None),
                retry_after_s=getattr(error, "retry_after_s", None),
                next_delay_s=delay_s,
            )

        sent = time.monotonic()
        raw, attempts = await acall_with_retries(
            lambda timeout_s: self.backend.asend(wire, timeout_s),
            self.retry,
            deadline,
            rng=self._rng,
            on_failure=on_failure,
        )
        self._write_response(call_id, request_hash, raw, time.monotonic() - sent, attempts)
        if self.cache is not None:
            self.cache.put(cache_key, raw)
        return _RoundTrip(raw, attempts, False, request_hash)

    def _write_response(
        self,
        call_id: str,
        request_hash: str,
        raw: RawReply,
        latency_s: float,
        attempts: int,
        *,
        cached: bool = False,
    ) -> None:
        self._write(
            "response",
            call_id=call_id,
            request_hash=request_hash,
            **raw.to_json(),
            latency_s=latency_s,
            attempts=attempts,
            cached=cached,
        )

    def _encode_parts(self, parts: tuple[UserPart | str, ...]) -> tuple[WirePart, ...]:
        wire: list[WirePart] = []
        for part in parts:
            if isinstance(part, str):
                wire.append(part)
            elif isinstance(part, TextPart):
                wire.append(part.text)
            elif isinstance(part, ImagePart):
                if part.label:
                    wire.append(part.label)
                wire.append(encode_image(part.image, self.images))
        return tuple(wire)

    def _write(self, event: str, **fields: object) -> None:
        if self.transcript is not None:
            self.transcript.write(event, **fields)

    def _record(
        self,
        request: ModelRequest[T],
        ok: bool,
        latency_s: float,
        attempts: int,
        tokens_in: int | None,
        tokens_out: int | None,
        cost: float | None,
    ) -> None:
        self.usage.record(
            CallRecord(
                provider=self.backend.provider,
                model=self.backend.model,
                purpose=request.purpose,
                ok=ok,
                latency_s=latency_s,
                attempts=attempts,
                input_tokens=tokens_in,
                output_tokens=tokens_out,
                cost_usd=cost,
                cached=ok and attempts == 0,
            )
        )

    def _cost(
        self, all_cached: bool, billed_in: int | None, billed_out: int | None
    ) -> float | None:
        """Cost of the round trips that reached the provider; cache hits are free."""
        if all_cached:
            return 0.0
        return self.usage.cost_usd(self.backend.model, billed_in, billed_out)

    def close(self) -> None:
        self.backend.close()
        if self._owns_transcript and self.transcript is not None:
            self.transcript.close()

    async def aclose(self) -> None:
        """Close from async code (also closes the running loop's connections)."""
        await self.backend.aclose()
        if self._owns_transcript and self.transcript is not None:
            self.transcript.close()

    def __enter__(self) -> StructuredModel:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    async def __aenter__(self) -> StructuredModel:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.aclose()


def _run_tool(tool: Tool, call: ToolCall) -> tuple[str, bool]:
    try:
        arguments = json.loads(call.arguments or "{}")
    except ValueError as error:
        return f"the arguments are not JSON ({error}); send one JSON object", True
    if not isinstance(arguments, dict):
        return f"the arguments must be one JSON object, got {call.arguments[:80]!r}", True
    try:
        return tool.run(arguments), False
    except LangmpError as error:
        return str(error), True


def _budget_note(max_tool_calls: int) -> str:
    return (
        f"not run: the {max_tool_calls} tool calls allowed are used up; answer now with only the "
        "JSON object"
    )


def _calls_text(calls: tuple[ToolCall, ...]) -> str:
    return "; ".join(f"{c.name}({c.arguments})" for c in calls)


def _add(total: int | None, value: int | None) -> int | None:
    if value is None:
        return total
    return value if total is None else total + value
