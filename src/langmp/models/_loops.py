"""Event-loop plumbing so one async implementation serves sync and async callers.

Sync calls run on one private background loop (a daemon thread), which lets ``asyncio.wait_for``
bound them hard and lets Ctrl-C cancel them. Async SDK clients are bound to the loop they were
created on, so providers keep one client per loop in a ``PerLoop`` cache.
"""

from __future__ import annotations

import asyncio
import threading
import weakref
from collections.abc import Awaitable, Callable, Coroutine
from concurrent.futures import Future
from typing import Any, Generic, TypeVar

R = TypeVar("R")
C = TypeVar("C")

_lock = threading.Lock()
_loop: asyncio.AbstractEventLoop | None = None
_thread: threading.Thread | None = None


def background_loop() -> asyncio.AbstractEventLoop:
    """The shared loop sync calls run on, started on first use."""
    global _loop, _thread
    with _lock:
        if _loop is None or _loop.is_closed():
            loop = asyncio.new_event_loop()
            thread = threading.Thread(
                target=loop.run_forever, name="langmp-models-loop", daemon=True
            )
            thread.start()
            _loop, _thread = loop, thread
        return _loop


def run_sync(coro: Coroutine[Any, Any, R]) -> R:
    """Run ``coro`` to completion from sync code; an interrupt cancels it."""
    loop = background_loop()
    if _thread is threading.current_thread():
        coro.close()
        raise RuntimeError("a sync model call was made from inside the model loop; use acomplete")
    future: Future[R] = asyncio.run_coroutine_threadsafe(coro, loop)
    try:
        return future.result()
    except BaseException:
        future.cancel()
        raise


class PerLoop(Generic[C]):
    """One client per running event loop, made on demand by ``factory``."""

    def __init__(self, factory: Callable[[], C]) -> None:
        self._factory = factory
        self._clients: weakref.WeakKeyDictionary[asyncio.AbstractEventLoop, C] = (
            weakref.WeakKeyDictionary()
        )
        self._lock = threading.Lock()

    def get(self) -> C:
        loop = asyncio.get_running_loop()
        with self._lock:
            client = self._clients.get(loop)
            if client is None:
                client = self._factory()
                self._clients[loop] = client
            return client

    def clear(self) -> list[tuple[asyncio.AbstractEventLoop, C]]:
        """Forget every client; return them with their loops so the caller may close them."""
        with self._lock:
            items = list(self._clients.items())
            self._clients.clear()
            return items

    def close_all(self, closer: Callable[[C], Awaitable[None]], wait_s: float = 2.0) -> None:
        """Close every client on its own loop. Waits (up to ``wait_s``) only for the background
        loop; clients of other loops are closed if that loop still runs, else left to the GC."""
        try:
            current: asyncio.AbstractEventLoop | None = asyncio.get_running_loop()
        except RuntimeError:
            current = None
        for loop, client in self.clear():
            if loop.is_closed() or not loop.is_running() or loop is current:
                continue  # a client of the caller's own loop is closed by ``aclose_current``

            async def close_one(client: C = client) -> None:
                await closer(client)

            future = asyncio.run_coroutine_threadsafe(close_one(), loop)
            if loop is _loop and threading.current_thread() is not _thread:
                try:
                    future.result(timeout=wait_s)
                except Exception:  # closing is best effort; the call results are already in
                    future.cancel()

    async def aclose_current(self, closer: Callable[[C], Awaitable[None]]) -> None:
        """Close (and forget) the client of the running loop, if one was made."""
        loop = asyncio.get_running_loop()
        with self._lock:
            client = self._clients.pop(loop, None)
        if client is not None:
            await closer(client)
