"""``run_chains``: N chains per method into one evaluation folder, resumably, then the S1..S5
table, ``summary.json`` and the report.

Layout of ``out``::

    eval.json            what was asked (suite, model, judge, detector, video): a rerun must match
    chains.jsonl         one line per finished chain (``ChainRecord``), appended as it ends
    runs/METHOD/chain-N/K-TASK/   each task's run folder, as ``langmp run`` writes it
    table.md, table.csv, summary.json, report.html

A rerun with the same ``out`` skips the chains that have a line; a chain that crashed has none
and runs again.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from langmp.eval.chains.runner import ChainRecord, run_chain
from langmp.eval.chains.spec import RESULTS, ChainSpec
from langmp.eval.chains.table import ChainTable, write_chain_outputs
from langmp.eval.harness import check_settings


@dataclass
class ChainOutcome:
    table: ChainTable
    ran: int
    skipped: int
    crashed: list[str] = field(default_factory=list)


def read_chains(path: Path) -> dict[tuple[str, int], ChainRecord]:
    """The finished chains of ``chains.jsonl`` by (method, seed); a torn last line (a crash
    while writing it) is skipped: that chain runs again."""
    found: dict[tuple[str, int], ChainRecord] = {}
    if not path.is_file():
        return found
    for line in path.read_text("utf-8").splitlines():
        try:
            record = ChainRecord.from_json(json.loads(line))
        except (json.JSONDecodeError, KeyError, TypeError):
            continue
        found[(record.method, record.seed)] = record
    return found


def _append(path: Path, record: ChainRecord) -> None:
    with path.open("a", encoding="utf-8") as stream:
        stream.write(json.dumps(record.to_json()) + "\n")
        stream.flush()
        os.fsync(stream.fileno())


ChainProgress = Callable[[ChainRecord | None, int, int], None]


def run_chains(spec: ChainSpec, *, on_progress: ChainProgress | None = None) -> ChainOutcome:
    """Run every unfinished chain of ``spec``, then write the table and the report."""
    for method in spec.methods:
        method.spec(spec.options)
    check_settings(spec.out, spec.settings())
    path = spec.out / RESULTS
    finished = read_chains(path)
    jobs = spec.jobs()
    todo = [j for j in jobs if j.key not in finished]
    done = len(jobs) - len(todo)
    crashed: list[str] = []
    if on_progress is not None:
        on_progress(None, done, len(jobs))

    def record(result: ChainRecord) -> None:
        nonlocal done
        _append(path, result)
        finished[(result.method, result.seed)] = result
        done += 1
        if on_progress is not None:
            on_progress(result, done, len(jobs))

    if spec.workers == 1:
        for job in todo:
            try:
                result = run_chain(job)
            except Exception as error:  # a bug: say which chain, run the others
                crashed.append(f"{job.folder}: {type(error).__name__}: {error}")
                continue
            record(result)
    else:
        with ProcessPoolExecutor(spec.workers) as pool:
            futures = {pool.submit(run_chain, job): job for job in todo}
            for future in as_completed(futures):
                try:
                    result = future.result()
                except Exception as error:
                    crashed.append(f"{futures[future].folder}: {type(error).__name__}: {error}")
                    continue
                record(result)
    order = {j.key: i for i, j in enumerate(jobs)}
    chosen = sorted(
        (r for k, r in finished.items() if k in order), key=lambda r: order[(r.method, r.seed)]
    )
    table = write_chain_outputs(spec, chosen)
    return ChainOutcome(table, len(todo) - len(crashed), len(jobs) - len(todo), crashed)
