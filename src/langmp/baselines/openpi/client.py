"""A client of openpi's websocket policy server (``openpi/serving/websocket_policy_server.py``).

The protocol, as openpi's ``websocket_client_policy.py`` speaks it: connect, receive the
server's metadata as the first binary frame, then one binary frame of observation out and one of
actions back per call; a text frame is the server's traceback. Unlike openpi's client, which
retries forever, this one fails with ``PolicyServerError`` after ``timeout_s``, so an episode
ends with an error instead of hanging.
"""

from __future__ import annotations

from collections.abc import Mapping
from contextlib import ExitStack
from types import TracebackType
from typing import Any

from langmp.baselines.openpi.wire import packb, unpackb
from langmp.errors import InvalidInputError, MissingExtraError, PolicyServerError

try:
    from websockets.exceptions import ConnectionClosed, InvalidHandshake, InvalidURI
    from websockets.sync.client import ClientConnection, connect
except ImportError as exc:  # pragma: no cover - the dev install has it
    raise MissingExtraError(
        "the openpi method needs websockets >= 13 (its sync client): pip install 'langmp[openpi]'"
    ) from exc


def server_uri(host_port: str) -> str:
    """``ws://HOST:PORT`` from ``--policy-server HOST:PORT`` (a ``ws://`` or ``wss://`` URI
    passes through)."""
    text = host_port.strip()
    if text.startswith(("ws://", "wss://")):
        return text
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise InvalidInputError(
            f"--policy-server must be HOST:PORT (openpi serves on port 8000), got {host_port!r}"
        )
    return f"ws://{host}:{port}"


class PolicyClient:
    """One connection to a policy server; ``metadata`` is what the server sent on connect."""

    def __init__(self, host_port: str, *, timeout_s: float = 30.0) -> None:
        if not timeout_s > 0:
            raise InvalidInputError(f"timeout_s must be > 0, got {timeout_s}")
        self.uri = server_uri(host_port)
        self._timeout_s = timeout_s
        self._stack = ExitStack()
        try:
            self._ws: ClientConnection = self._stack.enter_context(
                connect(self.uri, compression=None, max_size=None, open_timeout=timeout_s)
            )
        except (OSError, TimeoutError, InvalidHandshake, InvalidURI) as error:
            raise PolicyServerError(
                f"no policy server at {self.uri}: {error}; start one (openpi: "
                "scripts/serve_policy.py) or pass another --policy-server HOST:PORT"
            ) from None
        metadata = self._receive("the metadata handshake")
        if not isinstance(metadata, dict):
            self.close()
            raise PolicyServerError(
                f"{self.uri} sent {type(metadata).__name__} as its metadata, not a map: is it an "
                "openpi policy server?"
            )
        self.metadata: dict[Any, Any] = metadata

    def _receive(self, what: str) -> Any:
        try:
            frame = self._ws.recv(timeout=self._timeout_s)
        except TimeoutError:
            raise PolicyServerError(
                f"{self.uri} sent nothing within {self._timeout_s} s during {what}"
            ) from None
        except ConnectionClosed as error:
            raise PolicyServerError(
                f"{self.uri} closed the connection during {what}: {error}"
            ) from None
        if isinstance(frame, str):
            raise PolicyServerError(f"the policy server failed during {what}:\n{frame}")
        try:
            return unpackb(frame)
        except ValueError as error:
            raise PolicyServerError(
                f"{self.uri} sent a frame that is not msgpack: {error}"
            ) from None

    def infer(self, observation: Mapping[str, Any]) -> dict[Any, Any]:
        """The server's reply to one observation (openpi: ``{"actions": (H, D) array, ...}``)."""
        try:
            self._ws.send(packb(dict(observation)))
        except ConnectionClosed as error:
            raise PolicyServerError(f"{self.uri} closed the connection: {error}") from None
        reply = self._receive("inference")
        if not isinstance(reply, dict):
            raise PolicyServerError(f"{self.uri} answered {type(reply).__name__}, not a map")
        return reply

    def close(self) -> None:
        self._stack.close()

    def __enter__(self) -> PolicyClient:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
