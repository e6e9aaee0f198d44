"""Run a generated program in a separate, confined process; only validated API calls return.

The original TrajGen ``exec``s the model's code in the robot's own process. Here each program
gets a fresh interpreter (``python -I -B``: no ``PYTHON*`` variables, no user site, no
bytecode written) with an empty environment, stdin and stdout on ``/dev/null``, no inherited
descriptor but its socket, and an empty temporary working folder. The process confines itself
before the program runs (``_child.confine``: no new descriptors, no processes, no file writes,
CPU time and address space capped, an unprivileged user) and allows only ``math`` and
``numpy``. Its restricted builtins and syntax checks give clear errors; the process boundary
and the kernel limits are what hold if they are got round.

The parent sees only messages: each is size-capped, parsed by ``api.parse_call`` and handed to
the caller's ``handle``; whatever that returns (or the ``InvalidInputError`` it raises) goes
back. The program's own time is capped on the parent's clock too (``wall_s``): the time the
parent spends in ``handle``, moving the robot, is not the program's.
"""

from __future__ import annotations

import contextlib
import json
import os
import selectors
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any, Final

from langmp.baselines.trajgen.api import ApiCall, parse_call
from langmp.errors import InvalidInputError, LangmpError, SandboxError

CHILD_SCRIPT: Final = Path(__file__).with_name("_child.py")
MAX_MESSAGE_BYTES: Final = 4 * 2**20
"""Largest message the parent reads: 5000 waypoints as JSON need about 0.4 MB."""
CHILD_ENVIRONMENT: Final = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "LC_ALL": "C"}
"""Everything the sandbox's environment holds: one BLAS thread, so no threads to start later."""

Handler = Callable[[ApiCall], Any]


@dataclass(frozen=True)
class SandboxLimits:
    """What one program may use: CPU seconds (the kernel kills it after), its own wall time
    (the parent kills it after; time spent in API calls does not count), address space beyond
    what the interpreter and numpy map at start (MB), and API calls."""

    cpu_s: int = 10
    wall_s: float = 20.0
    memory_mb: int = 512
    max_calls: int = 200
    start_timeout_s: float = 10.0

    def __post_init__(self) -> None:
        for name in ("cpu_s", "wall_s", "memory_mb", "max_calls", "start_timeout_s"):
            value = getattr(self, name)
            if not value > 0:
                raise InvalidInputError(f"SandboxLimits.{name} must be > 0, got {value}")


class ProgramStatus(StrEnum):
    """How a program ended."""

    FINISHED = "finished"
    """It ran to its end (or to task_completed / task_failed)."""
    ERROR = "error"
    """It raised; ``error`` holds its traceback."""
    REJECTED = "rejected"
    """It did not compile or used something not allowed; it never ran."""
    KILLED = "killed"
    """It went past a limit (CPU, wall time, API calls) or broke the protocol and was stopped."""


@dataclass(frozen=True)
class ProgramResult:
    """One program's run: its status, what it printed, its error (traceback or limit), the
    validated API calls it made in order, and the sandbox's start-up and total time."""

    status: ProgramStatus
    output: str
    error: str | None
    calls: tuple[ApiCall, ...]
    startup_s: float
    total_s: float

    @property
    def called_api(self) -> bool:
        return bool(self.calls)


_CLOSED: Final = "the sandbox closed its socket without ending the program"


class _KilledError(Exception):
    """The child went past a limit; the message says which."""


class Sandbox:
    """A zygote process with numpy loaded that forks one confined child per program.

    Forking from a loaded interpreter is what keeps start-up and teardown in milliseconds (a
    fresh interpreter spends hundreds importing numpy). The zygote runs no generated code; it
    is started here, once, with the empty environment and working folder, and closed with
    ``close`` (or ``with``). A zygote that died is started again on the next ``run``.
    """

    def __init__(self, limits: SandboxLimits | None = None) -> None:
        self.limits = limits or SandboxLimits()
        self._folder = tempfile.TemporaryDirectory(prefix="langmp-sandbox-")
        self._process: subprocess.Popen[bytes] | None = None
        self._control: socket.socket | None = None

    def __enter__(self) -> Sandbox:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:
        """Start the zygote (if it is not running) and wait until numpy is loaded."""
        if self._process is not None and self._process.poll() is None:
            return
        self._shutdown()
        control, theirs = socket.socketpair()
        try:
            self._process = subprocess.Popen(
                [sys.executable, "-I", "-B", str(CHILD_SCRIPT), str(theirs.fileno())],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                pass_fds=(theirs.fileno(),),
                close_fds=True,
                env=CHILD_ENVIRONMENT,
                cwd=self._folder.name,
                start_new_session=True,
            )
        except OSError as error:
            control.close()
            raise SandboxError(f"could not start the sandbox ({sys.executable}): {error}") from None
        finally:
            theirs.close()
        self._control = control
        control.settimeout(self.limits.start_timeout_s)
        try:
            ready = control.recv(1)
        except OSError:
            ready = b""
        if ready != b"R":
            self._shutdown()
            raise SandboxError(
                f"the sandbox did not start within {self.limits.start_timeout_s:g} s "
                f"({sys.executable} {CHILD_SCRIPT})"
            )

    def run(self, code: str, handle: Handler, limits: SandboxLimits | None = None) -> ProgramResult:
        """Run ``code`` in a fresh child, calling ``handle`` for each valid API call.

        ``handle`` returns the call's JSON-able value for the program, or raises a
        ``LangmpError`` (the program sees an exception with its message). A program that
        breaks a limit is killed and reported, never raised; ``SandboxError`` is for a
        sandbox that cannot start at all.
        """
        limits = limits or self.limits
        started = time.monotonic()
        self.start()
        control = self._control
        assert control is not None
        ours, theirs = socket.socketpair()
        calls: list[ApiCall] = []
        pidfd: int | None = None
        try:
            control.settimeout(limits.start_timeout_s)
            socket.send_fds(control, [b"P"], [theirs.fileno()])
            theirs.close()
            # a pidfd names this child even after its pid is reaped and reused
            pidfd = os.pidfd_open(_read_int(control))
            _send(ours, {"code": code, "cpu_s": limits.cpu_s, "memory_mb": limits.memory_mb})
            startup_s = time.monotonic() - started
            try:
                end = _serve(ours, handle, limits, calls)
                status = ProgramStatus(end["status"])
                output, error = str(end.get("output", "")), end.get("error")
            except _KilledError as killed:
                status, output, error = ProgramStatus.KILLED, "", str(killed)
            ours.close()
            exit_code = self._reap(pidfd, kill=status is ProgramStatus.KILLED)
        except OSError as broken:
            self._shutdown()
            raise SandboxError(f"the sandbox broke down: {broken}") from None
        except BaseException:  # a bug in ``handle``, or an interrupt: the zygote's count is off
            self._shutdown()
            raise
        finally:
            ours.close()
            theirs.close()
            if pidfd is not None:
                os.close(pidfd)
        if error == _CLOSED:
            error = (
                f"the program used more than its {limits.cpu_s} s of CPU time"
                if exit_code in (-signal.SIGXCPU, -signal.SIGKILL)
                else f"{_CLOSED} (exit code {exit_code})"
            )
        return ProgramResult(
            status, output, error, tuple(calls), startup_s, time.monotonic() - started
        )

    def _reap(self, pidfd: int, *, kill: bool) -> int:
        """The child's exit code; it is killed first when ``kill``, or when it has not exited
        within a moment of ending its program."""
        control = self._control
        assert control is not None
        if not kill:
            control.settimeout(0.5)
            try:
                return _read_int(control)
            except TimeoutError:
                pass
        with contextlib.suppress(ProcessLookupError):
            signal.pidfd_send_signal(pidfd, signal.SIGKILL)
        control.settimeout(self.limits.start_timeout_s)
        return _read_int(control)

    def close(self) -> None:
        self._shutdown()
        self._folder.cleanup()

    def _shutdown(self) -> None:
        if self._control is not None:
            self._control.close()
            self._control = None
        if self._process is not None:
            try:
                self._process.wait(timeout=1.0)
            except subprocess.TimeoutExpired:
                os.killpg(self._process.pid, signal.SIGKILL)
                self._process.wait()
            self._process = None


def _read_int(control: socket.socket) -> int:
    data = b""
    while len(data) < 4:
        chunk = control.recv(4 - len(data))
        if not chunk:
            raise ConnectionResetError("the sandbox's zygote exited")
        data += chunk
    return int(struct.unpack(">i", data)[0])


def _serve(
    sock: socket.socket,
    handle: Handler,
    limits: SandboxLimits,
    calls: list[ApiCall],
) -> dict[str, Any]:
    """Answer the child's calls until its end message; the program's wall time is budgeted."""
    budget_s = limits.wall_s
    while True:
        before = time.monotonic()
        message = _receive(sock, budget_s, limits)
        budget_s -= time.monotonic() - before
        if not isinstance(message, dict) or message.get("kind") not in ("call", "end"):
            raise _KilledError(
                f"the sandbox sent a message that is not a call: {str(message)[:200]}"
            )
        if message["kind"] == "end":
            if message.get("status") not in {s.value for s in ProgramStatus}:
                raise _KilledError(
                    f"the sandbox ended with an unknown status {message.get('status')!r}"
                )
            return message
        if len(calls) >= limits.max_calls:
            raise _KilledError(f"the program made more than {limits.max_calls} API calls")
        try:
            call = parse_call(message)
        except InvalidInputError as error:
            _send(sock, {"error": str(error)})
            continue
        calls.append(call)
        try:
            _send(sock, {"value": handle(call)})
        except LangmpError as error:
            _send(sock, {"error": str(error)})


def _receive(sock: socket.socket, budget_s: float, limits: SandboxLimits) -> Any:
    header = _receive_exactly(sock, 4, budget_s, limits)
    (size,) = struct.unpack(">I", header)
    if size > MAX_MESSAGE_BYTES:
        raise _KilledError(
            f"the program sent a message of {size} bytes (at most {MAX_MESSAGE_BYTES})"
        )
    data = _receive_exactly(sock, size, budget_s, limits)
    try:
        return json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise _KilledError(f"the sandbox sent a message that is not JSON: {error}") from None


def _receive_exactly(
    sock: socket.socket,
    size: int,
    budget_s: float,
    limits: SandboxLimits,
) -> bytes:
    deadline = time.monotonic() + budget_s
    data = bytearray()
    with selectors.DefaultSelector() as selector:
        selector.register(sock, selectors.EVENT_READ)
        while len(data) < size:
            left_s = deadline - time.monotonic()
            if left_s <= 0 or not selector.select(left_s):
                raise _KilledError(
                    f"the program ran longer than its {limits.wall_s:g} s of wall time"
                )
            chunk = sock.recv(min(size - len(data), 2**16))
            if not chunk:
                raise _KilledError(_CLOSED)
            data += chunk
    return bytes(data)


def _send(sock: socket.socket, message: dict[str, Any]) -> None:
    data = json.dumps(message, allow_nan=False).encode("utf-8")
    try:
        sock.sendall(struct.pack(">I", len(data)) + data)
    except OSError as error:
        raise _KilledError(f"the sandbox stopped listening: {error}") from None
