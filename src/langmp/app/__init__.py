"""The application: the command line and the composition of a run on any robot.

- ``run_agent(robot, instruction, policies, *, out, checker=None, recorder=None, ...)``: one
  run of Algorithm 1 on any ``langmp.robot.Robot``, writing a run folder.
- ``run_scene(instruction, scene, ...)``: the same on the built-in MuJoCo tabletop.
- ``build_policies(PolicySpec.parse(...))``: decomposer, generator, judge and detector.
- ``langmp.app.cli``: ``langmp run`` / ``scenes`` / ``dmp-demo``.

Names load lazily, so the command line can choose the GL backend before MuJoCo is imported.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "Policies": "langmp.app.compose",
    "build_policies": "langmp.app.compose",
    "RunOutcome": "langmp.app.run",
    "run_agent": "langmp.app.run",
    "run_scene": "langmp.app.run",
    "load_scene": "langmp.app.scenes",
    "DetectorSpec": "langmp.app.spec",
    "JudgeSpec": "langmp.app.spec",
    "PolicySource": "langmp.app.spec",
    "PolicySpec": "langmp.app.spec",
    "RunSpec": "langmp.app.spec",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'langmp.app' has no attribute {name!r}")
    return getattr(importlib.import_module(_EXPORTS[name]), name)
