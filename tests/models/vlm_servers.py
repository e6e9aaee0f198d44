"""A real HTTP server on 127.0.0.1 that speaks three VLM wire formats, driven by a script.

- OpenAI chat completions: ``POST /v1/chat/completions``
- Gemini generateContent: ``POST /{version}/models/{model}:generateContent``
- Anthropic messages: ``POST /v1/messages``

Each incoming request takes the next ``Step`` from the script (replies, error statuses with
Retry-After, delays, bodies trickled byte by byte, dropped connections) and is recorded with its
parsed JSON body, so tests can check exactly what the real SDKs sent, images included.
"""

from __future__ import annotations

import base64
import json
import socket
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

from langmp.constants import CARTESIAN_DOFS
from langmp.policy.generator import MotionPlan


@dataclass(frozen=True)
class Step:
    """What the server does with one request.

    ``text`` is the model's answer; ``status`` other than 200 sends an error body instead.
    ``delay_s`` waits before the headers; ``trickle_s`` waits between body bytes after them.
    ``drop`` closes the connection without answering; ``raw_body`` replaces the JSON body and
    ``content_type`` its header. ``tool_calls`` (name, arguments) makes the model call those
    tools instead of answering, in the path's own wire format.
    """

    text: str = ""
    status: int = 200
    headers: dict[str, str] = field(default_factory=dict)
    delay_s: float = 0.0
    trickle_s: float = 0.0
    drop: bool = False
    raw_body: str | None = None
    content_type: str = "application/json"
    input_tokens: int = 11
    output_tokens: int = 7
    tool_calls: tuple[tuple[str, dict[str, Any]], ...] = ()


@dataclass(frozen=True)
class Received:
    path: str
    headers: dict[str, str]
    body: dict[str, Any]
    at_s: float


class VLMServer:
    """Start with ``with VLMServer() as server``; queue steps with ``server.script(...)``."""

    def __init__(self) -> None:
        self._steps: deque[Step] = deque()
        self._lock = threading.Lock()
        self.received: list[Received] = []
        self.stop = threading.Event()
        owner = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def setup(self) -> None:
                super().setup()
                # Without this, headers and body go in two segments and delayed ACKs add 40 ms.
                self.connection.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

            def log_message(self, format: str, *args: Any) -> None:
                return

            def do_POST(self) -> None:
                owner._handle(self)

        class Server(ThreadingHTTPServer):
            request_queue_size = 256  # benchmarks open many connections at once

        self._httpd = Server(("127.0.0.1", 0), Handler)
        self._httpd.daemon_threads = True
        self._thread = threading.Thread(
            target=self._httpd.serve_forever, kwargs={"poll_interval": 0.02}, daemon=True
        )

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self._httpd.server_address[1]}"

    def script(self, *steps: Step) -> None:
        with self._lock:
            self._steps.extend(steps)

    def remaining_steps(self) -> int:
        with self._lock:
            return len(self._steps)

    def __enter__(self) -> VLMServer:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop.set()
        self._httpd.shutdown()
        self._httpd.server_close()

    def _handle(self, handler: BaseHTTPRequestHandler) -> None:
        length = int(handler.headers.get("content-length", "0"))
        body = json.loads(handler.rfile.read(length) or b"{}")
        with self._lock:
            self.received.append(
                Received(handler.path, dict(handler.headers), body, time.monotonic())
            )
            step = self._steps.popleft() if self._steps else Step(status=500, text="no step")
        if step.delay_s and self.stop.wait(step.delay_s):
            return
        if step.drop:
            handler.close_connection = True
            handler.connection.shutdown(2)
            return
        if step.raw_body is not None:
            payload = step.raw_body
        elif step.status != 200:
            payload = json.dumps(
                {
                    "error": {
                        "message": step.text or "scripted error",
                        "type": "server_error",
                        "code": step.status,
                    }
                }
            )
        else:
            payload = json.dumps(success_body(handler.path, body, step))
        data = payload.encode()
        handler.send_response(step.status)
        handler.send_header("content-type", step.content_type)
        handler.send_header("content-length", str(len(data)))
        for name, value in step.headers.items():
            handler.send_header(name, value)
        handler.end_headers()
        if not step.trickle_s:
            handler.wfile.write(data)
            return
        for i in range(len(data)):
            if self.stop.wait(step.trickle_s):
                return
            try:
                handler.wfile.write(data[i : i + 1])
                handler.wfile.flush()
            except OSError:
                return


THOUGHT_SIGNATURE = base64.b64encode(b"opaque-signature").decode()
"""What the Gemini server attaches to each function call; it must come back with the call."""


def _chat_completion(
    body: dict[str, Any], message: dict[str, Any], finish_reason: str, usage: dict[str, int]
) -> dict[str, Any]:
    """An OpenAI chat-completion response with one choice."""
    return {
        "id": "chatcmpl-test",
        "object": "chat.completion",
        "created": int(time.time()),
        "model": body.get("model", "?"),
        "choices": [{"index": 0, "message": message, "finish_reason": finish_reason}],
        "usage": usage,
    }


def success_body(path: str, body: dict[str, Any], step: Step) -> dict[str, Any]:
    if step.tool_calls:
        return tool_call_body(path, body, step)
    if path.endswith("/chat/completions"):
        return _chat_completion(
            body,
            {"role": "assistant", "content": step.text},
            "stop",
            {
                "prompt_tokens": step.input_tokens,
                "completion_tokens": step.output_tokens,
                "total_tokens": step.input_tokens + step.output_tokens,
            },
        )
    if ":generateContent" in path:
        return {
            "candidates": [
                {
                    "content": {"role": "model", "parts": [{"text": step.text}]},
                    "finishReason": "STOP",
                    "index": 0,
                }
            ],
            "usageMetadata": {
                "promptTokenCount": step.input_tokens,
                "candidatesTokenCount": step.output_tokens,
                "totalTokenCount": step.input_tokens + step.output_tokens,
            },
            "modelVersion": path.rsplit("/", 1)[-1].split(":")[0],
        }
    if path.endswith("/messages"):
        content: list[dict[str, Any]]
        choice = body.get("tool_choice") or {}
        tool = choice.get("name") or (
            body["tools"][0]["name"] if choice.get("type") == "any" else None
        )
        try:
            parsed = json.loads(step.text)
        except (ValueError, RecursionError):  # not JSON, an over-long integer, too deep
            parsed = None
        if tool and isinstance(parsed, dict):
            content = [{"type": "tool_use", "id": "toolu_test", "name": tool, "input": parsed}]
            stop_reason = "tool_use"
        else:
            content = [{"type": "text", "text": step.text}]
            stop_reason = "end_turn"
        return {
            "id": "msg_test",
            "type": "message",
            "role": "assistant",
            "model": body.get("model", "?"),
            "content": content,
            "stop_reason": stop_reason,
            "stop_sequence": None,
            "usage": {"input_tokens": step.input_tokens, "output_tokens": step.output_tokens},
        }
    raise AssertionError(f"unexpected path {path}")


def tool_call_body(path: str, body: dict[str, Any], step: Step) -> dict[str, Any]:
    """The model calls ``step.tool_calls``, in the wire format of ``path``."""
    usage = (step.input_tokens, step.output_tokens)
    if path.endswith("/chat/completions"):
        calls = [
            {
                "id": f"call_{i}",
                "type": "function",
                "function": {"name": name, "arguments": json.dumps(arguments)},
            }
            for i, (name, arguments) in enumerate(step.tool_calls)
        ]
        return _chat_completion(
            body,
            {"role": "assistant", "content": None, "tool_calls": calls},
            "tool_calls",
            {"prompt_tokens": usage[0], "completion_tokens": usage[1]},
        )
    if ":generateContent" in path:
        parts = [
            {
                "functionCall": {"name": name, "args": arguments},
                "thoughtSignature": THOUGHT_SIGNATURE,
            }
            for name, arguments in step.tool_calls
        ]
        return {
            "candidates": [
                {"content": {"role": "model", "parts": parts}, "finishReason": "STOP", "index": 0}
            ],
            "usageMetadata": {"promptTokenCount": usage[0], "candidatesTokenCount": usage[1]},
            "modelVersion": path.rsplit("/", 1)[-1].split(":")[0],
        }
    if path.endswith("/messages"):
        blocks = [
            {"type": "tool_use", "id": f"toolu_{i}", "name": name, "input": arguments}
            for i, (name, arguments) in enumerate(step.tool_calls)
        ]
        return {
            "id": "msg_test",
            "type": "message",
            "role": "assistant",
            "model": body.get("model", "?"),
            "content": blocks,
            "stop_reason": "tool_use",
            "stop_sequence": None,
            "usage": {"input_tokens": usage[0], "output_tokens": usage[1]},
        }
    raise AssertionError(f"unexpected path {path}")


def images_sent(received: Received) -> list[tuple[str, bytes]]:
    """(MIME type, file bytes) of every image in a request, in order, for any of the formats."""
    found: list[tuple[str, bytes]] = []
    body = received.body
    for message in body.get("messages", []) + body.get("contents", []):
        content = message.get("content", message.get("parts", []))
        if isinstance(content, str):
            continue
        for part in content:
            if part.get("type") == "image_url":
                header, _, data = part["image_url"]["url"].partition(",")
                found.append((header.removeprefix("data:").split(";")[0], base64.b64decode(data)))
            elif part.get("type") == "image":
                source = part["source"]
                found.append((source["media_type"], base64.b64decode(source["data"])))
            elif "inlineData" in part or "inline_data" in part:
                inline = part.get("inlineData") or part["inline_data"]
                mime = inline.get("mimeType") or inline.get("mime_type")
                # google-genai sends URL-safe base64; urlsafe_b64decode reads both alphabets
                found.append((mime, base64.urlsafe_b64decode(inline["data"])))
    return found


def texts_sent(received: Received) -> list[str]:
    """Every text part of the user/assistant turns, in order, for any of the formats."""
    found: list[str] = []
    body = received.body
    for message in body.get("messages", []) + body.get("contents", []):
        content = message.get("content", message.get("parts", []))
        if isinstance(content, str):
            found.append(content)
            continue
        for part in content:
            if isinstance(part, dict) and "text" in part:
                found.append(part["text"])
    return found


def plan_reply(plan: MotionPlan) -> str:
    """The generator's JSON reply (``DMPAction``) that a model would send for ``plan``."""
    data: dict[str, object] = {"reasoning": f"shape for {plan.label}"}
    for dof, weights in zip(CARTESIAN_DOFS, plan.weights, strict=True):
        data[f"{dof}_weights"] = [round(float(w), 6) for w in weights]
    data.update(dz_m=plan.dz_m, dyaw_rad=plan.dyaw_rad, duration_s=plan.duration_s)
    return json.dumps(data)
