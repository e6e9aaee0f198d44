"""The sandbox processes: a zygote with numpy loaded, and one forked child per program.

``sandbox.Sandbox`` starts this file as ``python -I -B _child.py FD``; it imports nothing from
langmp. The zygote imports numpy once, then for each program socket the parent passes over
control socket ``FD`` forks a child, reports its pid, reaps it and reports its exit code. The
child reads the program and its limits, confines itself (``confine``: no new file descriptors,
so no files, sockets or pipes; no processes; no file writes; CPU time and address space capped;
an unprivileged user when started as root), checks the program's syntax tree, and runs it with
a short list of builtins. The API functions only send JSON messages over the program socket
and wait for the answer; whatever the program does, only those messages leave the child.

Messages are a 4-byte big-endian length, then UTF-8 JSON; the control socket carries
4-byte signed integers (pid, then exit code).
"""

from __future__ import annotations

import ast
import builtins
import json
import linecache
import math  # noqa: F401  (loaded before confine: afterwards no file can be opened)
import os
import resource
import socket
import struct
import sys
import traceback
from collections.abc import Callable
from typing import Any

import numpy
import numpy.fft
import numpy.linalg
import numpy.polynomial
import numpy.random

ALLOWED_MODULES = frozenset({"math", "numpy"})
NOBODY_ID = 65534
PROGRAM_NAME = "<program>"
MAX_PRINTED_CHARS = 20_000

BLOCKED_ATTRIBUTES = frozenset(
    {
        # numpy's own file, process and foreign-function doors
        "ctypes",
        "ctypeslib",
        "distutils",
        "dump",
        "dumps",
        "f2py",
        "fromfile",
        "fromregex",
        "genfromtxt",
        "lib",
        "load",
        "loadtxt",
        "memmap",
        "os",
        "save",
        "savetxt",
        "savez",
        "savez_compressed",
        "sys",
        "testing",
        "tofile",
        # frame and generator internals that lead back to real builtins
        "f_back",
        "f_builtins",
        "f_globals",
        "f_locals",
        "gi_code",
        "gi_frame",
        "cr_frame",
        "ag_frame",
        "tb_frame",
        "tb_next",
        "mro",
        "format_map",
    }
)

SAFE_BUILTIN_NAMES = (
    "abs",
    "all",
    "any",
    "bool",
    "dict",
    "divmod",
    "enumerate",
    "filter",
    "float",
    "int",
    "isinstance",
    "len",
    "list",
    "map",
    "max",
    "min",
    "pow",
    "range",
    "reversed",
    "round",
    "set",
    "slice",
    "sorted",
    "str",
    "sum",
    "tuple",
    "zip",
    "ArithmeticError",
    "AssertionError",
    "Exception",
    "IndexError",
    "KeyError",
    "RuntimeError",
    "TypeError",
    "ValueError",
    "ZeroDivisionError",
    "True",
    "False",
    "None",
)


class ProgramRejectedError(Exception):
    """The program uses something the sandbox does not allow (found before it runs)."""


class ApiError(Exception):
    """The parent refused an API call (invalid arguments, or the robot refused the motion)."""


class _Stop(BaseException):
    """task_completed or task_failed was called: the program ends there."""


def send(sock: socket.socket, message: dict[str, Any]) -> None:
    data = json.dumps(message, allow_nan=False).encode("utf-8")
    sock.sendall(struct.pack(">I", len(data)) + data)


def _receive_exactly(sock: socket.socket, size: int) -> bytes:
    chunks = bytearray()
    while len(chunks) < size:
        chunk = sock.recv(size - len(chunks))
        if not chunk:
            raise EOFError("the parent closed the sandbox's socket")
        chunks += chunk
    return bytes(chunks)


def receive(sock: socket.socket) -> Any:
    (size,) = struct.unpack(">I", _receive_exactly(sock, 4))
    return json.loads(_receive_exactly(sock, size).decode("utf-8"))


def confine(cpu_s: int, memory_mb: int) -> None:
    """Limits the program cannot lift: taken after every file this process needs is open.

    RLIMIT_NOFILE at the number of open descriptors refuses every new one (files, sockets,
    pipes); RLIMIT_NPROC 0 refuses fork and threads (for a non-root user, hence the switch to
    ``nobody``); RLIMIT_FSIZE 0 refuses writes to files; RLIMIT_AS caps memory beyond what is
    mapped now; RLIMIT_CPU kills the process with SIGXCPU.
    """
    with open("/proc/self/statm", encoding="ascii") as statm:
        mapped_bytes = int(statm.read().split()[0]) * resource.getpagesize()
    fds = [fd for fd in (int(name) for name in os.listdir("/proc/self/fd")) if _is_open(fd)]
    highest = max(fds)
    for fd in range(highest):
        if fd not in fds:  # fill holes, or the next open() would get one
            os.dup2(0, fd)
    if os.getuid() == 0:
        os.setgroups([])
        os.setgid(NOBODY_ID)
        os.setuid(NOBODY_ID)
    for limit, value in (
        (resource.RLIMIT_NOFILE, highest + 1),
        (resource.RLIMIT_NPROC, 0),
        (resource.RLIMIT_FSIZE, 0),
        (resource.RLIMIT_CORE, 0),
        (resource.RLIMIT_AS, mapped_bytes + memory_mb * 2**20),
    ):
        resource.setrlimit(limit, (value, value))
    resource.setrlimit(resource.RLIMIT_CPU, (cpu_s, cpu_s + 1))


def _is_open(fd: int) -> bool:
    try:
        os.fstat(fd)
    except OSError:
        return False
    return True


def check_program(tree: ast.AST) -> None:
    """Refuse imports other than math and numpy, names and attributes starting with ``_``
    but ``_`` itself (the ``().__class__.__mro__`` family) and ``BLOCKED_ATTRIBUTES``."""
    for node in ast.walk(tree):
        line = getattr(node, "lineno", "?")
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] not in ALLOWED_MODULES or "." in alias.name:
                    raise ProgramRejectedError(
                        f"line {line}: import {alias.name} is not allowed; only math and numpy "
                        "can be imported"
                    )
        elif isinstance(node, ast.ImportFrom):
            if node.module not in ALLOWED_MODULES or node.level:
                raise ProgramRejectedError(
                    f"line {line}: from {node.module} import ... is not allowed; only math and "
                    "numpy can be imported"
                )
            for alias in node.names:
                _check_name(alias.name, line)
        elif isinstance(node, ast.Attribute):
            _check_name(node.attr, line)
        elif isinstance(node, ast.Name):
            _check_name(node.id, line)
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            _check_name(node.name, line)
        elif isinstance(node, ast.arg):
            _check_name(node.arg, line)
        elif isinstance(node, ast.Global | ast.Nonlocal):
            raise ProgramRejectedError(f"line {line}: global and nonlocal are not allowed")
        elif isinstance(node, ast.Await | ast.Yield | ast.YieldFrom):
            raise ProgramRejectedError(f"line {line}: generators and coroutines are not allowed")


def _check_name(name: str, line: object) -> None:
    if name.startswith("_") and name != "_":
        raise ProgramRejectedError(
            f"line {line}: the name {name!r} is not allowed (names starting with '_' reach "
            "Python's internals)"
        )
    if name in BLOCKED_ATTRIBUTES:
        raise ProgramRejectedError(
            f"line {line}: {name!r} is not allowed (it reaches files, processes or internals)"
        )


def _import(name: str, *args: Any, **kwargs: Any) -> Any:
    """``__import__`` for the program's frames: math, numpy, and the numpy modules already
    loaded (numpy's C code imports those by name through the calling frame's builtins)."""
    loaded = name.startswith("numpy.") and name in sys.modules
    if name not in ALLOWED_MODULES and not loaded:
        raise ImportError(f"import {name} is not allowed; only math and numpy can be imported")
    return builtins.__import__(name, *args, **kwargs)


class Printer:
    """``print`` for the program: collects text (bounded) for the parent."""

    def __init__(self) -> None:
        self.parts: list[str] = []
        self.size = 0

    def __call__(self, *values: object, sep: str = " ", end: str = "\n") -> None:
        text = sep.join(str(v) for v in values) + end
        room = MAX_PRINTED_CHARS - self.size
        if room <= 0:
            return
        if len(text) > room:
            text = text[:room] + "\n[printed output cut]\n"
        self.parts.append(text)
        self.size += len(text)

    @property
    def text(self) -> str:
        return "".join(self.parts)


def make_api(sock: socket.socket, printer: Printer) -> dict[str, Callable[..., Any]]:
    """The functions of the original TrajGen API; each one is a message to the parent."""

    def call(name: str, **args: Any) -> Any:
        send(sock, {"kind": "call", "name": name, **args})
        answer = receive(sock)
        if "error" in answer:
            raise ApiError(answer["error"])
        return answer.get("value")

    def detect_object(object_or_object_part: str) -> list[dict[str, Any]]:
        found = call("detect_object", object_or_object_part=str(object_or_object_part))
        for line in found["lines"]:
            printer(line)
        return list(found["objects"])

    def execute_trajectory(trajectory: Any) -> None:
        points = numpy.asarray(trajectory, dtype=float)
        if points.ndim != 2 or points.shape[1] != 4:
            raise ValueError(
                "execute_trajectory needs a list of [x, y, z, rotation] poses, got an array of "
                f"shape {points.shape}"
            )
        if not numpy.all(numpy.isfinite(points)):
            raise ValueError("execute_trajectory: the trajectory holds NaN or infinite values")
        printer(call("execute_trajectory", trajectory=points.tolist()))

    def open_gripper() -> None:
        printer(call("open_gripper"))

    def close_gripper() -> None:
        printer(call("close_gripper"))

    def task_completed() -> None:
        call("task_completed")
        raise _Stop

    def task_failed() -> None:
        call("task_failed")
        raise _Stop

    return {
        "detect_object": detect_object,
        "execute_trajectory": execute_trajectory,
        "open_gripper": open_gripper,
        "close_gripper": close_gripper,
        "task_completed": task_completed,
        "task_failed": task_failed,
    }


def program_traceback(error: BaseException) -> str:
    """The traceback from the program's own frames on (the sandbox's are left out)."""
    frames = traceback.extract_tb(error.__traceback__)
    own = [f for f in frames if f.filename == PROGRAM_NAME]
    lines = ["Traceback (most recent call last):\n"]
    lines += traceback.format_list(own)
    lines += traceback.format_exception_only(type(error), error)
    return "".join(lines)


def run(sock: socket.socket) -> None:
    job = receive(sock)
    code = str(job["code"])
    confine(int(job["cpu_s"]), int(job["memory_mb"]))
    printer = Printer()
    safe = {name: getattr(builtins, name) for name in SAFE_BUILTIN_NAMES}
    safe["print"] = printer
    safe["__import__"] = _import
    namespace: dict[str, Any] = {"__builtins__": safe, "__name__": "program"}
    namespace.update(make_api(sock, printer))
    try:
        tree = ast.parse(code, PROGRAM_NAME, "exec")
        check_program(tree)
        compiled = compile(tree, PROGRAM_NAME, "exec")
    except SyntaxError as error:
        send(sock, {"kind": "end", "status": "rejected", "output": "", "error": _syntax(error)})
        return
    except ProgramRejectedError as error:
        send(sock, {"kind": "end", "status": "rejected", "output": "", "error": str(error)})
        return
    linecache.cache[PROGRAM_NAME] = (len(code), None, code.splitlines(True), PROGRAM_NAME)
    try:
        exec(compiled, namespace)
    except _Stop:
        pass
    except MemoryError:
        send(
            sock,
            {
                "kind": "end",
                "status": "error",
                "output": printer.text,
                "error": f"MemoryError: the program used more than {job['memory_mb']} MB",
            },
        )
        return
    except Exception as error:
        send(
            sock,
            {
                "kind": "end",
                "status": "error",
                "output": printer.text,
                "error": program_traceback(error),
            },
        )
        return
    send(sock, {"kind": "end", "status": "finished", "output": printer.text, "error": None})


def _syntax(error: SyntaxError) -> str:
    return "".join(traceback.format_exception_only(type(error), error))


def serve(control: socket.socket) -> None:
    """The zygote's loop: one forked child per program socket, until the parent hangs up."""
    control.sendall(b"R")
    while True:
        try:
            _, fds, _, _ = socket.recv_fds(control, 1, 1)
        except OSError:
            return
        if not fds:
            return
        pid = os.fork()
        if pid == 0:
            control.close()
            _child(fds[0])
        os.close(fds[0])
        control.sendall(struct.pack(">i", pid))
        _, status = os.waitpid(pid, 0)
        control.sendall(struct.pack(">i", os.waitstatus_to_exitcode(status)))


def _child(fd: int) -> None:
    sock = socket.socket(fileno=fd)
    code = 0
    try:
        run(sock)
    except (EOFError, BrokenPipeError, ConnectionResetError):
        code = 1
    except BaseException as error:
        code = 1
        try:
            message = "".join(traceback.format_exception_only(type(error), error)).strip()
            send(sock, {"kind": "end", "status": "killed", "output": "", "error": message})
        except OSError:
            pass
    finally:
        os._exit(code)


def main() -> None:
    serve(socket.socket(fileno=int(sys.argv[1])))


if __name__ == "__main__":
    main()
