"""Where episodes run: worker processes on this machine, or Ray tasks on a cluster.

A backend takes the jobs and calls ``on_result`` in the calling process for each record as it
arrives, so one writer appends ``results.jsonl`` whichever backend runs. ``on_crash`` receives
a job whose worker raised (a bug, not a failed task): it gets no record and runs again on the
next resume.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Final, Literal, Protocol

from langmp.errors import MissingExtraError
from langmp.eval.episode import EpisodeJob, EpisodeRecord, run_episode

BackendName = Literal["process", "ray"]
BACKENDS: Final = ("process", "ray")
RAY_CPUS_PER_EPISODE: Final = 1.0
"""An episode is one single-threaded MuJoCo simulation with software rendering."""
RAY_MEMORY_PER_EPISODE_BYTES: Final = 1_500_000_000
"""A peak of about 1 GB per episode (MuJoCo, EGL buffers, video frames), with a margin."""

OnResult = Callable[[EpisodeRecord], None]
OnCrash = Callable[[EpisodeJob, BaseException], None]


class EpisodeBackend(Protocol):
    def run(self, jobs: Sequence[EpisodeJob], on_result: OnResult, on_crash: OnCrash) -> None: ...


class ProcessBackend:
    """``workers`` processes (started fresh, "spawn": no GL or model state is inherited), each
    running ``worker`` (an importable function; the benchmark passes a profiling one)."""

    def __init__(
        self, workers: int, worker: Callable[[EpisodeJob], EpisodeRecord] = run_episode
    ) -> None:
        self.workers = workers
        self.worker = worker

    def run(self, jobs: Sequence[EpisodeJob], on_result: OnResult, on_crash: OnCrash) -> None:
        if not jobs:
            return
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=self.workers, mp_context=context) as pool:
            pending: dict[Future[EpisodeRecord], EpisodeJob] = {
                pool.submit(self.worker, job): job for job in jobs
            }
            try:
                while pending:
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for future in done:
                        job = pending.pop(future)
                        error = future.exception()
                        if error is None:
                            on_result(future.result())
                        else:
                            on_crash(job, error)
            except BaseException:
                for future in pending:
                    future.cancel()
                raise


class RayBackend:
    """One Ray task per episode, with ``RAY_CPUS_PER_EPISODE`` and ``RAY_MEMORY_PER_EPISODE_BYTES``
    declared, on the cluster at ``address`` or on a local instance of ``local_cpus`` CPUs. The
    workers must see the same evaluation folder (a shared file system on a cluster)."""

    def __init__(self, address: str | None, local_cpus: int) -> None:
        try:
            import ray
        except ImportError as error:
            raise MissingExtraError(
                f"--backend ray needs Ray ({error}); install it with pip install 'langmp[ray]'"
            ) from None
        self.ray: Any = ray
        self.address = address
        self.local_cpus = local_cpus

    def run(self, jobs: Sequence[EpisodeJob], on_result: OnResult, on_crash: OnCrash) -> None:
        if not jobs:
            return
        ray = self.ray
        started_here = not ray.is_initialized()
        if started_here:
            if self.address:
                ray.init(address=self.address, log_to_driver=False)
            else:
                ray.init(num_cpus=self.local_cpus, include_dashboard=False, log_to_driver=False)
        remote = ray.remote(
            num_cpus=RAY_CPUS_PER_EPISODE, memory=RAY_MEMORY_PER_EPISODE_BYTES, max_retries=0
        )(run_episode)
        try:
            pending = {remote.remote(job): job for job in jobs}
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                for ref in done:
                    job = pending.pop(ref)
                    try:
                        record = ray.get(ref)
                    except Exception as error:
                        on_crash(job, error)
                    else:
                        on_result(record)
        finally:
            if started_here:
                ray.shutdown()


def make_backend(name: BackendName, workers: int, ray_address: str | None) -> EpisodeBackend:
    if name == "ray":
        return RayBackend(ray_address, workers)
    return ProcessBackend(workers)
