"""Google Gemini (``generateContent``) through ``google-genai``, e.g. Gemini Robotics-ER.

Structured output uses ``response_mime_type="application/json"`` with ``response_json_schema``
(pydantic's JSON schema as is, bounds included). ``schema_mode="text"`` instead describes the
schema in the system instruction, as it does when tools are offered: many Gemini models refuse
function calling together with a JSON response type. Tools go out as ``functionDeclarations``;
the model's ``functionCall`` parts (with their thought signatures) are echoed back with a
``functionResponse`` part per result in the next user turn. SDK retries are off
(``HttpRetryOptions(attempts=1)``, which also disables its implicit connection-error retry);
the per-request timeout goes in
``http_options.timeout`` (milliseconds) and ``langmp.models.retry`` bounds it again.
"""

from __future__ import annotations

import base64
import json
from typing import Any, Literal

from langmp.errors import MissingExtraError, ProviderError, ProviderTimeoutError
from langmp.models._loops import PerLoop
from langmp.models._shape import MALFORMED_BODY_ERRORS
from langmp.models.base import RawReply, ToolCall, ToolResult, WireRequest
from langmp.models.retry import RETRYABLE_STATUS, TransientProviderError, parse_retry_after_s
from langmp.models.structured import schema_instruction

try:
    import httpx2
    from google import genai
    from google.genai import errors as genai_errors
    from google.genai import types
except ImportError as exc:  # pragma: no cover - exercised by the registry test
    raise MissingExtraError(
        "the Gemini provider needs the google-genai SDK: pip install 'langmp[gemini]'"
    ) from exc


class GeminiBackend:
    """One Gemini model on the Gemini API (API-key auth)."""

    provider = "gemini"

    def __init__(
        self,
        model: str,
        *,
        api_key: str,
        base_url: str | None = None,
        api_version: str | None = None,
        schema_mode: Literal["json_schema", "text"] = "json_schema",
    ) -> None:
        self.model = model
        self.base_url = base_url
        self.api_version = api_version
        self.schema_mode = schema_mode
        self._api_key = api_key
        self._clients: PerLoop[genai.Client] = PerLoop(self._make_client)

    def _make_client(self) -> genai.Client:
        options = types.HttpOptions(
            base_url=self.base_url,
            api_version=self.api_version,
            retry_options=types.HttpRetryOptions(attempts=1),
        )
        return genai.Client(api_key=self._api_key, vertexai=False, http_options=options)

    def contents(self, request: WireRequest) -> list[types.Content]:
        contents: list[types.Content] = []
        for message in request.messages:
            parts = [_function_response(r) for r in message.tool_results]
            parts += [
                types.Part.from_text(text=p)
                if isinstance(p, str)
                else types.Part.from_bytes(data=p.data, mime_type=p.mime_type)
                for p in message.parts
            ]
            parts += [_function_call(c) for c in message.tool_calls]
            role = "model" if message.role == "assistant" else "user"
            contents.append(types.Content(role=role, parts=parts))
        return contents

    def config(self, request: WireRequest, timeout_s: float) -> types.GenerateContentConfig:
        kwargs: dict[str, Any] = {
            "system_instruction": request.system,
            "max_output_tokens": request.max_output_tokens,
            "http_options": types.HttpOptions(
                timeout=max(1, round(timeout_s * 1000)),
                retry_options=types.HttpRetryOptions(attempts=1),
            ),
        }
        if request.temperature is not None:
            kwargs["temperature"] = request.temperature
        if request.tools:
            kwargs["tools"] = [
                types.Tool(
                    function_declarations=[
                        types.FunctionDeclaration(
                            name=t.name,
                            description=t.description,
                            parameters_json_schema=dict(t.parameters),
                        )
                        for t in request.tools
                    ]
                )
            ]
            kwargs["automatic_function_calling"] = types.AutomaticFunctionCallingConfig(
                disable=True
            )
        if self.schema_mode == "json_schema" and not request.tools:
            kwargs["response_mime_type"] = "application/json"
            kwargs["response_json_schema"] = dict(request.json_schema)
        else:
            kwargs["system_instruction"] += schema_instruction(
                request.schema_name, request.json_schema
            )
        return types.GenerateContentConfig(**kwargs)

    async def asend(self, request: WireRequest, timeout_s: float) -> RawReply:
        client = self._clients.get()
        contents, config = self.contents(request), self.config(request, timeout_s)
        try:
            response = await client.aio.models.generate_content(
                model=self.model, contents=contents, config=config
            )
        except genai_errors.APIError as exc:
            message = f"gemini:{self.model} HTTP {exc.code}: {exc.message or exc.details}"
            if exc.code in RETRYABLE_STATUS:
                headers = getattr(exc.response, "headers", None)
                raise TransientProviderError(
                    message,
                    status_code=exc.code,
                    retry_after_s=parse_retry_after_s(dict(headers) if headers else None),
                ) from exc
            raise ProviderError(message) from exc
        except httpx2.TimeoutException as exc:
            raise ProviderTimeoutError(
                f"gemini:{self.model} gave no answer within {timeout_s:.3g} s"
            ) from exc
        except httpx2.TransportError as exc:
            raise TransientProviderError(
                f"gemini:{self.model} connection failed ({self.base_url or 'default'}): {exc!r}"
            ) from exc
        except MALFORMED_BODY_ERRORS as exc:  # a 200 whose body is not JSON of the right shape
            raise ProviderError(f"gemini:{self.model} failed: {exc!r}") from exc
        if not response.candidates:
            feedback = response.prompt_feedback
            blocked = feedback.block_reason if feedback is not None else None
            raise ProviderError(
                f"gemini:{self.model} returned no candidates"
                + (f" (prompt blocked: {blocked})" if blocked else "")
            )
        usage = response.usage_metadata
        reason = response.candidates[0].finish_reason
        finish = str(reason.value if hasattr(reason, "value") else reason) if reason else None
        return RawReply(
            text=_text_of(response),
            tool_calls=_calls_of(response),
            input_tokens=usage.prompt_token_count if usage is not None else None,
            output_tokens=usage.candidates_token_count if usage is not None else None,
            model=response.model_version or self.model,
            finish_reason=finish,
        )

    def close(self) -> None:
        self._clients.close_all(lambda c: c.aio.aclose())

    async def aclose(self) -> None:
        await self._clients.aclose_current(lambda c: c.aio.aclose())
        self.close()


def _text_of(response: types.GenerateContentResponse) -> str:
    """All text parts of the first candidate (``response.text`` warns on thought parts)."""
    if response.candidates is None or response.candidates[0].content is None:
        return ""
    parts = response.candidates[0].content.parts or []
    return "".join(p.text for p in parts if p.text and not p.thought)


def _calls_of(response: types.GenerateContentResponse) -> tuple[ToolCall, ...]:
    """The first candidate's function calls, each with its thought signature (base64)."""
    if response.candidates is None or response.candidates[0].content is None:
        return ()
    calls = []
    for part in response.candidates[0].content.parts or []:
        call = part.function_call
        if call is None:
            continue
        if not call.name:
            raise ProviderError(f"a Gemini function call without a name: {call!r}")
        signature = part.thought_signature
        calls.append(
            ToolCall(
                id=call.id or "",
                name=call.name,
                arguments=json.dumps(call.args or {}),
                signature=base64.b64encode(signature).decode("ascii") if signature else "",
            )
        )
    return tuple(calls)


def _function_call(call: ToolCall) -> types.Part:
    """A call as the model made it, signature included (Gemini 3 refuses a turn without it)."""
    return types.Part(
        function_call=types.FunctionCall(
            id=call.id or None, name=call.name, args=json.loads(call.arguments or "{}")
        ),
        thought_signature=base64.b64decode(call.signature) if call.signature else None,
    )


def _function_response(result: ToolResult) -> types.Part:
    key = "error" if result.is_error else "result"
    return types.Part(
        function_response=types.FunctionResponse(
            id=result.call_id or None, name=result.name, response={key: result.content}
        )
    )
