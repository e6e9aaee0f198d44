"""Table I from ``results.jsonl``: ``table.md``, ``table.csv`` and ``summary.json``, with the
same numbers, each stating what produced it (``Provenance``).

A cell is the success rate in percent over the episodes that finished, and the mean number of
feedback rounds in parentheses; the overall row pools every episode of a method, and each
category row pools the episodes of the tasks that carry that tag.
"""

from __future__ import annotations

import csv
import io
import json
import subprocess
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from langmp.agent.records import write_json_atomically
from langmp.config.options import MethodOptions
from langmp.config.spec import JudgeSpec
from langmp.eval.episode import EpisodeRecord
from langmp.eval.failures import RULES, FailureMode
from langmp.eval.reactive_tables import reactive_markdown, reactive_summary
from langmp.methods.registry import Method
from langmp.tasks.suite import Tag, Task


@dataclass(frozen=True)
class Provenance:
    """What produced a table."""

    methods: tuple[str, ...]
    model: str
    judge: str
    trials: int
    seeds: str
    git_commit: str
    git_dirty: bool | None
    prompts: str
    """The prompt set the model policies were sent (``--prompts``), with its versions."""
    date: str
    orientation: str = "euler"
    """How the DMP methods set the gripper's orientation (``--orientation``, ``*-quat``)."""

    def lines(self) -> list[str]:
        dirty = {True: " (dirty: uncommitted changes)", False: "", None: " (dirty: unknown)"}
        return [
            f"methods: {', '.join(self.methods)}",
            f"model: {self.model}",
            f"judge: {self.judge}",
            f"trials: {self.trials} per task and method, seeds {self.seeds}",
            f"code: git {self.git_commit}{dirty[self.git_dirty]}",
            f"prompts: set {self.prompts}",
            f"orientation: {self.orientation}",
            f"date: {self.date}",
        ]


def git_version(where: Path | None = None) -> tuple[str, bool | None]:
    """The commit of the langmp checkout (and whether it has uncommitted changes), or
    ("unknown", None) outside a git checkout."""
    folder = where or Path(__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=folder, capture_output=True, text=True, check=True
        ).stdout.strip()
        status = subprocess.run(
            ["git", "status", "--porcelain"],
            cwd=folder,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return "unknown", None
    return commit, bool(status.strip())


def describe_orientation(methods: Sequence[Method], options: MethodOptions) -> str:
    """Each orientation and the methods that used it: "euler (rule-based); quaternion
    (rule-based-quat)"."""
    used: dict[str, list[str]] = {}
    for method in methods:
        used.setdefault(method.orientation_for(options).value, []).append(method.name)
    return "; ".join(f"{name} ({', '.join(names)})" for name, names in used.items())


def make_provenance(
    methods: Sequence[Method],
    model: str | None,
    judge: JudgeSpec,
    trials: int,
    options: MethodOptions | None = None,
) -> Provenance:
    commit, dirty = git_version()
    planners = [m.name for m in methods if not m.uses_model]
    model_text = model or "none"
    if planners:
        model_text += f" ({', '.join(planners)}: the rule-based planner)"
    judged = [m.name for m in methods if m.uses_judge]
    described = judge.describe()
    judge_text = f"{described} ({', '.join(judged)})" if judged else "none (judge-free methods)"
    return Provenance(
        methods=tuple(m.name for m in methods),
        model=model_text,
        judge=judge_text,
        trials=trials,
        seeds=f"0..{trials - 1}",
        git_commit=commit,
        git_dirty=dirty,
        prompts=(options or MethodOptions()).prompts.describe(),
        date=time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        orientation=describe_orientation(methods, options or MethodOptions()),
    )


@dataclass(frozen=True)
class Cell:
    """A method's results over some episodes."""

    episodes: int
    successes: int
    mean_feedback_rounds: float | None

    @property
    def rate_pct(self) -> float | None:
        return 100.0 * self.successes / self.episodes if self.episodes else None

    def text(self, judged: bool) -> str:
        if self.rate_pct is None:
            return "n/a"
        rounds = self.mean_feedback_rounds
        tail = f" ({rounds:.1f})" if judged and rounds is not None else " (-)"
        return f"{self.rate_pct:.0f}{tail}"


def cell(records: Sequence[EpisodeRecord]) -> Cell:
    rounds = [r.feedback_rounds for r in records]
    return Cell(
        len(records),
        sum(r.success is True for r in records),
        sum(rounds) / len(rounds) if rounds else None,
    )


@dataclass(frozen=True)
class Table:
    """Table I's numbers: per task, overall and per category, for each method."""

    tasks: tuple[Task, ...]
    methods: tuple[Method, ...]
    records: tuple[EpisodeRecord, ...]
    provenance: Provenance

    def _of(self, method: Method, tasks: Sequence[Task]) -> list[EpisodeRecord]:
        names = {t.name for t in tasks}
        return [r for r in self.records if r.method == method.name and r.task in names]

    def rows(self) -> list[tuple[str, tuple[str, ...], dict[str, Cell]]]:
        """(label, tags, cell per method) for each task, then overall, then each category."""
        rows = [
            (t.name, t.tag_names, {m.name: cell(self._of(m, (t,))) for m in self.methods})
            for t in self.tasks
        ]
        rows.append(("overall", (), {m.name: cell(self._of(m, self.tasks)) for m in self.methods}))
        for tag in Tag:
            tagged = [t for t in self.tasks if tag in t.tags]
            if tagged:
                cells = {m.name: cell(self._of(m, tagged)) for m in self.methods}
                rows.append((f"{tag.value} ({len(tagged)} tasks)", (), cells))
        return rows

    def failure_counts(self) -> dict[str, dict[str, int]]:
        counts = {m.name: Counter[str]() for m in self.methods}
        for r in self.records:
            if r.failure_mode is not None and r.method in counts:
                counts[r.method][r.failure_mode] += 1
        return {m: {mode.value: c[mode.value] for mode in FailureMode} for m, c in counts.items()}

    def markdown(self) -> str:
        judged = {m.name: m.uses_judge for m in self.methods}
        header = ["task", *(t.value for t in Tag), *(m.column for m in self.methods)]
        lines = ["# Tasks and performances", ""]
        lines += [f"- {line}" for line in self.provenance.lines()]
        lines += [
            "",
            "Success rate in % over the trials; in parentheses the mean number of feedback rounds "
            "per episode ((-): the method takes no feedback).",
            "",
            "| " + " | ".join(header) + " |",
            "|" + "|".join(["---", *([":-:"] * len(Tag)), *(["--:"] * len(self.methods))]) + "|",
        ]
        for label, tags, cells in self.rows():
            marks = ["✓" if tag.value in tags else "" for tag in Tag]
            name = f"**{label}**" if not tags else label
            values = [cells[m.name].text(judged[m.name]) for m in self.methods]
            lines.append("| " + " | ".join([name, *marks, *values]) + " |")
        reactive = reactive_markdown(self.tasks, self.methods, self.records)
        return "\n".join(lines) + "\n" + reactive

    def csv(self) -> str:
        buffer = io.StringIO()
        buffer.writelines(f"# {line}\n" for line in self.provenance.lines())
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(
            [
                "row",
                "tags",
                "method",
                "episodes",
                "successes",
                "success_rate_pct",
                "mean_feedback_rounds",
            ]
        )
        for label, tags, cells in self.rows():
            for m in self.methods:
                c = cells[m.name]
                writer.writerow(
                    [
                        label,
                        ";".join(tags),
                        m.name,
                        c.episodes,
                        c.successes,
                        "" if c.rate_pct is None else f"{c.rate_pct:.1f}",
                        "" if c.mean_feedback_rounds is None else f"{c.mean_feedback_rounds:.2f}",
                    ]
                )
        return buffer.getvalue()

    def summary(self) -> dict[str, Any]:
        return {
            "provenance": asdict(self.provenance),
            "table": [
                {
                    "row": label,
                    "tags": list(tags),
                    "methods": {
                        m: asdict(c) | {"success_rate_pct": c.rate_pct} for m, c in cells.items()
                    },
                }
                for label, tags, cells in self.rows()
            ],
            "failure_modes": self.failure_counts(),
            "failure_rules": [
                {"rule": r.name, "mode": r.mode.value, "statement": r.statement} for r in RULES
            ],
            "failure_assignments": [
                {
                    "task": r.task,
                    "method": r.method,
                    "seed": r.seed,
                    "mode": r.failure_mode,
                    "rule": r.failure_rule,
                    "reason": r.failure_reason,
                }
                for r in self.records
                if r.failure_mode is not None
            ],
            "episodes": len(self.records),
        } | (
            {"reactive": reactive_summary(self.tasks, self.methods, self.records)}
            if any(t.dynamics is not None for t in self.tasks)
            else {}
        )


def write_tables(table: Table, out: Path) -> None:
    """``table.md``, ``table.csv`` and ``summary.json`` in ``out`` (each replaced atomically)."""
    write_json_atomically(out / "table.md", table.markdown())
    write_json_atomically(out / "table.csv", table.csv())
    write_json_atomically(out / "summary.json", json.dumps(table.summary(), indent=2) + "\n")
