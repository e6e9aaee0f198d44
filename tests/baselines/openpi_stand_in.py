"""A stand-in for an openpi policy server: a real websocket server with openpi's metadata
handshake and msgpack-numpy wire, answering with scripted action chunks (not a policy)."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import numpy as np
from websockets.sync.server import Server, ServerConnection, serve

from langmp.baselines.openpi.wire import packb, unpackb

Reply = Callable[[ServerConnection, dict[str, Any]], None]
METADATA = {"policy": "stand-in", "action_horizon": 10}


def send_chunk(chunk: np.ndarray) -> Reply:
    def reply(ws: ServerConnection, _: dict[str, Any]) -> None:
        ws.send(packb({"actions": chunk, "server_timing": {"infer_ms": 1.0}}))

    return reply


class StandIn:
    """Sends the metadata, records each observation, answers with ``replies`` in turn (the last
    one repeats)."""

    def __init__(self, replies: list[Reply]) -> None:
        self.replies = replies
        self.observations: list[dict[str, Any]] = []
        self.server: Server = serve(self._handle, "127.0.0.1", 0, compression=None, max_size=None)
        self.address = f"127.0.0.1:{self.server.socket.getsockname()[1]}"
        threading.Thread(target=self.server.serve_forever, daemon=True).start()

    def _handle(self, ws: ServerConnection) -> None:
        ws.send(packb(METADATA))
        for message in ws:
            assert isinstance(message, bytes)
            self.observations.append(unpackb(message))
            index = min(len(self.observations), len(self.replies)) - 1
            self.replies[index](ws, self.observations[-1])


def still(n: int = 10) -> np.ndarray:
    return np.zeros((n, 7), dtype=np.float32)
