"""A person as the model: through files in a folder, or on the console.

Folder mode writes each round trip to ``DIR/NNNN-<hash>/``: ``request.md`` (system text and
conversation, images linked), the images, ``schema.json``, and waits for ``reply.json`` (or
``reply.txt``) to appear there and stop changing. Paste the request into a chat UI, or act as the
paper's human judge. The reply is validated like any model's; if it is wrong, the problems come
back as the next request folder. Where the request offers tools, ``request.md`` lists them and a
reply of ``{"tool_calls": [{"name": ..., "arguments": {...}}]}`` calls them; their results come
back as the next request folder. Console mode prints the same and reads the reply from stdin,
ending at a line holding only ``.``.
"""

from __future__ import annotations

import asyncio
import json
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import TextIO

from langmp.errors import InvalidInputError, ProviderTimeoutError
from langmp.models.base import EncodedImage, RawReply, ToolCall, WireRequest

REPLY_NAMES = ("reply.json", "reply.txt")


def render_request(request: WireRequest, image_names: list[str]) -> str:
    """Markdown a person can read: system text, tools, each turn, images as links, the task."""
    lines = ["# System", "", request.system, ""]
    if request.tools:
        lines += ["# Tools you may call before you answer", ""]
        for tool in request.tools:
            lines += [
                f"## {tool.name}",
                "",
                tool.description,
                "",
                "Arguments (JSON schema):",
                "",
                "```json",
                json.dumps(tool.parameters, indent=1),
                "```",
                "",
            ]
    images = iter(image_names)
    for message in request.messages:
        lines += [f"# {message.role.capitalize()}", ""]
        for result in message.tool_results:
            kind = "error" if result.is_error else "result"
            lines += [f"Tool {kind} of {result.name} ({result.call_id}):", "", result.content, ""]
        for part in message.parts:
            if isinstance(part, EncodedImage):
                name = next(images)
                lines += [f"![{name}]({name})", ""]
            else:
                lines += [part, ""]
        for call in message.tool_calls:
            lines += [f"Tool call {call.id}: {call.name}({call.arguments})", ""]
    lines += [
        "# Your answer",
        "",
        f"Write one JSON object matching schema.json ({request.schema_name}) to reply.json.",
    ]
    if request.tools:
        lines += [
            "",
            "Or call tools first: write reply.json as "
            '`{"tool_calls": [{"name": "TOOL", "arguments": {...}}]}` (that key alone); their '
            "results come back in the next request folder.",
        ]
    return "\n".join(lines) + "\n"


def manual_reply(text: str, request: WireRequest, model: str) -> RawReply:
    """A person's reply: tool calls when it is ``{"tool_calls": [...]}`` and tools were
    offered, else the answer text (validated like any model's)."""
    if request.tools:
        try:
            data = json.loads(text)
        except ValueError:
            data = None
        if isinstance(data, dict) and set(data) == {"tool_calls"}:
            return RawReply(text="", model=model, tool_calls=_manual_calls(data["tool_calls"]))
    return RawReply(text=text, model=model)


def _manual_calls(calls: object) -> tuple[ToolCall, ...]:
    if not isinstance(calls, list) or not calls:
        raise InvalidInputError(
            'reply.json: "tool_calls" must be a non-empty list of {"name": ..., "arguments": {...}}'
        )
    found = []
    for i, call in enumerate(calls):
        if not (isinstance(call, dict) and isinstance(call.get("name"), str)):
            raise InvalidInputError(
                f'reply.json: tool_calls.{i} must be {{"name": "TOOL", "arguments": {{...}}}}, '
                f"got {json.dumps(call)[:80]}"
            )
        found.append(ToolCall(f"manual-{i}", call["name"], json.dumps(call.get("arguments", {}))))
    return tuple(found)


def write_request_folder(folder: Path, request: WireRequest) -> None:
    """Images, schema and request.md into ``folder`` (created)."""
    folder.mkdir(parents=True, exist_ok=True)
    names: list[str] = []
    for message in request.messages:
        for part in message.parts:
            if isinstance(part, EncodedImage):
                name = f"image_{len(names)}{part.suffix}"
                (folder / name).write_bytes(part.data)
                names.append(name)
    (folder / "schema.json").write_text(json.dumps(request.json_schema, indent=2) + "\n")
    (folder / "request.json").write_text(json.dumps(request.canonical(), indent=1) + "\n")
    # Renamed into place, so that whoever watches for request.md never reads half of it.
    partial = folder / "request.md.partial"
    partial.write_text(render_request(request, names))
    partial.replace(folder / "request.md")


class ManualBackend:
    """Folder mode. ``timeout_s`` bounds each wait; ``poll_interval_s`` sets how often it looks."""

    provider = "manual"

    def __init__(
        self, folder: str | Path, *, timeout_s: float = 3600.0, poll_interval_s: float = 0.5
    ) -> None:
        if not (timeout_s > 0 and poll_interval_s > 0):
            raise InvalidInputError(
                f"timeout_s={timeout_s}, poll_interval_s={poll_interval_s}; both must be > 0"
            )
        self.folder = Path(folder)
        self.model = str(self.folder)
        self.timeout_s = timeout_s
        self.poll_interval_s = poll_interval_s
        self._lock = threading.Lock()
        self._count = 0

    def _next_folder(self, request: WireRequest) -> Path:
        self.folder.mkdir(parents=True, exist_ok=True)
        with self._lock:
            existing = sum(1 for p in self.folder.iterdir() if p.is_dir())
            self._count = max(self._count, existing) + 1
            number = self._count
        return self.folder / f"{number:04d}-{request.content_hash()[:8]}"

    async def asend(self, request: WireRequest, timeout_s: float) -> RawReply:
        folder = self._next_folder(request)
        write_request_folder(folder, request)
        limit_s = min(timeout_s, self.timeout_s)
        deadline = time.monotonic() + limit_s
        last_seen: tuple[Path, int, int] | None = None
        while time.monotonic() < deadline:
            found = _reply_file(folder)
            if found is not None:
                stat = found.stat()
                seen = (found, stat.st_size, stat.st_mtime_ns)
                if seen == last_seen and stat.st_size > 0:
                    return manual_reply(found.read_text(encoding="utf-8"), request, self.model)
                last_seen = seen
            await asyncio.sleep(self.poll_interval_s)
        raise ProviderTimeoutError(
            f"no {' or '.join(REPLY_NAMES)} in {folder} within {limit_s:.3g} s; write one there "
            "(or raise timeout_s)"
        )

    def close(self) -> None:
        return None

    async def aclose(self) -> None:
        return None


def _reply_file(folder: Path) -> Path | None:
    for name in REPLY_NAMES:
        path = folder / name
        if path.is_file():
            return path
    return None


class ConsoleBackend:
    """Console mode: prints the request (images saved to ``image_dir``) and reads the reply."""

    provider = "manual"
    model = "console"

    def __init__(
        self,
        *,
        input_stream: TextIO | None = None,
        output_stream: TextIO | None = None,
        image_dir: str | Path | None = None,
    ) -> None:
        self._in = input_stream or sys.stdin
        self._out = output_stream or sys.stdout
        self.image_dir = Path(image_dir or tempfile.mkdtemp(prefix="langmp-manual-"))
        self._count = 0

    async def asend(self, request: WireRequest, timeout_s: float) -> RawReply:
        self._count += 1
        folder = self.image_dir / f"{self._count:04d}"
        write_request_folder(folder, request)
        self._out.write((folder / "request.md").read_text())
        self._out.write(f"(images and schema in {folder})\nEnd your reply with a line '.':\n")
        self._out.flush()
        text = await asyncio.to_thread(self._read_reply)
        return manual_reply(text, request, self.model)

    def _read_reply(self) -> str:
        lines: list[str] = []
        for line in self._in:
            if line.strip() == ".":
                break
            lines.append(line)
        return "".join(lines)

    def close(self) -> None:
        return None

    async def aclose(self) -> None:
        return None
