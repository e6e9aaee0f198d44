"""Optional on-disk cache of raw replies, keyed by provider, model and request content hash.

A hit skips the network and returns the stored raw text, which then goes through the same
validation as a fresh reply. Files are written atomically (temp file, then rename) so concurrent
runs sharing a cache folder never read half a reply.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from langmp.models.base import RawReply


class ReplyCache:
    """One JSON file per cached round trip under ``root/<2 hex>/<key>.json``."""

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.root = Path(root)

    @staticmethod
    def key(provider: str, model: str, request_hash: str) -> str:
        return hashlib.sha256(f"{provider}\n{model}\n{request_hash}".encode()).hexdigest()

    def _path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.json"

    def get(self, key: str) -> RawReply | None:
        path = self._path(key)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (FileNotFoundError, json.JSONDecodeError):
            return None
        return RawReply(
            text=str(data["text"]),
            input_tokens=data.get("input_tokens"),
            output_tokens=data.get("output_tokens"),
            model=str(data.get("model", "")),
            finish_reason=data.get("finish_reason"),
        )

    def put(self, key: str, reply: RawReply) -> None:
        path = self._path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.part")
        partial.write_text(
            json.dumps(
                {
                    "text": reply.text,
                    "input_tokens": reply.input_tokens,
                    "output_tokens": reply.output_tokens,
                    "model": reply.model,
                    "finish_reason": reply.finish_reason,
                }
            ),
            encoding="utf-8",
        )
        os.replace(partial, path)
