"""From raw model text to a validated pydantic instance, or a list of problems to send back.

Native JSON-schema modes usually give clean JSON, but local servers and text-only modes wrap it
in code fences or prose, or leave trailing commas. ``extract_json`` finds the object; pydantic
checks types and declared bounds (``Field(ge=..., le=...)``); ``non_finite_paths`` rejects NaN
and infinities, which pydantic floats accept by default. The problems are phrased for the model.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Generic

from pydantic import BaseModel, ValidationError

from langmp.models.base import T

_FENCE = re.compile(r"```(?:json|JSON)?\s*\n?(.*?)```", re.DOTALL)
_TRAILING_COMMA = re.compile(r",(\s*[}\]])")


class JSONNotFoundError(ValueError):
    """No JSON object could be read from the text."""


def extract_json(text: str) -> dict[str, Any]:
    """The first JSON object in ``text``: whole text, then code fences, then balanced braces.

    Each candidate is also tried with trailing commas removed. Raises ``JSONNotFoundError``.
    """
    for candidate in _candidates(text):
        for variant in (candidate, _TRAILING_COMMA.sub(r"\1", candidate)):
            try:
                value = json.loads(variant)
            except json.JSONDecodeError:
                continue
            if isinstance(value, dict):
                return value
    raise JSONNotFoundError("no JSON object found in the reply")


def _candidates(text: str) -> Iterator[str]:
    stripped = text.strip()
    yield stripped
    for match in _FENCE.finditer(text):
        yield match.group(1).strip()
    for start in (i for i, ch in enumerate(text) if ch == "{"):
        end = _matching_brace(text, start)
        if end is not None:
            yield text[start : end + 1]


def _matching_brace(text: str, start: int) -> int | None:
    """Index of the brace closing ``text[start]``, skipping braces inside JSON strings."""
    depth = 0
    in_string = False
    escaped = False
    for i in range(start, len(text)):
        ch = text[i]
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                return i
    return None


def non_finite_paths(value: Any, path: str = "") -> list[str]:
    """Dotted paths of every NaN or infinite float inside nested dicts/lists/tuples."""
    if isinstance(value, float):
        return [] if math.isfinite(value) else [path or "<root>"]
    if isinstance(value, Mapping):
        return [p for k, v in value.items() for p in non_finite_paths(v, _join(path, str(k)))]
    if isinstance(value, list | tuple):
        return [p for i, v in enumerate(value) for p in non_finite_paths(v, _join(path, str(i)))]
    return []


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


@dataclass(frozen=True)
class ParseOutcome(Generic[T]):
    """Either ``value`` (valid) or ``problems`` (one line each, for the model to fix)."""

    value: T | None
    problems: tuple[str, ...]
    parsed_json: dict[str, Any] | None

    @property
    def ok(self) -> bool:
        return self.value is not None


def parse_reply(text: str, schema: type[T]) -> ParseOutcome[T]:
    """Extract, validate against ``schema`` and check finiteness; never raises on bad input."""
    try:
        data = extract_json(text)
    except JSONNotFoundError:
        return ParseOutcome(
            None, ("The reply contained no JSON object; reply with exactly one JSON object.",), None
        )
    try:
        value = schema.model_validate(data)
    except ValidationError as exc:
        return ParseOutcome(None, tuple(_describe(e) for e in exc.errors()), data)
    bad = non_finite_paths(value.model_dump(mode="python"))
    if bad:
        return ParseOutcome(
            None, tuple(f"{p}: number must be finite (got NaN or infinity)" for p in bad), data
        )
    return ParseOutcome(value, (), data)


def _describe(error: Mapping[str, Any]) -> str:
    location = ".".join(str(part) for part in error.get("loc", ())) or "<root>"
    got = error.get("input")
    shown = json.dumps(got, default=str)[:120] if got is not None else "nothing"
    return f"{location}: {error.get('msg', 'invalid')} (got {shown})"


def correction_message(problems: tuple[str, ...]) -> str:
    """The follow-up user turn that asks the model to fix its previous reply."""
    lines = "\n".join(f"- {p}" for p in problems)
    return (
        "Your previous reply could not be accepted:\n"
        f"{lines}\n"
        "Reply again with only one JSON object that satisfies the schema and fixes every problem."
    )


def schema_instruction(schema_name: str, json_schema: Mapping[str, Any]) -> str:
    """System-text suffix for providers without a native schema mode (or as a reminder)."""
    return (
        f"\n\nAnswer with exactly one JSON object named {schema_name} that satisfies this JSON "
        "schema, and nothing else:\n" + json.dumps(json_schema, sort_keys=True)
    )


def schema_for(model: type[BaseModel]) -> dict[str, Any]:
    """The JSON schema sent to providers (pydantic's, which carries ge/le as minimum/maximum)."""
    return model.model_json_schema()


def quote(text: str, limit: int = 2000) -> str:
    """The reply as it goes into error messages: indented, cut at ``limit`` characters."""
    cut = text if len(text) <= limit else text[:limit] + f"... [{len(text) - limit} more chars]"
    return "\n".join("    " + line for line in (cut.splitlines() or [""]))


def safe_name(name: str) -> str:
    """A schema or tool name as OpenAI and Anthropic accept it: ``[a-zA-Z0-9_-]{1,64}``."""
    cleaned = "".join(ch if ch.isascii() and (ch.isalnum() or ch in "_-") else "_" for ch in name)
    return cleaned[:64] or "reply"
