"""``results.jsonl``: one line per finished episode, appended and fsynced as each one ends.

A kill at any moment loses no finished episode: a line is either whole on disk or, cut off
mid-write, dropped when the file is next opened (``ResultsFile`` rewrites it without the torn
tail before appending). An episode without a line is unfinished and runs again.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path

from langmp.agent.records import write_bytes_atomically
from langmp.eval.episode import EpisodeRecord

Key = tuple[str, str, int]


def record_key(record: EpisodeRecord) -> Key:
    return (record.task, record.method, record.seed)


def read_results(path: Path) -> list[EpisodeRecord]:
    """Every whole line of ``path`` (none if it does not exist); a torn last line is skipped."""
    if not path.is_file():
        return []
    records: dict[Key, EpisodeRecord] = {}
    for line in path.read_text("utf-8").splitlines():
        try:
            record = EpisodeRecord.from_json(json.loads(line))
        except (ValueError, KeyError, TypeError):
            continue
        records[record_key(record)] = record
    return list(records.values())


def _line(record: EpisodeRecord) -> bytes:
    return (json.dumps(record.to_json(), sort_keys=True) + "\n").encode("utf-8")


class ResultsFile:
    """The results of one evaluation folder; ``add`` makes a record durable before it returns."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.records: dict[Key, EpisodeRecord] = {record_key(r): r for r in read_results(path)}
        write_bytes_atomically(path, b"".join(_line(r) for r in self.records.values()))
        self._handle = path.open("ab")

    def __contains__(self, key: Key) -> bool:
        return key in self.records

    def add(self, record: EpisodeRecord) -> None:
        self._handle.write(_line(record))
        self._handle.flush()
        os.fsync(self._handle.fileno())
        self.records[record_key(record)] = record

    def close(self) -> None:
        self._handle.close()

    def rewrite_sorted(self, order: Iterable[Key]) -> None:
        """Rewrite the file in ``order`` (the plan's), so that it does not depend on which
        worker finished first."""
        self._handle.close()
        ranked = {key: i for i, key in enumerate(order)}
        rows = sorted(self.records.values(), key=lambda r: ranked.get(record_key(r), len(ranked)))
        write_bytes_atomically(self.path, b"".join(_line(r) for r in rows))
        self._handle = self.path.open("ab")
