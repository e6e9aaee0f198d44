"""openpi's wire format: msgpack with numpy arrays packed as openpi's ``msgpack_numpy.py`` packs
them (``__ndarray__`` maps of raw bytes, dtype string and shape; ``__npgeneric__`` for scalars).

Ours rather than ``openpi-client``'s because that package declares ``numpy<2``; the encoding is
byte-for-byte the same, so a stock openpi server reads it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from langmp.errors import InvalidInputError, MissingExtraError

try:
    import msgpack
except ImportError as exc:  # pragma: no cover - the dev install has it
    raise MissingExtraError(
        "the openpi method needs msgpack and websockets: pip install 'langmp[openpi]'"
    ) from exc


def _pack_array(obj: Any) -> Any:
    if isinstance(obj, np.ndarray | np.generic) and obj.dtype.kind in ("V", "O", "c"):
        raise InvalidInputError(f"openpi's wire format cannot carry dtype {obj.dtype}")
    if isinstance(obj, np.ndarray):
        return {
            b"__ndarray__": True,
            b"data": obj.tobytes(),
            b"dtype": obj.dtype.str,
            b"shape": obj.shape,
        }
    if isinstance(obj, np.generic):
        return {b"__npgeneric__": True, b"data": obj.item(), b"dtype": obj.dtype.str}
    return obj


def _unpack_array(obj: dict[Any, Any]) -> Any:
    if b"__ndarray__" in obj:
        return np.ndarray(buffer=obj[b"data"], dtype=np.dtype(obj[b"dtype"]), shape=obj[b"shape"])
    if b"__npgeneric__" in obj:
        return np.dtype(obj[b"dtype"]).type(obj[b"data"])
    return obj


def packb(message: Any) -> bytes:
    """One message as a binary websocket frame carries it."""
    data: bytes = msgpack.packb(message, default=_pack_array)
    return data


def unpackb(data: bytes) -> Any:
    """The message in one binary frame; arrays come back as read-only numpy views."""
    return msgpack.unpackb(data, object_hook=_unpack_array)
