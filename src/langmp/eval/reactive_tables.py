"""Tables II and III from the episode records: success on the moving-target tasks, and on the
dynamic-obstacle tasks with LMP-Adapt's measures (per-DoF change plain and after DTW, reaction
latency, update rate, dropped requests), for each method side by side.

Success comes only from the simulator's checkers; each table names the methods (and, through
the provenance above it, the model or planner) that produced it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from langmp.agent.adapt.metrics import PER_DOF_UNITS
from langmp.eval.episode import EpisodeRecord
from langmp.methods.registry import Method
from langmp.tasks.task import Dynamics, Task

_DOFS = ("x", "y", "z", "yaw")


@dataclass(frozen=True)
class ReactiveRow:
    """One task and method: success over the episodes, and the adaptation measures (mean and
    standard deviation over the episodes that adapted; None without adaptation)."""

    task: str
    method: str
    episodes: int
    successes: int
    per_dof_mean: tuple[float, ...] | None
    per_dof_std: tuple[float, ...] | None
    per_dof_dtw_mean: tuple[float, ...] | None
    per_dof_dtw_std: tuple[float, ...] | None
    reaction_latency_s: float | None
    update_rate_hz: float | None
    dropped: int
    requests: int

    @property
    def rate_pct(self) -> float | None:
        return 100.0 * self.successes / self.episodes if self.episodes else None


def _mean_std(rows: list[list[float]]) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    if not rows:
        return None
    a = np.asarray(rows, dtype=np.float64)
    return tuple(a.mean(axis=0).tolist()), tuple(a.std(axis=0).tolist())


def reactive_row(task: Task, method: Method, records: Sequence[EpisodeRecord]) -> ReactiveRow:
    mine = [r for r in records if r.task == task.name and r.method == method.name]
    adapted = [r.adapt for r in mine if r.adapt is not None]
    plain = _mean_std([a["per_dof_diff"] for a in adapted])
    warped = _mean_std([a["per_dof_dtw_diff"] for a in adapted])
    reactions = [a["reaction_latency_s"] for a in adapted if a["reaction_latency_s"] is not None]
    rates = [a["update_rate_hz"] for a in adapted if a["requests"]]
    return ReactiveRow(
        task.name,
        method.name,
        len(mine),
        sum(r.success is True for r in mine),
        plain[0] if plain else None,
        plain[1] if plain else None,
        warped[0] if warped else None,
        warped[1] if warped else None,
        float(np.mean(reactions)) if reactions else None,
        float(np.mean(rates)) if rates else None,
        sum(int(a["dropped"]) for a in adapted),
        sum(int(a["requests"]) for a in adapted),
    )


def reactive_rows(
    tasks: Sequence[Task], methods: Sequence[Method], records: Sequence[EpisodeRecord]
) -> dict[Dynamics, list[ReactiveRow]]:
    """Rows of Table II (``Dynamics.MOVING``) and Table III (``Dynamics.DYNAMIC``)."""
    return {
        family: [
            reactive_row(t, m, records) for t in tasks if t.dynamics is family for m in methods
        ]
        for family in Dynamics
    }


def _pm(mean: tuple[float, ...] | None, std: tuple[float, ...] | None) -> list[str]:
    if mean is None or std is None:
        return ["-"] * len(_DOFS)
    return [f"{m:.3g} ± {s:.3g}" for m, s in zip(mean, std, strict=True)]


def reactive_markdown(
    tasks: Sequence[Task], methods: Sequence[Method], records: Sequence[EpisodeRecord]
) -> str:
    """Tables II and III as markdown (empty when no task of ``tasks`` is reactive)."""
    rows = reactive_rows(tasks, methods, records)
    if not any(rows.values()):
        return ""
    lines: list[str] = []
    columns = [m.column for m in methods]

    def rate(row: ReactiveRow) -> str:
        return "n/a" if row.rate_pct is None else f"{row.rate_pct:.0f}"

    for family, title in (
        (Dynamics.MOVING, "Table II: moving target objects"),
        (Dynamics.DYNAMIC, "Table III: dynamic obstacles"),
    ):
        chosen = rows[family]
        if not chosen:
            continue
        lines += ["", f"## {title}", "", "Success rate in % (the simulator's checkers).", ""]
        lines += ["| task | " + " | ".join(columns) + " |"]
        lines += ["|---|" + "|".join(["--:"] * len(columns)) + "|"]
        names = list(dict.fromkeys(r.task for r in chosen))
        for name in names:
            cells = [rate(r) for r in chosen if r.task == name]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        overall = []
        for m in methods:
            of = [r for r in chosen if r.method == m.name]
            n, s = sum(r.episodes for r in of), sum(r.successes for r in of)
            overall.append(f"**{100 * s / n:.0f}**" if n else "n/a")
        lines.append("| **overall** | " + " | ".join(overall) + " |")
        adapted = [r for r in chosen if r.per_dof_mean is not None]
        if adapted:
            units = ", ".join(f"{d} ({u})" for d, u in zip(_DOFS, PER_DOF_UNITS, strict=True))
            lines += [
                "",
                "Per-DoF change over 1000 timesteps between the reference first planned and the "
                "one executed (goal updates, re-generated plans and the reactive lift), mean ± "
                f"std over episodes: {units}; plain, then after DTW. Reaction: from the scene "
                "change to the first changed reference executed (the reactive lift's, or a "
                "re-generation asked for after the change).",
                "",
                "| task | method | "
                + " | ".join(_DOFS)
                + " | "
                + " | ".join(f"{d} (DTW)" for d in _DOFS)
                + " | reaction (s) | update rate (Hz) | requests | dropped |",
                "|---|---|" + "|".join(["--:"] * (2 * len(_DOFS) + 4)) + "|",
            ]
            for r in adapted:
                reaction = "-" if r.reaction_latency_s is None else f"{r.reaction_latency_s:.2f}"
                rate_hz = "-" if r.update_rate_hz is None else f"{r.update_rate_hz:.2f}"
                lines.append(
                    f"| {r.task} | {r.method} | "
                    + " | ".join(_pm(r.per_dof_mean, r.per_dof_std))
                    + " | "
                    + " | ".join(_pm(r.per_dof_dtw_mean, r.per_dof_dtw_std))
                    + f" | {reaction} | {rate_hz} | {r.requests} | {r.dropped} |"
                )
    return "\n".join(lines) + "\n"


def reactive_summary(
    tasks: Sequence[Task], methods: Sequence[Method], records: Sequence[EpisodeRecord]
) -> dict[str, Any]:
    """Tables II and III for ``summary.json``."""
    from dataclasses import asdict

    rows = reactive_rows(tasks, methods, records)
    return {
        "table_ii_moving": [
            asdict(r) | {"success_rate_pct": r.rate_pct} for r in rows[Dynamics.MOVING]
        ],
        "table_iii_dynamic": [
            asdict(r) | {"success_rate_pct": r.rate_pct} for r in rows[Dynamics.DYNAMIC]
        ],
        "per_dof_units": list(PER_DOF_UNITS),
    }
