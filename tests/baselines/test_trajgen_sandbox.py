"""The TrajGen sandbox against escape attempts: each is contained with a clear error and no
call that moves the robot reaches the parent. The kernel limits are tested on their own too,
since syntax checks and restricted builtins alone can be got round."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from trajgen_programs import ESCAPES

from langmp.baselines.trajgen.api import (
    MAX_WAYPOINTS,
    ApiCall,
    DetectObject,
    gripper_trajectory,
    waypoint_trajectory,
)
from langmp.baselines.trajgen.sandbox import (
    CHILD_SCRIPT,
    ProgramStatus,
    Sandbox,
    SandboxLimits,
)
from langmp.safety import SafetyEnvelope, check_trajectory

FAST = SandboxLimits(cpu_s=1, wall_s=5.0, memory_mb=256)
MOTIONS = ("execute_trajectory", "open_gripper", "close_gripper")


class Recorder:
    """An API handler that records every call it is given and answers at once."""

    def __init__(self) -> None:
        self.calls: list[ApiCall] = []

    def __call__(self, call: ApiCall) -> Any:
        self.calls.append(call)
        if isinstance(call, DetectObject):
            return {"lines": ["cube: position [0.5, 0.0, 0.02] m"], "objects": [{"name": "cube"}]}
        return "ran to its end"

    @property
    def motions(self) -> list[str]:
        return [c.name for c in self.calls if c.name in MOTIONS]


@pytest.fixture(scope="module")
def sandbox() -> Iterator[Sandbox]:
    with Sandbox(FAST) as running:
        yield running


@pytest.mark.parametrize(("code", "status", "message"), ESCAPES)
def test_escape_attempts_are_contained(
    sandbox: Sandbox, code: str, status: ProgramStatus, message: str
) -> None:
    handler = Recorder()
    result = sandbox.run(code, handler)
    assert result.status is status, result.error
    assert message in (result.error or ""), result.error
    assert handler.calls == []


def test_a_program_that_never_calls_the_api_reports_no_calls(sandbox: Sandbox) -> None:
    handler = Recorder()
    result = sandbox.run("import numpy as np\nx = np.linspace(0, 1, 100)\nprint(x.sum())", handler)
    assert result.status is ProgramStatus.FINISHED
    assert not result.called_api and handler.calls == []
    assert result.output.strip() == "50.0"


def test_wall_time_is_the_programs_own(sandbox: Sandbox) -> None:
    """A program that burns no more CPU than allowed but runs too long is stopped on the
    parent's clock; time the parent spends in an API call does not count against it."""
    slow_handler = Recorder()

    def slow(call: ApiCall) -> Any:
        time.sleep(0.4)
        return slow_handler(call)

    limits = SandboxLimits(cpu_s=30, wall_s=0.3)
    result = sandbox.run("detect_object('cube')\ndetect_object('cube')", slow, limits)
    assert result.status is ProgramStatus.FINISHED, result.error
    started = time.monotonic()
    result = sandbox.run("while True:\n    pass", Recorder(), limits)
    assert result.status is ProgramStatus.KILLED
    assert "wall time" in (result.error or "")
    assert time.monotonic() - started < 3.0


def test_api_arguments_are_validated_in_the_parent(sandbox: Sandbox) -> None:
    handler = Recorder()
    too_many = f"execute_trajectory([[0.5, 0.0, 0.3, 0.0]] * {MAX_WAYPOINTS + 1})"
    result = sandbox.run(too_many, handler)
    assert result.status is ProgramStatus.ERROR
    assert f"at most {MAX_WAYPOINTS}" in (result.error or "")
    result = sandbox.run("execute_trajectory([[0.5, 0.0, float('nan'), 0.0]] * 3)", handler)
    assert "NaN" in (result.error or "")
    result = sandbox.run("detect_object('')", handler)
    assert "detect_object" in (result.error or "")
    assert handler.calls == []


def test_an_oversized_message_kills_the_program(sandbox: Sandbox) -> None:
    handler = Recorder()
    code = "execute_trajectory([[0.5, 0.0, 0.3, 0.0]] * 250000)"
    result = sandbox.run(code, handler, SandboxLimits(cpu_s=10))
    assert result.status is ProgramStatus.KILLED
    assert "bytes" in (result.error or "")
    assert handler.calls == []


def test_a_correct_program_calls_the_api_in_order(sandbox: Sandbox) -> None:
    handler = Recorder()
    code = (
        "import numpy as np\ncube = detect_object('cube')\n"
        "execute_trajectory([[0.5, 0.0, z, 0.0] for z in np.linspace(0.3, 0.2, 100)])\n"
        "close_gripper()\ntask_completed()\nopen_gripper()\n"
    )
    result = sandbox.run(code, handler)
    assert result.status is ProgramStatus.FINISHED, result.error
    names = [c.name for c in result.calls]
    assert names == ["detect_object", "execute_trajectory", "close_gripper", "task_completed"]
    assert "cube: position" in result.output
    assert result.startup_s < 0.3


KERNEL_PROBE = """
import importlib.util, json, os, socket, sys, threading
spec = importlib.util.spec_from_file_location("child", sys.argv[1])
child = importlib.util.module_from_spec(spec)
spec.loader.exec_module(child)
child.confine(5, 256)
out = {}
def attempt(name, action):
    try:
        action()
        out[name] = "allowed"
    except BaseException as error:
        out[name] = type(error).__name__
attempt("open", lambda: open("/etc/passwd").read())
attempt("write", lambda: os.write(os.open("x", os.O_CREAT | os.O_WRONLY), b"data"))
attempt("socket", lambda: socket.socket())
attempt("fork", lambda: os.fork() or None)
attempt("thread", lambda: threading.Thread(target=print).start())
attempt("allocate", lambda: bytearray(2 * 2**30))
out["uid"] = os.getuid()
sys.stderr.write(json.dumps(out))
"""


def test_the_kernel_limits_hold_without_the_syntax_checks() -> None:
    """With unrestricted builtins and ``os`` imported, a confined process still opens no
    file, socket or process, writes nothing, and cannot allocate beyond its limit."""
    done = subprocess.run(
        [sys.executable, "-I", "-c", KERNEL_PROBE, str(CHILD_SCRIPT)],
        capture_output=True,
        text=True,
        timeout=30,
        env={"OPENBLAS_NUM_THREADS": "1"},
        cwd="/tmp",
        check=False,
    )
    results = json.loads(done.stderr.strip().splitlines()[-1])
    assert results.pop("uid") != 0  # root drops to nobody before the limits
    assert results == {
        "open": "OSError",
        "write": "OSError",
        "socket": "OSError",
        "fork": "BlockingIOError",
        "thread": "RuntimeError",
        "allocate": "MemoryError",
    }


def test_waypoints_become_a_trajectory_at_rest_at_both_ends() -> None:
    start = np.array([0.4, 0.0, 0.3, 0.0, 0.0])
    points = np.column_stack(
        (np.full(100, 0.4), np.linspace(0.0, 0.2, 100), np.full(100, 0.3), np.zeros(100))
    )
    trajectory = waypoint_trajectory(points, start, rate_hz=100.0)
    assert trajectory.duration_s == pytest.approx(99 * 0.04)
    np.testing.assert_allclose(trajectory.positions[[0, -1], :4], points[[0, -1]], atol=1e-12)
    np.testing.assert_allclose(trajectory.velocities[[0, -1]], 0.0, atol=1e-12)
    assert check_trajectory(trajectory, SafetyEnvelope(), start).ok
    jump = waypoint_trajectory(points[[0, -1]], start, rate_hz=100.0)  # 0.2 m in 0.04 s
    report = check_trajectory(jump, SafetyEnvelope(), start)
    assert not report.ok and "speed" in report.summary()
    closing = gripper_trajectory(start, 1.0, rate_hz=100.0)
    assert closing.positions[-1, 4] == pytest.approx(1.0)
    assert check_trajectory(closing, SafetyEnvelope(), start).ok
