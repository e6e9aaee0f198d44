"""From raw model text to a validated pydantic instance, or a list of problems to send back.

Native JSON-schema modes usually give clean JSON, but local servers and text-only modes wrap it
in code fences or prose, or leave trailing commas. ``extract_json`` finds the object in one
linear pass, within ``ReplyLimits`` (size, nesting depth) and the call's deadline, so a
degenerate reply fails typed and on time; pydantic checks types and declared bounds
(``Field(ge=..., le=...)``); ``non_finite_paths`` rejects NaN and infinities, which pydantic
floats accept by default. The problems are phrased for the model.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Generic

from pydantic import BaseModel, ValidationError

from langmp.errors import InvalidInputError, ReplyValidationError
from langmp.models.base import T
from langmp.models.retry import Deadline

_FENCE = re.compile(r"```(?:json|JSON)?\s*\n?(.*?)```", re.DOTALL)
_TRAILING_COMMA = re.compile(r",(\s*[}\]])")
_STRUCTURE = re.compile(r'[{}"\\]')
_MAX_PROBLEMS = 20
"""Problems listed per correction; a list of 10,000 bad items needs no 10,000 lines."""


@dataclass(frozen=True)
class ReplyLimits:
    """Bounds on reading one reply, so that a degenerate answer costs little and fails typed.

    ``max_reply_chars``: longer replies are refused outright (never parsed, never sent back);
    ``max_depth``: JSON nested deeper is a problem sent back to the model.
    """

    max_reply_chars: int = 262_144
    max_depth: int = 32

    def __post_init__(self) -> None:
        for name in ("max_reply_chars", "max_depth"):
            if getattr(self, name) < 1:
                raise InvalidInputError(f"{name}={getattr(self, name)}; must be >= 1")


class JSONNotFoundError(ValueError):
    """No JSON object could be read from the text."""


class JSONTooDeepError(JSONNotFoundError):
    """The only JSON in the text nests deeper than ``ReplyLimits.max_depth``."""


def extract_json(
    text: str, limits: ReplyLimits = ReplyLimits(), deadline: Deadline | None = None
) -> dict[str, Any]:
    """The first JSON object in ``text``: whole text, then code fences, then balanced braces.

    Each candidate is also tried with trailing commas removed. Raises ``JSONNotFoundError``
    (``JSONTooDeepError`` if only over-deep JSON was found), and ``ReplyValidationError`` when
    the text is longer than ``limits.max_reply_chars`` or the deadline passes mid-search.
    """
    if len(text) > limits.max_reply_chars:
        raise ReplyValidationError(
            f"reply is {len(text)} chars, over max_reply_chars={limits.max_reply_chars} "
            "(ReplyLimits); not parsed"
        )
    too_deep = False
    for candidate in _candidates(text, limits.max_depth):
        for variant in _variants(candidate):
            try:
                value = json.loads(variant)
            except RecursionError:
                too_deep = True
                continue
            except ValueError:  # JSONDecodeError, or an integer past Python's digit limit
                continue
            if not isinstance(value, dict):
                continue
            if _depth_exceeds(value, limits.max_depth):
                too_deep = True
                continue
            return value
        if deadline is not None and deadline.remaining_s() <= 0:
            raise ReplyValidationError(
                f"reading the {len(text)}-char reply ran past the call's time budget "
                f"(total_timeout_s={deadline.total_s:g})"
            )
    if too_deep:
        raise JSONTooDeepError(f"the reply's JSON nests deeper than max_depth={limits.max_depth}")
    raise JSONNotFoundError("no JSON object found in the reply")


def _variants(candidate: str) -> Iterator[str]:
    yield candidate
    without = _TRAILING_COMMA.sub(r"\1", candidate)
    if without != candidate:
        yield without


def _candidates(text: str, max_depth: int) -> Iterator[str]:
    stripped = text.strip()
    yield stripped
    for match in _FENCE.finditer(text):
        fenced = match.group(1).strip()
        if fenced != stripped:
            yield fenced
    for start, end in _balanced_braces(text, max_depth):
        yield text[start : end + 1]


def _balanced_braces(text: str, max_depth: int) -> list[tuple[int, int]]:
    """(start, end) of each balanced ``{...}`` outside JSON strings, by start; one pass.

    Braces opened inside ``max_depth`` others are left out: their candidates would add up to
    quadratic work, and JSON that deep is refused anyway.
    """
    spans: list[tuple[int, int]] = []
    opened: list[int] = []
    in_string = False
    escaped_at = -2
    for match in _STRUCTURE.finditer(text):
        i, ch = match.start(), match.group()
        if in_string:
            if ch == "\\" and escaped_at != i - 1:
                escaped_at = i
            elif ch == '"' and escaped_at != i - 1:
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch == "{":
            opened.append(i)
        elif ch == "}" and opened:
            start = opened.pop()
            if len(opened) < max_depth:
                spans.append((start, i))
    spans.sort()
    return spans


def _depth_exceeds(value: Any, max_depth: int) -> bool:
    """Whether dicts/lists nest deeper than ``max_depth`` (iterative: no recursion limit)."""
    stack: list[tuple[Any, int]] = [(value, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > max_depth:
            return True
        children = node.values() if isinstance(node, dict) else node
        stack.extend((c, depth + 1) for c in children if isinstance(c, dict | list))
    return False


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


def parse_reply(
    text: str,
    schema: type[T],
    limits: ReplyLimits = ReplyLimits(),
    deadline: Deadline | None = None,
) -> ParseOutcome[T]:
    """Extract, validate against ``schema`` and check finiteness.

    Problems the model can fix come back in the outcome; only a limit that makes reading the
    reply pointless (size, deadline) raises, as ``ReplyValidationError``.
    """
    try:
        data = extract_json(text, limits, deadline)
    except JSONTooDeepError as exc:
        return ParseOutcome(None, (f"{exc}; reply with one flat JSON object.",), None)
    except JSONNotFoundError:
        return ParseOutcome(
            None, ("The reply contained no JSON object; reply with exactly one JSON object.",), None
        )
    try:
        value = schema.model_validate(data)
    except ValidationError as exc:
        return ParseOutcome(None, _listed([_describe(e) for e in exc.errors()]), data)
    bad = non_finite_paths(value.model_dump(mode="python"))
    if bad:
        return ParseOutcome(
            None, _listed([f"{p}: number must be finite (got NaN or infinity)" for p in bad]), data
        )
    return ParseOutcome(value, (), data)


def _listed(problems: list[str]) -> tuple[str, ...]:
    if len(problems) <= _MAX_PROBLEMS:
        return tuple(problems)
    more = f"... and {len(problems) - _MAX_PROBLEMS} more problems of the same kinds"
    return (*problems[:_MAX_PROBLEMS], more)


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
