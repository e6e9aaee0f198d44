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
        return RawReply.from_json(data)

    def put(self, key: str, reply: RawReply) -> None:
        path = self._path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.part")
        partial.write_text(
            json.dumps(reply.to_json()),
            encoding="utf-8",
        )
        os.replace(partial, path)
