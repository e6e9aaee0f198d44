"""One suite task run by an openpi policy server: the task's scene on the MuJoCo tabletop, the
chunks until the time limit, then the task's checker. ``langmp run --task T --policy-server
HOST:PORT`` and the harness's ``openpi`` method both run here.

The run folder holds ``openpi.json`` (server metadata, chunks, the verdict) and, with a frame
rate, ``video.mp4`` of the front camera.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from langmp.baselines.openpi.episode import OpenpiConfig, run_openpi
from langmp.tasks.task import Task

if TYPE_CHECKING:
    from langmp.sim import SimRobot


@dataclass(frozen=True)
class OpenpiTaskResult:
    """The checker's verdict on one episode; ``error`` why the policy stopped early, if it did."""

    success: bool
    check: str
    error: str | None
    chunks_received: int
    sim_s: float


def run_openpi_task(
    task: Task,
    seed: int,
    policy_server: str,
    out: Path,
    *,
    config: OpenpiConfig = OpenpiConfig(),
    video_fps: float | None = None,
    timeout_s: float = 30.0,
    on_robot: Callable[[SimRobot], None] | None = None,
) -> OpenpiTaskResult:
    """Run ``task`` on seed ``seed`` against ``policy_server`` (HOST:PORT) into ``out``;
    ``on_robot`` sees the robot before the first query (a recorder attaching its listeners)."""
    from langmp.baselines.openpi.client import PolicyClient
    from langmp.sim import SimRobot
    from langmp.video import VideoRecorder

    scene = task.scene(seed)
    out.mkdir(parents=True, exist_ok=True)
    with SimRobot(scene) as robot, PolicyClient(policy_server, timeout_s=timeout_s) as client:
        if on_robot is not None:
            on_robot(robot)
        checker = task.make_checker(scene)
        checker.attach(robot)
        recorder = VideoRecorder(robot, config.camera, video_fps) if video_fps else None
        if recorder is not None:
            with recorder:
                outcome = run_openpi(robot, task.instruction, client, config)
            recorder.save(out / "video.mp4")
        else:
            outcome = run_openpi(robot, task.instruction, client, config)
        verdict = checker.check(robot)
        metadata = _jsonable(client.metadata)
    result = OpenpiTaskResult(
        verdict.success, verdict.details, outcome.error, outcome.chunks_received, outcome.time_s
    )
    record = {
        "task": task.name,
        "instruction": task.instruction,
        "seed": seed,
        "policy_server": policy_server,
        "server_metadata": metadata,
        "layout": "openpi examples/libero",
        "time_limit_s": config.time_limit_s,
        "replan_steps": config.replan_steps,
        **result.__dict__,
    }
    (out / "openpi.json").write_text(json.dumps(record, indent=2) + "\n", "utf-8")
    return result


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    return repr(value)
