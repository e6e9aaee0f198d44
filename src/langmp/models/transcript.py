"""The run's JSONL transcript: one line per event, appended, flushed and fsynced as it happens.

A crash loses at most the line being written. Images are written once each, as files named by
their SHA-256 next to the transcript, and referenced by relative path, so the JSONL stays small
and a person can open the exact pictures the model saw.

Events (field ``event``): ``request`` (one round trip's full conversation), ``response`` (raw
text, tokens, latency), ``attempt_error`` (a failed try and the delay before the next),
``invalid`` (validation problems sent back), ``tool_call`` (a tool the model called: its
arguments and the result it read), ``reply`` (the accepted, parsed value) and ``failure`` (the
error the caller got). All share ``call_id``; round-trip events share
``request_hash``, the key ``replay.py`` matches on.
"""

from __future__ import annotations

import json
import os
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from langmp.errors import InvalidInputError
from langmp.models.base import EncodedImage, WireRequest


class Transcript:
    """Append-only JSONL writer; safe to share between threads and between models of one run."""

    def __init__(self, path: str | os.PathLike[str], *, images_dir: str | None = None) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.images_dir = (
            Path(images_dir) if images_dir else self.path.with_name(self.path.stem + "_images")
        )
        self._lock = threading.Lock()
        self._file = self.path.open("a", encoding="utf-8")

    def write(self, event: str, **fields: Any) -> None:
        """Append one event line and make it durable before returning."""
        line = json.dumps({"event": event, "t_unix": time.time(), **fields}, default=str)
        with self._lock:
            if self._file.closed:
                raise InvalidInputError(f"transcript {self.path} is closed; cannot write {event}")
            self._file.write(line + "\n")
            self._file.flush()
            os.fsync(self._file.fileno())

    def save_image(self, image: EncodedImage) -> str:
        """Write ``image`` once (named by hash); return its path relative to the transcript."""
        target = self.images_dir / f"{image.sha256[:20]}{image.suffix}"
        if not target.exists():
            self.images_dir.mkdir(parents=True, exist_ok=True)
            partial = target.with_suffix(target.suffix + ".part")
            partial.write_bytes(image.data)
            os.replace(partial, target)
        return os.path.relpath(target, self.path.parent)

    def request_fields(self, request: WireRequest) -> dict[str, Any]:
        """The canonical request with each image part given its file reference."""
        canonical = request.canonical()
        for message, wire_message in zip(canonical["messages"], request.messages, strict=True):
            for part, wire_part in zip(message["parts"], wire_message.parts, strict=True):
                if isinstance(wire_part, EncodedImage):
                    part["file"] = self.save_image(wire_part)
        return {"request_hash": request.content_hash(), "request": canonical}

    def close(self) -> None:
        with self._lock:
            if not self._file.closed:
                self._file.close()

    def __enter__(self) -> Transcript:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_events(path: str | os.PathLike[str]) -> Iterator[dict[str, Any]]:
    """Events of a transcript in order; a torn last line (crash mid-write) is skipped."""
    try:
        with Path(path).open(encoding="utf-8") as handle:
            lines = handle.read().splitlines()
    except UnicodeDecodeError as error:
        raise InvalidInputError(
            f"replay transcript {path} is not a langmp transcript (not UTF-8 text: {error.reason} "
            f"at byte {error.start})"
        ) from None
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            yield json.loads(line)
        except json.JSONDecodeError:
            if number == len(lines):
                return
            raise InvalidInputError(f"{path}:{number} is not a JSON line: {line[:80]!r}") from None
