"""Replay a recorded transcript: each request gets the raw reply recorded for the same content.

Requests are matched by ``WireRequest.content_hash`` (system, conversation with image hashes,
schema, settings), not by position, so concurrent calls replay in any order. A request with the
same content recorded k times can be replayed k times, in recorded order. The raw text then goes
through validation again, so a replay also re-checks the schema. A request that is not in the
transcript raises ``ReplayMismatchError`` with a diff against the closest recorded request.
"""

from __future__ import annotations

import difflib
import json
import threading
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from langmp.errors import InvalidInputError, ReplayMismatchError
from langmp.models.base import Backend, RawReply, WireRequest
from langmp.models.transcript import read_events

_MAX_DIFF_LINES = 80


@dataclass(frozen=True)
class _Recorded:
    request_hash: str
    request: dict[str, Any]
    reply: RawReply


class ReplayBackend:
    """A ``Backend`` that answers from a transcript file instead of a network."""

    provider = "replay"

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise InvalidInputError(f"replay transcript {self.path} does not exist")
        self._lock = threading.Lock()
        self._queues: dict[str, deque[_Recorded]] = {}
        self._order: list[_Recorded] = []
        models: list[str] = []
        pending: dict[tuple[str, str], dict[str, Any]] = {}
        for event in read_events(self.path):
            key = (str(event.get("call_id")), str(event.get("request_hash")))
            if event["event"] == "request":
                pending[key] = event
                models.append(f"{event.get('provider')}:{event.get('model')}")
            elif event["event"] == "response" and key in pending:
                recorded = _Recorded(
                    request_hash=key[1],
                    request=_without_files(pending.pop(key)["request"]),
                    reply=RawReply.from_json(event),
                )
                self._queues.setdefault(recorded.request_hash, deque()).append(recorded)
                self._order.append(recorded)
        if not self._order:
            raise InvalidInputError(f"replay transcript {self.path} holds no answered requests")
        self.model = models[0] if len(set(models)) == 1 else "mixed"

    def mentions(self, text: str) -> bool:
        """Whether any recorded request holds ``text`` (a quick check that a transcript was
        recorded for this task before a run starts)."""
        needle = json.dumps(text, ensure_ascii=False)[1:-1]
        return any(needle in json.dumps(r.request, ensure_ascii=False) for r in self._order)

    def take(self, request: WireRequest) -> RawReply | None:
        """The next recorded reply to ``request``, or None when none is left for it."""
        with self._lock:
            queue = self._queues.get(request.content_hash())
            return queue.popleft().reply if queue else None

    def remaining(self) -> int:
        """Recorded replies not yet replayed."""
        with self._lock:
            return sum(len(q) for q in self._queues.values())

    async def asend(self, request: WireRequest, timeout_s: float) -> RawReply:
        request_hash = request.content_hash()
        with self._lock:
            queue = self._queues.get(request_hash)
            if queue:
                return queue.popleft().reply
            unconsumed = [r for q in self._queues.values() for r in q]
        raise ReplayMismatchError(self._mismatch_message(request, request_hash, unconsumed))

    def _mismatch_message(
        self, request: WireRequest, request_hash: str, unconsumed: list[_Recorded]
    ) -> str:
        asked = _pretty(request.canonical())
        if request_hash in self._queues:
            head = (
                f"request {request_hash[:12]} was recorded "
                f"{sum(r.request_hash == request_hash for r in self._order)} time(s) in "
                f"{self.path} and has been replayed that often already"
            )
        else:
            head = f"request {request_hash[:12]} is not in the recorded transcript {self.path}"
        pool = unconsumed or self._order
        closest = max(
            pool, key=lambda r: difflib.SequenceMatcher(None, _pretty(r.request), asked).ratio()
        )
        diff = list(
            difflib.unified_diff(
                _pretty(closest.request).splitlines(),
                asked.splitlines(),
                fromfile=f"recorded {closest.request_hash[:12]}",
                tofile=f"requested {request_hash[:12]}",
                lineterm="",
                n=2,
            )
        )
        if len(diff) > _MAX_DIFF_LINES:
            diff = [*diff[:_MAX_DIFF_LINES], f"... ({len(diff) - _MAX_DIFF_LINES} more lines)"]
        return (
            f"{head}; the run diverged from the recording. Diff against the closest recorded "
            f"request ({len(unconsumed)} not yet replayed):\n" + "\n".join(diff)
        )

    def close(self) -> None:
        return None

    async def aclose(self) -> None:
        return None


def _without_files(request: dict[str, Any]) -> dict[str, Any]:
    """The canonical request as hashed: image parts lose the transcript's file reference."""
    messages = [{**m, "parts": [_drop_file(p) for p in m["parts"]]} for m in request["messages"]]
    return {**request, "messages": messages}


def _drop_file(part: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in part.items() if k != "file"}


def _pretty(canonical: dict[str, Any]) -> str:
    return json.dumps(canonical, indent=1, sort_keys=True, ensure_ascii=False)


class RecordedFirstBackend:
    """A live backend that answers from a recording first: a request the recording holds gets
    its recorded reply, any other goes to the provider. This is how a resumed run gets back to
    where it stopped without paying for, or waiting on, the calls it already made."""

    def __init__(self, live: Backend, recorded: ReplayBackend) -> None:
        self.live = live
        self.recorded = recorded
        self.provider = live.provider
        self.model = live.model
        self.replayed = 0

    async def asend(self, request: WireRequest, timeout_s: float) -> RawReply:
        reply = self.recorded.take(request)
        if reply is not None:
            self.replayed += 1
            return reply
        return await self.live.asend(request, timeout_s)

    def close(self) -> None:
        self.live.close()

    async def aclose(self) -> None:
        await self.live.aclose()
