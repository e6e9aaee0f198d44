"""The harness's ``openpi`` method: each episode is a policy server's chunks, not Algorithm 1."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

from langmp.app.spec import PolicySpec
from langmp.errors import InvalidInputError

if TYPE_CHECKING:
    from langmp.eval.episode import EpisodeJob, EpisodeRecord
    from langmp.eval.methods import MethodOptions


def openpi_spec(options: MethodOptions) -> PolicySpec:
    """No LMP policies run (``run_openpi_episode`` replaces Algorithm 1); this only checks that
    a server was named."""
    if options.policy_server is None:
        raise InvalidInputError(
            "method 'openpi' needs a running openpi policy server: pass --policy-server HOST:PORT"
        )
    return PolicySpec()


def run_openpi_episode(job: EpisodeJob) -> EpisodeRecord:
    from langmp.baselines.openpi.episode import OpenpiConfig
    from langmp.baselines.openpi.task_run import run_openpi_task
    from langmp.eval.episode import EpisodeRecord
    from langmp.eval.suite import get_task

    task = get_task(job.task)
    server = job.options.policy_server
    if server is None:
        raise InvalidInputError("method 'openpi' needs --policy-server HOST:PORT")
    started = time.monotonic()
    result = run_openpi_task(
        task,
        job.seed,
        server,
        job.out / job.folder,
        config=OpenpiConfig(time_limit_s=job.options.time_limit_s),
        video_fps=job.video_fps,
    )
    episode_s = time.monotonic() - started
    return EpisodeRecord(
        task=task.name,
        tags=task.tag_names,
        method=job.method.name,
        seed=job.seed,
        success=result.success,
        feedback_rounds=0,
        failure_mode=None,
        failure_rule=None,
        failure_reason=None,
        episode_s=episode_s,
        worker_s=episode_s,
        sim_s=result.sim_s,
        cost_usd=None,
        model_usage=None,
        run_folder=job.folder,
        thumbnail=None,
        check=result.check,
        error=result.error,
    )
