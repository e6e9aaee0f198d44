"""The types every model call passes through, and the two protocols at the seams.

``ModelRequest`` / ``ModelReply`` are what callers (decomposer, generator, judges) see.
``WireRequest`` / ``RawReply`` are what one provider round trip sees: the conversation so far with
images already encoded, and the raw text that came back. ``Backend`` is the one thing a provider
file implements; everything else (retries, validation, records) is shared in ``model.py``.
A request may offer ``Tool`` s: the model then calls them (``ToolCall``) and reads their
``ToolResult`` s, at most ``max_tool_calls`` times, before it answers.
"""

from __future__ import annotations

import base64
import hashlib
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Generic, Literal, Protocol, TypeVar, overload, runtime_checkable

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel

from langmp.errors import InvalidInputError

T = TypeVar("T", bound=BaseModel)
R = TypeVar("R")

Role = Literal["user", "assistant"]


@dataclass(frozen=True, eq=False)
class TextPart:
    """A piece of text in the user turn."""

    text: str


@dataclass(frozen=True, eq=False)
class ImagePart:
    """An RGB image in the user turn: uint8 pixels (H, W, 3), or PNG/JPEG file bytes.

    ``label`` is optional text placed just before the image (for example the camera name).
    """

    image: NDArray[np.uint8] | bytes = field(repr=False)
    label: str = ""


UserPart = TextPart | ImagePart


@dataclass(frozen=True)
class ToolSpec:
    """A function offered to the model: its name, what it is for, and the JSON schema of its
    arguments (an object schema). What every provider's wire format declares."""

    name: str
    description: str
    parameters: Mapping[str, Any]

    def canonical(self) -> dict[str, Any]:
        return {"name": self.name, "description": self.description, "parameters": self.parameters}


@dataclass(frozen=True)
class Tool:
    """A ``ToolSpec`` with the code that answers it.

    ``run`` takes the call's arguments (the parsed JSON object) and returns the result text the
    model reads; a ``LangmpError`` it raises goes back to the model as an error result, so the
    model can fix its arguments.
    """

    spec: ToolSpec
    run: Callable[[dict[str, Any]], str] = field(repr=False)


@dataclass(frozen=True)
class ToolCall:
    """One call the model made: the provider's call id ("" where it gives none), the tool's
    name, the arguments as JSON text (as the model wrote them, not yet parsed), and
    ``signature``, an opaque token some providers need echoed back (Gemini's thought signature,
    base64)."""

    id: str
    name: str
    arguments: str
    signature: str = ""

    def canonical(self) -> dict[str, Any]:
        fields: dict[str, Any] = {"id": self.id, "name": self.name, "arguments": self.arguments}
        if self.signature:
            fields["signature"] = self.signature
        return fields

    @classmethod
    def from_canonical(cls, data: Mapping[str, Any]) -> ToolCall:
        return cls(
            str(data.get("id", "")),
            str(data["name"]),
            str(data.get("arguments", "{}")),
            str(data.get("signature", "")),
        )


@dataclass(frozen=True)
class ToolResult:
    """What a tool returned to the call ``call_id`` of tool ``name``; ``is_error`` when the call
    was refused or its arguments were wrong."""

    call_id: str
    name: str
    content: str
    is_error: bool = False

    def canonical(self) -> dict[str, Any]:
        return {
            "call_id": self.call_id,
            "name": self.name,
            "content": self.content,
            "is_error": self.is_error,
        }


@dataclass(frozen=True, eq=False)
class ModelRequest(Generic[T]):
    """One question to a model: system text, user content, and the schema the answer must fit.

    ``user`` parts may be plain strings; they become ``TextPart`` on construction.

    ``purpose`` tags the call in the transcript and usage report (for example ``"decomposer"``).
    ``temperature`` of None leaves the provider's default (some reasoning models accept no other).
    ``tools`` may be called ``max_tool_calls`` times in all before the answer; calls past that
    are refused with a note to answer now.
    """

    system: str
    user: tuple[UserPart | str, ...]
    output_schema: type[T]
    purpose: str = ""
    temperature: float | None = None
    max_output_tokens: int = 4096
    tools: tuple[Tool, ...] = ()
    max_tool_calls: int = 0

    def __post_init__(self) -> None:
        parts = tuple(TextPart(p) if isinstance(p, str) else p for p in self.user)
        for p in parts:
            if not isinstance(p, TextPart | ImagePart):
                raise InvalidInputError(
                    f"user part {p!r} is a {type(p).__name__}; expected str, TextPart or ImagePart"
                )
        object.__setattr__(self, "user", parts)
        if not (isinstance(self.output_schema, type) and issubclass(self.output_schema, BaseModel)):
            raise InvalidInputError(
                f"output_schema {self.output_schema!r} is not a pydantic BaseModel subclass"
            )
        if self.max_output_tokens < 1:
            raise InvalidInputError(f"max_output_tokens={self.max_output_tokens}; must be >= 1")
        names = [t.spec.name for t in self.tools]
        if len(set(names)) != len(names):
            raise InvalidInputError(f"tool names must be distinct, got {names}")
        if self.tools and self.max_tool_calls < 1:
            raise InvalidInputError(
                f"max_tool_calls={self.max_tool_calls} with tools {names}; must be >= 1"
            )


@dataclass(frozen=True)
class ModelReply(Generic[T]):
    """A validated answer plus where it came from and what it cost.

    ``attempts`` counts provider round trips (transport retries and corrective retries together);
    ``corrections`` counts only the rounds where validation errors were sent back, and
    ``rejected`` holds those rounds' problems, one line per round, oldest first.
    Tokens and cost are None where the provider did not report them or the price is unknown.
    """

    value: T
    provider: str
    model: str
    latency_s: float
    input_tokens: int | None
    output_tokens: int | None
    cost_usd: float | None
    attempts: int
    corrections: int
    raw_text: str
    request_hash: str
    call_id: str
    cached: bool = False
    rejected: tuple[str, ...] = ()
    tool_calls: int = 0
    """Tool calls the model made before this answer (refused ones included)."""


@dataclass(frozen=True)
class CheckedReply(Generic[T, R]):
    """A reply together with what the caller's ``validate`` made of it (e.g. a ``Subtask``)."""

    reply: ModelReply[T]
    result: R


@runtime_checkable
class VisionLanguageModel(Protocol):
    """What the policy layer calls. Sync for the agent loop, async for benchmarks.

    ``validate`` turns the schema-valid reply into the caller's domain object, or raises a
    ``LangmpError`` whose message goes back to the model in the same bounded correction rounds
    as schema problems (``max_corrections``); the result comes back as ``CheckedReply.result``.
    """

    @property
    def name(self) -> str:
        """``provider:model``, as in the model string that built it."""
        ...

    @overload
    def complete(self, request: ModelRequest[T]) -> ModelReply[T]: ...

    @overload
    def complete(
        self, request: ModelRequest[T], validate: Callable[[T], R]
    ) -> CheckedReply[T, R]: ...

    @overload
    async def acomplete(self, request: ModelRequest[T]) -> ModelReply[T]: ...

    @overload
    async def acomplete(
        self, request: ModelRequest[T], validate: Callable[[T], R]
    ) -> CheckedReply[T, R]: ...

    def close(self) -> None: ...

    async def aclose(self) -> None: ...


@dataclass(frozen=True)
class EncodedImage:
    """An image as sent: file bytes, MIME type, size after resizing, and SHA-256 of the bytes."""

    data: bytes = field(repr=False)
    mime_type: str
    width_px: int
    height_px: int
    sha256: str

    @property
    def suffix(self) -> str:
        return ".png" if self.mime_type == "image/png" else ".jpg"

    def base64(self) -> str:
        return base64.b64encode(self.data).decode("ascii")

    def data_url(self) -> str:
        return f"data:{self.mime_type};base64,{self.base64()}"


WirePart = str | EncodedImage


@dataclass(frozen=True)
class WireMessage:
    """One turn of the conversation a provider sees; parts are text or encoded images.

    An assistant turn may hold the ``tool_calls`` it made; the user turn after it holds their
    ``tool_results``, in the same order.
    """

    role: Role
    parts: tuple[WirePart, ...]
    tool_calls: tuple[ToolCall, ...] = ()
    tool_results: tuple[ToolResult, ...] = ()

    def canonical(self) -> dict[str, Any]:
        parts = [_canonical_part(p) for p in self.parts]
        fields: dict[str, Any] = {"role": self.role, "parts": parts}
        if self.tool_calls:
            fields["tool_calls"] = [c.canonical() for c in self.tool_calls]
        if self.tool_results:
            fields["tool_results"] = [r.canonical() for r in self.tool_results]
        return fields


@dataclass(frozen=True)
class WireRequest:
    """One provider round trip: the whole conversation so far and the JSON schema of the answer."""

    system: str
    messages: tuple[WireMessage, ...]
    schema_name: str
    json_schema: Mapping[str, Any]
    temperature: float | None
    max_output_tokens: int
    tools: tuple[ToolSpec, ...] = ()

    def canonical(self) -> dict[str, Any]:
        """Plain-JSON form with images as their hashes: what the content hash and diffs use.

        Tool fields appear only when used, so requests without tools hash as they always did.
        """
        canonical: dict[str, Any] = {
            "system": self.system,
            "messages": [m.canonical() for m in self.messages],
            "schema_name": self.schema_name,
            "json_schema": self.json_schema,
            "temperature": self.temperature,
            "max_output_tokens": self.max_output_tokens,
        }
        if self.tools:
            canonical["tools"] = [t.canonical() for t in self.tools]
        return canonical

    def content_hash(self) -> str:
        return canonical_hash(self.canonical())


def _canonical_part(part: WirePart) -> dict[str, Any]:
    if isinstance(part, str):
        return {"text": part}
    return {
        "image_sha256": part.sha256,
        "mime_type": part.mime_type,
        "width_px": part.width_px,
        "height_px": part.height_px,
    }


def canonical_hash(canonical: Mapping[str, Any]) -> str:
    """SHA-256 of sorted-key compact JSON; stable across runs and machines."""
    text = json.dumps(canonical, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class RawReply:
    """What one round trip returned, before any parsing: text, or ``tool_calls`` (with any text
    the model wrote beside them)."""

    text: str
    input_tokens: int | None = None
    output_tokens: int | None = None
    model: str = ""
    finish_reason: str | None = None
    tool_calls: tuple[ToolCall, ...] = ()

    def to_json(self) -> dict[str, Any]:
        """The reply as the transcript and the cache store it."""
        return {
            "raw_text": self.text,
            "input_tokens": self.input_tokens,
            "output_tokens": self.output_tokens,
            "model": self.model,
            "finish_reason": self.finish_reason,
            "tool_calls": [c.canonical() for c in self.tool_calls],
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> RawReply:
        return cls(
            text=str(data.get("raw_text", data.get("text", ""))),
            input_tokens=data.get("input_tokens"),
            output_tokens=data.get("output_tokens"),
            model=str(data.get("model") or ""),
            finish_reason=data.get("finish_reason"),
            tool_calls=tuple(ToolCall.from_canonical(c) for c in data.get("tool_calls") or ()),
        )


class Backend(Protocol):
    """One provider. ``asend`` performs exactly one round trip: no retries, no validation.

    It must honour ``timeout_s`` itself where the SDK allows (the caller also enforces it), and
    map failures to ``TransientProviderError`` (retryable), ``ProviderTimeoutError`` or
    ``ProviderError`` from ``langmp.models.retry`` / ``langmp.errors``.
    """

    provider: str
    model: str

    async def asend(self, request: WireRequest, timeout_s: float) -> RawReply: ...

    def close(self) -> None:
        """Release connections (those of the running loop are left to ``aclose``)."""
        ...

    async def aclose(self) -> None:
        """Release connections, including those of the running loop."""
        ...
