"""OpenAI chat completions through the ``openai`` SDK: OpenAI, vLLM, Ollama, llama.cpp, LM Studio,
OpenRouter, anything that speaks ``POST {base_url}/chat/completions``.

Structured output uses ``response_format = {"type": "json_schema", ...}`` (``strict`` only when
the schema qualifies for OpenAI's strict mode); ``schema_mode="text"`` instead describes the
schema in the system text, for servers that reject ``response_format``. Tools go out as
``tools`` of type ``function``; the model's ``tool_calls`` come back on the assistant turn and
their results as ``role: tool`` messages. The SDK's retries are off (``max_retries=0``):
``langmp.models.retry`` decides.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

from pydantic import BaseModel

from langmp.errors import MissingExtraError, ProviderError
from langmp.models._loops import PerLoop
from langmp.models._shape import MALFORMED_BODY_ERRORS, count, dig, shown, text_or
from langmp.models.base import RawReply, ToolCall, ToolSpec, WireRequest
from langmp.models.retry import stainless_sdk_error
from langmp.models.structured import safe_name, schema_instruction

try:
    import openai
except ImportError as exc:  # pragma: no cover - exercised by the registry test
    raise MissingExtraError(
        "the OpenAI provider needs the openai SDK: pip install 'langmp[openai]'"
    ) from exc

SchemaMode = Literal["json_schema", "json_object", "text"]


_SDK_ERRORS: tuple[type[Exception], ...] = (openai.OpenAIError, *MALFORMED_BODY_ERRORS)


class OpenAICompatibleBackend:
    """One chat-completions endpoint and model. ``provider`` is how it appears in records."""

    def __init__(
        self,
        model: str,
        *,
        api_key: str,
        base_url: str | None = None,
        provider: str = "openai-compatible",
        schema_mode: SchemaMode = "json_schema",
        token_limit_field: Literal["max_completion_tokens", "max_tokens"] = "max_tokens",
        extra_body: Mapping[str, Any] | None = None,
    ) -> None:
        self.provider = provider
        self.model = model
        self.base_url = base_url
        self.schema_mode: SchemaMode = schema_mode
        self.token_limit_field = token_limit_field
        self.extra_body = dict(extra_body or {})
        self._api_key = api_key
        self._clients: PerLoop[openai.AsyncOpenAI] = PerLoop(self._make_client)

    def _make_client(self) -> openai.AsyncOpenAI:
        kwargs: dict[str, Any] = {"api_key": self._api_key, "max_retries": 0}
        if self.base_url is not None:
            kwargs["base_url"] = self.base_url
        return openai.AsyncOpenAI(**kwargs)

    def request_body(self, request: WireRequest) -> dict[str, Any]:
        """The chat-completions arguments (everything but model and timeout)."""
        system = request.system
        if self.schema_mode != "json_schema":
            system += schema_instruction(request.schema_name, request.json_schema)
        messages: list[dict[str, Any]] = [{"role": "system", "content": system}]
        for message in request.messages:
            if message.role == "assistant":
                text = "".join(p for p in message.parts if isinstance(p, str))
                turn: dict[str, Any] = {"role": "assistant", "content": text or None}
                if message.tool_calls:
                    turn["tool_calls"] = [
                        {
                            "id": c.id,
                            "type": "function",
                            "function": {"name": c.name, "arguments": c.arguments},
                        }
                        for c in message.tool_calls
                    ]
                elif not text:
                    turn["content"] = ""
                messages.append(turn)
                continue
            messages.extend(
                {"role": "tool", "tool_call_id": r.call_id, "content": r.content}
                for r in message.tool_results
            )
            if not message.parts:
                continue
            content = [
                {"type": "text", "text": p}
                if isinstance(p, str)
                else {"type": "image_url", "image_url": {"url": p.data_url()}}
                for p in message.parts
            ]
            messages.append({"role": "user", "content": content})
        body: dict[str, Any] = {
            "messages": messages,
            self.token_limit_field: request.max_output_tokens,
        }
        if request.tools:
            body["tools"] = [_function(t) for t in request.tools]
        if request.temperature is not None:
            body["temperature"] = request.temperature
        if self.schema_mode == "json_schema":
            strict = strict_schema(request.json_schema)
            body["response_format"] = {
                "type": "json_schema",
                "json_schema": {
                    "name": safe_name(request.schema_name),
                    "schema": strict if strict is not None else dict(request.json_schema),
                    "strict": strict is not None,
                },
            }
        elif self.schema_mode == "json_object":
            body["response_format"] = {"type": "json_object"}
        return body

    async def asend(self, request: WireRequest, timeout_s: float) -> RawReply:
        client = self._clients.get()
        body = self.request_body(request)
        try:
            completion = await client.chat.completions.create(
                model=self.model, timeout=timeout_s, extra_body=self.extra_body or None, **body
            )
        except _SDK_ERRORS as exc:
            raise stainless_sdk_error(
                exc, openai, f"{self.provider}:{self.model}", timeout_s, str(self.base_url)
            ) from exc
        return self.raw_reply(completion)

    def raw_reply(self, completion: Any) -> RawReply:
        """The first choice's text; ``ProviderError`` naming what a malformed 200 lacks."""
        label = f"{self.provider}:{self.model}"
        choices = dig(completion, "choices")
        if not isinstance(choices, list) or not choices:
            raise ProviderError(f"{label} returned no choices: {shown(completion)}")
        message = dig(choices, 0, "message")
        if not isinstance(message, dict | BaseModel):
            raise ProviderError(f"{label} returned a choice with no message: {shown(choices)}")
        calls = _tool_calls(dig(message, "tool_calls"), label)
        content = dig(message, "content")
        if content is None and calls:
            content = ""
        elif content is None:
            content = text_or(dig(message, "refusal"), "")
        elif isinstance(content, list):  # some compatible servers send content parts
            content = "".join(text_or(dig(part, "text"), "") for part in content)
        if not isinstance(content, str):
            raise ProviderError(
                f"{label} returned message content of type {type(content).__name__}, "
                f"expected text: {shown(content)}"
            )
        return RawReply(
            text=content,
            input_tokens=count(dig(completion, "usage", "prompt_tokens")),
            output_tokens=count(dig(completion, "usage", "completion_tokens")),
            model=text_or(dig(completion, "model"), "") or self.model,
            finish_reason=text_or(dig(choices, 0, "finish_reason"), "") or None,
            tool_calls=calls,
        )

    def close(self) -> None:
        self._clients.close_all(lambda c: c.close())

    async def aclose(self) -> None:
        await self._clients.aclose_current(lambda c: c.close())
        self.close()


def _function(tool: ToolSpec) -> dict[str, Any]:
    strict = strict_schema(tool.parameters)
    return {
        "type": "function",
        "function": {
            "name": tool.name,
            "description": tool.description,
            "parameters": strict if strict is not None else dict(tool.parameters),
            "strict": strict is not None,
        },
    }


def _tool_calls(calls: Any, label: str) -> tuple[ToolCall, ...]:
    """The message's function calls; ``ProviderError`` for one without a name."""
    if not isinstance(calls, list):
        return ()
    found = []
    for call in calls:
        name = dig(call, "function", "name")
        if not isinstance(name, str) or not name:
            raise ProviderError(f"{label} returned a tool call without a name: {shown(call)}")
        arguments = text_or(dig(call, "function", "arguments"), "{}")
        found.append(ToolCall(text_or(dig(call, "id"), ""), name, arguments))
    return tuple(found)


def strict_schema(schema: Mapping[str, Any]) -> dict[str, Any] | None:
    """A copy with ``additionalProperties: false`` on every object, if every property is
    required (OpenAI strict mode's rule); None when the schema has optional fields."""
    copy: dict[str, Any] = _deep_copy(schema)
    return copy if _make_strict(copy) else None


def _deep_copy(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _deep_copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_deep_copy(v) for v in value]
    return value


def _make_strict(node: Any) -> bool:
    if isinstance(node, list):
        return all(_make_strict(item) for item in node)
    if not isinstance(node, dict):
        return True
    if node.get("type") == "object" and "properties" in node:
        if set(node.get("required", [])) != set(node["properties"]):
            return False
        node["additionalProperties"] = False
    for key, child in node.items():
        if key in ("default", "examples", "const", "enum"):
            continue
        if not _make_strict(child):
            return False
    return True
