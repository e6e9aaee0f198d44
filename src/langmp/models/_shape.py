"""Reading provider responses whose shape may not match what their SDK types promise.

The openai and anthropic SDKs build response objects without validating them, so a 200 whose
JSON has the wrong shape yields missing or wrongly typed fields, or a bare ``str`` when the
content type is not JSON; reading such a field raises whatever Python raises. ``dig`` walks
these objects and says None instead, so each backend can name what is missing in a
``ProviderError``.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel

MALFORMED_BODY_ERRORS: tuple[type[Exception], ...] = (
    ValueError,
    TypeError,
    AttributeError,
    KeyError,
    IndexError,
    RecursionError,
)
"""What an SDK raises while reading a 200 body that is not JSON or not of the expected shape."""


def dig(node: Any, *path: str | int) -> Any:
    """``node.a.b[0]`` for ``path=("a", "b", 0)``; None where a step is missing or mistyped."""
    for step in path:
        if isinstance(step, int):
            if not isinstance(node, list) or not 0 <= step < len(node):
                return None
            node = node[step]
        elif isinstance(node, dict):
            node = node.get(step)
        elif isinstance(node, BaseModel):
            node = getattr(node, step, None)
        else:
            return None
    return node


def count(value: Any) -> int | None:
    """A token count if it is a non-negative int, else None (an odd count is not an answer)."""
    if isinstance(value, int) and not isinstance(value, bool) and value >= 0:
        return value
    return None


def text_or(value: Any, default: str) -> str:
    return value if isinstance(value, str) else default


def shown(node: Any, limit: int = 200) -> str:
    """A short picture of a response object for error messages."""
    text = repr(node)
    return text if len(text) <= limit else text[:limit] + "..."
