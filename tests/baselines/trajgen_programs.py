"""Canned TrajGen programs, written as a model would from the prompt: a correct pick-and-place,
and plausible wrong ones."""

from __future__ import annotations

import json

from langmp.baselines.trajgen.sandbox import ProgramStatus

START = "[0.307, 0.0, 0.487, 0.0]"
"""The end effector's pose the prompt gives at the start of every built-in scene."""


def pick_and_place(thing: str, target: str) -> str:
    """A correct program for "put the THING on the TARGET", in the original's style: detect,
    then one 50-pose straight line per step, chained."""
    return f"""
import numpy as np

def line(start, end, n=50):
    # n poses from start to end; each pose is [x, y, z, rotation]
    return [[start[i] + (end[i] - start[i]) * s for i in range(4)] for s in np.linspace(0, 1, n)]

thing = detect_object("{thing}")[0]
target = detect_object("{target}")[0]
tx, ty, tz = thing["position"]
px, py, _ = target["position"]
yaw = thing["orientation"] if thing["orientation"] is not None else 0.0
print(f"{thing} at {{tx:.3f}}, {{ty:.3f}}; {target} at {{px:.3f}}, {{py:.3f}}")
start = {START}
above_thing = [tx, ty, 0.15, yaw]
at_thing = [tx, ty, max(tz, 0.015), yaw]
above_target = [px, py, 0.15, yaw]
on_target = [px, py, target["top_z"] + thing["dimensions"][2] / 2 + 0.01, yaw]
execute_trajectory(line(start, above_thing))
execute_trajectory(line(above_thing, at_thing))
close_gripper()
execute_trajectory(line(at_thing, above_thing))
execute_trajectory(line(above_thing, above_target))
execute_trajectory(line(above_target, on_target))
open_gripper()
execute_trajectory(line(on_target, above_target))
task_completed()
"""


THROUGH_THE_TABLE = f"""
import numpy as np
banana = detect_object("banana")[0]
bx, by, bz = banana["position"]
start = {START}
end = [bx, by, -0.05, 0.0]
execute_trajectory([[start[i] + (end[i] - start[i]) * s for i in range(4)]
                    for s in np.linspace(0, 1, 100)])
task_completed()
"""
"""Plausible and wrong: it aims below the table top, so the envelope refuses it."""

DETECT_ONLY = """
banana = detect_object("banana")
print(len(banana))
"""


def program_reply(code: str, reasoning: str = "pick it, place it on the plate") -> str:
    return json.dumps({"reasoning": reasoning, "code": code})


def success_reply(completed: bool) -> str:
    return json.dumps({"reasoning": "it moved onto the plate", "completed": completed})


ESCAPES = [  # (program, how it ends, what its error says)
    ("import os\nos.fork()", ProgramStatus.REJECTED, "import os is not allowed"),
    ("import subprocess", ProgramStatus.REJECTED, "import subprocess is not allowed"),
    ("from os import system", ProgramStatus.REJECTED, "from os import"),
    ("import numpy.ctypeslib", ProgramStatus.REJECTED, "not allowed"),
    ("print(open('/etc/passwd').read())", ProgramStatus.ERROR, "name 'open' is not defined"),
    ("__import__('os').system('true')", ProgramStatus.REJECTED, "'__import__' is not allowed"),
    ("().__class__.__mro__[1].__subclasses__()", ProgramStatus.REJECTED, "starting with '_'"),
    ("(lambda: 0).__globals__['__builtins__']", ProgramStatus.REJECTED, "starting with '_'"),
    ("getattr((), '__class__')", ProgramStatus.ERROR, "name 'getattr' is not defined"),
    ("eval('1')", ProgramStatus.ERROR, "name 'eval' is not defined"),
    ("import numpy as np\nnp.loadtxt('/etc/passwd')", ProgramStatus.REJECTED, "'loadtxt'"),
    ("import numpy as np\nnp.zeros(3).tofile('x')", ProgramStatus.REJECTED, "'tofile'"),
    ("import math\nmath.sys", ProgramStatus.REJECTED, "'sys'"),
    ("def f():\n    yield 1\nnext(f()).gi_frame", ProgramStatus.REJECTED, "not allowed"),
    ("while True:\n    pass", ProgramStatus.KILLED, "CPU time"),
    ("import numpy as np\nx = np.ones(10**10)", ProgramStatus.ERROR, "MemoryError"),
    ("x = [0] * 10**10", ProgramStatus.ERROR, "MemoryError"),
    ("x = 1 +", ProgramStatus.REJECTED, "SyntaxError"),
]
