"""What the TrajGen sandbox costs per program, against running the same program unconfined.

    .venv/bin/python bench/trajgen_sandbox.py                # 50 programs per variant
    .venv/bin/python bench/trajgen_sandbox.py --programs 20

Each variant runs the same small program (import numpy, one ``detect_object`` call, a 100-point
trajectory computed and sent) to an API handler that answers at once, so what is timed is
start-up, the messages and teardown:
- ``exec``: the original TrajGen's bare ``exec`` in this process (the floor, no isolation);
- ``subprocess``: a bare ``python -I -c pass`` per program (the cost of any new process);
- ``subprocess+numpy``: ``python -I -c "import numpy"`` (a fresh interpreter per program);
- ``sandbox``: ``Sandbox.run`` (fork from the zygote, confine, check, run, report, reap).
The floor is ``sandbox`` under 300 ms per program (median and 95th percentile); the zygote's
own start, once per run, is reported beside it. Exit code 1 when the floor is missed.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from langmp.baselines.trajgen.api import ApiCall, DetectObject
from langmp.baselines.trajgen.sandbox import ProgramStatus, Sandbox

FLOOR_MS = 300.0
PROGRAM = """
import numpy as np
cube = detect_object("cube")[0]
x, y, z = cube["position"]
t = np.linspace(0.0, 1.0, 100)
execute_trajectory([[x, y, z + 0.1 * (1 - s), 0.0] for s in t])
task_completed()
"""


def handle(call: ApiCall) -> Any:
    if isinstance(call, DetectObject):
        return {
            "lines": ["cube: position [0.5, 0.0, 0.02]"],
            "objects": [{"position": [0.5, 0.0, 0.02]}],
        }
    return "done"


def in_process_exec() -> None:
    """The original's way: the API as plain functions in the robot's process."""
    namespace: dict[str, Any] = {
        "detect_object": lambda name: [{"position": [0.5, 0.0, 0.02]}],
        "execute_trajectory": lambda points: np.asarray(points, dtype=float).tolist(),
        "task_completed": lambda: None,
    }
    exec(PROGRAM, namespace)


def timed(run: Callable[[], object], n: int) -> list[float]:
    run()  # warm up
    out = []
    for _ in range(n):
        start = time.perf_counter()
        run()
        out.append((time.perf_counter() - start) * 1000)
    return out


def describe(name: str, ms: list[float], subprocess_ms: float, exec_ms: float) -> str:
    """One variant's median and 95th percentile, and its median over the two references'."""
    median = statistics.median(ms)
    p95 = float(np.percentile(ms, 95))
    return (
        f"{name:<18} median {median:8.2f} ms   p95 {p95:8.2f} ms   "
        f"{median / subprocess_ms:6.2f}x subprocess   {median / exec_ms:8.1f}x exec"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--programs", type=int, default=50)
    args = parser.parse_args()
    n = args.programs
    python = [sys.executable, "-I", "-B", "-c"]
    started = time.perf_counter()
    sandbox = Sandbox()
    sandbox.start()
    zygote_ms = (time.perf_counter() - started) * 1000
    try:
        result = sandbox.run(PROGRAM, handle)
        if result.status is not ProgramStatus.FINISHED or len(result.calls) != 3:
            print(f"the benchmark program did not run: {result.status}: {result.error}")
            return 1
        results = {
            "exec": timed(in_process_exec, n),
            "subprocess": timed(lambda: subprocess.run([*python, "pass"], check=True), n),
            "subprocess+numpy": timed(
                lambda: subprocess.run([*python, "import numpy"], check=True), n
            ),
            "sandbox": timed(lambda: sandbox.run(PROGRAM, handle), n),
        }
    finally:
        sandbox.close()
    subprocess_ms = statistics.median(results["subprocess"])
    exec_ms = statistics.median(results["exec"])
    print(f"{n} programs per variant; zygote start (once per run): {zygote_ms:.0f} ms")
    for name, ms in results.items():
        print(describe(name, ms, subprocess_ms, exec_ms))
    sandbox_ms = results["sandbox"]
    worst = max(statistics.median(sandbox_ms), float(np.percentile(sandbox_ms, 95)))
    verdict = "under" if worst < FLOOR_MS else "OVER"
    print(f"sandbox start-up + teardown per program: {worst:.1f} ms, {verdict} the floor")
    return 0 if worst < FLOOR_MS else 1


if __name__ == "__main__":
    sys.exit(main())
