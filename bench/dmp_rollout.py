"""DMP rollout speed: langmp against DFKI's movement_primitives (rk4-cython), same run.

    .venv/bin/python bench/dmp_rollout.py            # reference batch-10000 extrapolated
    .venv/bin/python bench/dmp_rollout.py --full     # reference batch-10000 really looped

The reference has no batch API, so its batch times are loops of single rollouts. Both produce
5 DoFs x 1000 samples per rollout (the reference: execution_time = 1, dt = 1e-3, which gives
1001 samples; ours: n_samples = 1000 over its horizon). Ratios are computed within this run.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np
from rich.console import Console
from rich.table import Table

from langmp.dmp import DMPConfig, rollout

N_DOFS = 5
N_SAMPLES = 1000


def timed(function: Callable[[], object], repeats: int, warmup: int = 1) -> float:
    """Median wall time of ``repeats`` calls after ``warmup`` untimed ones, in seconds."""
    for _ in range(warmup):
        function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def ours(
    n_basis: int, batch: int, rng: np.random.Generator, *, reuse_output: bool = False
) -> Callable[[], object]:
    config = DMPConfig(n_basis=n_basis)
    shape = (batch, N_DOFS) if batch > 1 else (N_DOFS,)
    weights = rng.uniform(-0.5, 0.5, (*shape, n_basis))
    start, goal = rng.uniform(-0.5, 0.5, (2, *shape))
    out = np.empty((*shape, N_SAMPLES)) if reuse_output else None
    return lambda: rollout(weights, start, goal, 1.0, config, n_samples=N_SAMPLES, out=out)


def theirs(n_basis: int, rng: np.random.Generator) -> Callable[[], object]:
    from movement_primitives.dmp import DMP

    dmp = DMP(n_dims=N_DOFS, execution_time=1.0, dt=1e-3, n_weights_per_dim=n_basis)
    dmp.configure(start_y=rng.uniform(-0.5, 0.5, N_DOFS), goal_y=rng.uniform(-0.5, 0.5, N_DOFS))
    dmp.set_weights(rng.uniform(-50, 50, N_DOFS * n_basis))
    return lambda: dmp.open_loop(step_function="rk4-cython")


def copy_rate_bytes_per_s() -> float:
    source = np.ones(50_000_000)
    target = np.empty_like(source)
    seconds = timed(lambda: np.copyto(target, source), repeats=5)
    return source.nbytes / seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--full", action="store_true", help="really loop the reference 10000 times")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    console = Console()
    table = Table(title="DMP rollout, 5 DoFs x 1000 samples (median seconds)")
    for column in ("K", "case", "langmp", "movement_primitives", "speed-up"):
        table.add_column(column, justify="right")
    floor_rows = []
    rate = copy_rate_bytes_per_s()
    for n_basis in (10, 50):
        single_theirs = timed(theirs(n_basis, rng), repeats=20)
        cold = ours(n_basis, 1, rng)
        cold_s = timed(cold, repeats=1, warmup=0)
        single_ours = timed(cold, repeats=200)
        batch_1000_ours = timed(ours(n_basis, 1000, rng), repeats=10)
        batch_1000_theirs = timed(theirs(n_basis, rng), repeats=1000, warmup=0) * 1000
        reference = theirs(n_basis, rng)
        if args.full:
            start = time.perf_counter()
            for _ in range(10_000):
                reference()
            batch_10000_theirs, note = time.perf_counter() - start, ""
        else:
            batch_10000_theirs, note = 10 * batch_1000_theirs, " (x10 of batch 1000)"
        batch_10000_ours = timed(ours(n_basis, 10_000, rng), repeats=9)
        batch_10000_reused = timed(ours(n_basis, 10_000, rng, reuse_output=True), repeats=9)
        rows = (
            ("single", single_ours, single_theirs, ""),
            ("batch 1000", batch_1000_ours, batch_1000_theirs, " (loop)"),
            ("batch 10000", batch_10000_ours, batch_10000_theirs, " (loop)" + note),
            ("batch 10000, out=", batch_10000_reused, batch_10000_theirs, " (loop)" + note),
        )
        for case, mine, ref, suffix in rows:
            table.add_row(
                str(n_basis), case, f"{mine:.3e}", f"{ref:.3e}{suffix}", f"{ref / mine:,.0f}x"
            )
        table.add_row(str(n_basis), "single, first call", f"{cold_s:.3e}", "", "")
        output_bytes = 10_000 * N_DOFS * N_SAMPLES * 8
        floor_rows.append((n_basis, batch_10000_ours, batch_10000_reused, output_bytes / rate))
    console.print(table)
    console.print(f"np.copyto rate: {rate / 1e9:.2f} GB/s")
    for n_basis, fresh, reused, floor in floor_rows:
        console.print(
            f"K={n_basis}: batch 10000 takes {fresh:.3e} s ({reused:.3e} s into a reused out=); "
            f"bandwidth floor (output bytes / copy rate) {floor:.3e} s; "
            f"ratio {fresh / floor:.2f} ({reused / floor:.2f} with out=)"
        )


if __name__ == "__main__":
    main()
