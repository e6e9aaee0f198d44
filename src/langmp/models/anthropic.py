"""Anthropic Messages API through the ``anthropic`` SDK.

Structured output is a forced tool call: one tool whose ``input_schema`` is the answer's JSON
schema and ``tool_choice`` naming it, which every current Claude model supports; the tool input
becomes the raw reply text. If the model answers in text instead, that text is parsed like any
other. ``schema_mode="text"`` skips the tool and describes the schema in the system text.
Offered tools join the answer tool, with ``tool_choice`` "any": a ``tool_use`` block of another
tool is a call, answered by a ``tool_result`` block in the next user turn.
SDK retries are off (``max_retries=0``): ``langmp.models.retry`` decides.
"""

from __future__ import annotations

import json
from typing import Any, Literal

from langmp.errors import MissingExtraError, ProviderError
from langmp.models._loops import PerLoop
from langmp.models._shape import MALFORMED_BODY_ERRORS, count, dig, shown, text_or
from langmp.models.base import RawReply, ToolCall, WireRequest
from langmp.models.retry import stainless_sdk_error
from langmp.models.structured import safe_name, schema_instruction

try:
    import anthropic
except ImportError as exc:  # pragma: no cover - exercised by the registry test
    raise MissingExtraError(
        "the Anthropic provider needs the anthropic SDK: pip install 'langmp[anthropic]'"
    ) from exc


_SDK_ERRORS: tuple[type[Exception], ...] = (anthropic.AnthropicError, *MALFORMED_BODY_ERRORS)


class AnthropicBackend:
    """One Claude model."""

    provider = "anthropic"

    def __init__(
        self,
        model: str,
        *,
        api_key: str,
        base_url: str | None = None,
        schema_mode: Literal["tool", "text"] = "tool",
    ) -> None:
        self.model = model
        self.base_url = base_url
        self.schema_mode = schema_mode
        self._api_key = api_key
        self._clients: PerLoop[anthropic.AsyncAnthropic] = PerLoop(self._make_client)

    def _make_client(self) -> anthropic.AsyncAnthropic:
        return anthropic.AsyncAnthropic(
            api_key=self._api_key, base_url=self.base_url, max_retries=0
        )

    def request_body(self, request: WireRequest) -> dict[str, Any]:
        """The messages.create arguments (everything but model and timeout)."""
        messages: list[dict[str, Any]] = []
        for message in request.messages:
            content: list[dict[str, Any]] = [
                {
                    "type": "tool_result",
                    "tool_use_id": r.call_id,
                    "content": r.content,
                    "is_error": r.is_error,
                }
                for r in message.tool_results
            ]
            content += [
                {"type": "text", "text": p}
                if isinstance(p, str)
                else {
                    "type": "image",
                    "source": {"type": "base64", "media_type": p.mime_type, "data": p.base64()},
                }
                for p in message.parts
            ]
            content += [
                {
                    "type": "tool_use",
                    "id": c.id,
                    "name": c.name,
                    "input": json.loads(c.arguments or "{}"),
                }
                for c in message.tool_calls
            ]
            messages.append({"role": message.role, "content": content})
        body: dict[str, Any] = {
            "system": request.system,
            "messages": messages,
            "max_tokens": request.max_output_tokens,
        }
        if request.temperature is not None:
            body["temperature"] = request.temperature
        if self.schema_mode == "tool":
            name = safe_name(request.schema_name)
            body["tools"] = [
                {
                    "name": name,
                    "description": f"Give the answer as a {request.schema_name} object.",
                    "input_schema": dict(request.json_schema),
                }
            ]
            body["tool_choice"] = {"type": "tool", "name": name}
        else:
            body["system"] += schema_instruction(request.schema_name, request.json_schema)
        if request.tools:
            body["tools"] = [
                *body.get("tools", ()),
                *(
                    {"name": t.name, "description": t.description, "input_schema": t.parameters}
                    for t in request.tools
                ),
            ]
            # The answer tool is one choice among the tools now: "any" makes the model call one.
            body["tool_choice"] = {"type": "any" if self.schema_mode == "tool" else "auto"}
        return body

    async def asend(self, request: WireRequest, timeout_s: float) -> RawReply:
        client = self._clients.get()
        body = self.request_body(request)
        try:
            message = await client.messages.create(model=self.model, timeout=timeout_s, **body)
        except _SDK_ERRORS as exc:
            raise stainless_sdk_error(
                exc, anthropic, f"anthropic:{self.model}", timeout_s, self.base_url or "default"
            ) from exc
        return self.raw_reply(message, request.schema_name)

    def raw_reply(self, message: Any, schema_name: str = "") -> RawReply:
        """The forced tool's input as JSON, else the text blocks; ``ProviderError`` naming what
        a malformed 200 lacks."""
        label = f"anthropic:{self.model}"
        answer = safe_name(schema_name) if self.schema_mode == "tool" and schema_name else None
        return RawReply(
            text=_reply_text(message, label, answer),
            tool_calls=_tool_calls(message, label, answer),
            input_tokens=count(dig(message, "usage", "input_tokens")),
            output_tokens=count(dig(message, "usage", "output_tokens")),
            model=text_or(dig(message, "model"), "") or self.model,
            finish_reason=text_or(dig(message, "stop_reason"), "") or None,
        )

    def close(self) -> None:
        self._clients.close_all(lambda c: c.close())

    async def aclose(self) -> None:
        await self._clients.aclose_current(lambda c: c.close())
        self.close()


def _tool_calls(message: Any, label: str, answer: str | None) -> tuple[ToolCall, ...]:
    """The tool_use blocks other than the answer's; none once the model has answered."""
    blocks = dig(message, "content")
    if not isinstance(blocks, list):
        return ()
    uses = [b for b in blocks if dig(b, "type") == "tool_use"]
    if any(dig(b, "name") == answer for b in uses):
        return ()
    calls = []
    for block in uses:
        name, tool_input = dig(block, "name"), dig(block, "input")
        if not isinstance(name, str) or not isinstance(tool_input, dict):
            raise ProviderError(
                f"{label} returned a tool_use block without a name or input: {shown(block)}"
            )
        calls.append(ToolCall(text_or(dig(block, "id"), ""), name, json.dumps(tool_input)))
    return tuple(calls)


def _reply_text(message: Any, label: str, answer: str | None = None) -> str:
    blocks = dig(message, "content")
    if not isinstance(blocks, list):
        raise ProviderError(f"{label} returned no content blocks: {shown(message)}")
    for block in blocks:
        if dig(block, "type") == "tool_use" and (answer is None or dig(block, "name") == answer):
            tool_input = dig(block, "input")
            if not isinstance(tool_input, dict):
                raise ProviderError(
                    f"{label} returned a tool_use block without an input object: {shown(block)}"
                )
            try:
                return json.dumps(tool_input)
            except (ValueError, RecursionError) as exc:
                raise ProviderError(f"{label} tool input cannot be read: {exc!r}") from exc
    return "".join(text_or(dig(b, "text"), "") for b in blocks if dig(b, "type") == "text")
