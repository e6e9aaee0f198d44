"""The types every model call passes through, and the two protocols at the seams.

``ModelRequest`` / ``ModelReply`` are what callers (decomposer, generator, judges) see.
``WireRequest`` / ``RawReply`` are what one provider round trip sees: the conversation so far with
images already encoded, and the raw text that came back. ``Backend`` is the one thing a provider
file implements; everything else (retries, validation, records) is shared in ``model.py``.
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


@dataclass(frozen=True, eq=False)
class ModelRequest(Generic[T]):
    """One question to a model: system text, user content, and the schema the answer must fit.

    ``user`` parts may be plain strings; they become ``TextPart`` on construction.

    ``purpose`` tags the call in the transcript and usage report (for example ``"decomposer"``).
    ``temperature`` of None leaves the provider's default (some reasoning models accept no other).
    """

    system: str
    user: tuple[UserPart | str, ...]
    output_schema: type[T]
    purpose: str = ""
    temperature: float | None = None
    max_output_tokens: int = 4096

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
    """One turn of the conversation a provider sees; parts are text or encoded images."""

    role: Role
    parts: tuple[WirePart, ...]


@dataclass(frozen=True)
class WireRequest:
    """One provider round trip: the whole conversation so far and the JSON schema of the answer."""

    system: str
    messages: tuple[WireMessage, ...]
    schema_name: str
    json_schema: Mapping[str, Any]
    temperature: float | None
    max_output_tokens: int

    def canonical(self) -> dict[str, Any]:
        """Plain-JSON form with images as their hashes: what the content hash and diffs use."""
        return {
            "system": self.system,
            "messages": [
                {"role": m.role, "parts": [_canonical_part(p) for p in m.parts]}
                for m in self.messages
            ],
            "schema_name": self.schema_name,
            "json_schema": self.json_schema,
            "temperature": self.temperature,
            "max_output_tokens": self.max_output_tokens,
        }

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
    """What one round trip returned, before any parsing."""

    text: str
    input_tokens: int | None = None
    output_tokens: int | None = None
    model: str = ""
    finish_reason: str | None = None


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
