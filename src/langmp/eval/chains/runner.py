"""One chain: its five tasks run one after another in one desk scene, without reset, each task's
run folder written as ``langmp run`` writes one, the agent's history carried from task to task.
As in CALVIN's evaluation, the chain stops at its first failed task.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from langmp.config.options import MethodOptions
from langmp.methods.base import Method
from langmp.sim.headless import use_headless_rendering


@dataclass(frozen=True)
class ChainJob:
    """What a worker needs to run one chain into ``out / folder``."""

    seed: int
    method: Method
    options: MethodOptions
    out: Path
    video_fps: float | None = None
    plots: bool = False

    @property
    def key(self) -> tuple[str, int]:
        return (self.method.name, self.seed)

    @property
    def folder(self) -> str:
        return f"runs/{self.method.name}/chain-{self.seed}"


@dataclass(frozen=True)
class TaskResult:
    """One task of a chain, as the simulator's oracle judged it."""

    name: str
    instruction: str
    success: bool
    check: str
    run_folder: str
    error: str | None
    episode_s: float


@dataclass(frozen=True)
class ChainRecord:
    """One line of ``chains.jsonl``: the chain's tasks, how many succeeded in a row, and each
    task that ran (a chain stops at its first failure)."""

    method: str
    seed: int
    start: str
    tasks: tuple[str, ...]
    completed: int
    results: tuple[TaskResult, ...]
    chain_s: float
    sim_s: float
    error: str | None = None

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ChainRecord:
        values = {k: data[k] for k in cls.__dataclass_fields__ if k in data}
        values["tasks"] = tuple(values["tasks"])
        values["results"] = tuple(TaskResult(**r) for r in values["results"])
        return cls(**values)


def run_chain(job: ChainJob) -> ChainRecord:
    """Run the chain of ``job.seed`` with ``job.method`` and return its record."""
    from langmp.eval.chains.sequences import draw_chain
    from langmp.eval.chains.start import put_in_state
    from langmp.run.policies import build_policies
    from langmp.run.wiring import run_agent
    from langmp.sim import SimRobot
    from langmp.tasks.desk_scene import desk_scene
    from langmp.video import VideoRecorder

    use_headless_rendering()
    started = time.monotonic()
    chain = draw_chain(job.seed)
    scene = desk_scene(job.seed)
    options = job.options.for_episode(job.folder)
    spec = job.method.spec(options)
    loop = job.method.loop(spec, options)
    results: list[TaskResult] = []
    sim_s = 0.0
    with SimRobot(scene) as robot:
        put_in_state(robot, chain.start)
        policies = build_policies(spec, description=robot.description)
        history = None
        try:
            for k, task in enumerate(chain.tasks, start=1):
                folder = f"{job.folder}/{k}-{task.name}"
                begun = time.monotonic()
                recorder = VideoRecorder(robot, "front", job.video_fps) if job.video_fps else None
                outcome = run_agent(
                    robot,
                    task.instruction,
                    policies,
                    out=job.out / folder,
                    overwrite=True,
                    checker=task.make_checker(),
                    recorder=recorder,
                    scene=scene,
                    seed=job.seed,
                    plots=job.plots,
                    history=history,
                    loop=loop,
                )
                history = outcome.history
                success = outcome.summary.success is True
                results.append(
                    TaskResult(
                        task.name,
                        task.instruction,
                        success,
                        outcome.summary.check,
                        folder,
                        outcome.summary.error,
                        time.monotonic() - begun,
                    )
                )
                if not success:
                    break
            sim_s = robot.ground_truth_time_s()
        finally:
            policies.close()
    completed = next((i for i, r in enumerate(results) if not r.success), len(results))
    return ChainRecord(
        job.method.name,
        job.seed,
        chain.start.describe(),
        chain.names,
        completed,
        tuple(results),
        time.monotonic() - started,
        sim_s,
    )
