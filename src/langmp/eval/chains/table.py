"""The Long-Horizon table: S1..S5 per method from the finished chains, beside the paper's, as
Markdown, CSV, ``summary.json`` and an HTML report with every chain's tasks and verdicts.

The paper's row is GPT-5.2 LMP on CALVIN's environment D in PyBullet; a row here is whatever
method produced it on this MuJoCo desk, which the table says, so the two are never read as one.
"""

from __future__ import annotations

import html
import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Final

from langmp.agent.records import write_json_atomically
from langmp.eval.chains.runner import ChainRecord
from langmp.eval.chains.sequences import CHAIN_LENGTH, PAPER_S, success_rates
from langmp.eval.chains.spec import ChainSpec
from langmp.eval.tables import Provenance, make_provenance
from langmp.methods.registry import Method

PAPER_ROW: Final = "paper: GPT-5.2 LMP, CALVIN env D (PyBullet)"
NOT_COMPARABLE: Final = (
    "The paper's row is GPT-5.2 LMP, zero-shot on CALVIN's environment D in PyBullet; the rows "
    "above ran on this MuJoCo desk (its differences from CALVIN's are in the README), each with "
    "the method it names. The rule-based planner is not a language model: its row is no "
    "measure of the paper's."
)


@dataclass(frozen=True)
class ChainTable:
    """S1..S5 of each method over its finished chains."""

    methods: tuple[Method, ...]
    records: tuple[ChainRecord, ...]
    provenance: Provenance
    chains: int

    def provenance_lines(self) -> list[str]:
        """The provenance, its trials line said of chains."""
        chains = f"chains: {self.chains} per method, seeds 0..{self.chains - 1}"
        return [chains if line.startswith("trials:") else line for line in self.provenance.lines()]

    def of(self, method: Method) -> list[ChainRecord]:
        return [r for r in self.records if r.method == method.name]

    def rates(self, method: Method) -> tuple[float, ...] | None:
        mine = self.of(method)
        return success_rates([r.completed for r in mine]) if mine else None

    def _rows(self) -> list[tuple[str, int, tuple[float, ...] | None]]:
        rows: list[tuple[str, int, tuple[float, ...] | None]] = [
            (m.column, len(self.of(m)), self.rates(m)) for m in self.methods
        ]
        return [*rows, (PAPER_ROW, 0, PAPER_S)]

    def markdown(self) -> str:
        head = "| method | chains | " + " | ".join(f"S{k}" for k in range(1, CHAIN_LENGTH + 1))
        lines = [head + " |", "|" + "---|" * (CHAIN_LENGTH + 2)]
        for label, n, rates in self._rows():
            cells = [f"{100 * r:.1f}%" for r in rates] if rates else ["-"] * CHAIN_LENGTH
            lines.append(f"| {label} | {n or '-'} | " + " | ".join(cells) + " |")
        notes = [f"- {line}" for line in self.provenance_lines()]
        return "\n".join([*lines, "", NOT_COMPARABLE, "", *notes]) + "\n"

    def csv(self) -> str:
        rows = ["method,chains," + ",".join(f"S{k}" for k in range(1, CHAIN_LENGTH + 1))]
        for label, n, rates in self._rows():
            values = [f"{r:.4f}" for r in rates] if rates else [""] * CHAIN_LENGTH
            rows.append(",".join([f'"{label}"', str(n), *values]))
        return "\n".join(rows) + "\n"

    def summary(self) -> dict[str, Any]:
        methods = {}
        for m in self.methods:
            rates = self.rates(m)
            failed: dict[str, int] = {}
            for r in self.of(m):
                if r.completed < len(r.tasks):
                    name = r.tasks[r.completed]
                    failed[name] = failed.get(name, 0) + 1
            methods[m.name] = {
                "column": m.column,
                "chains": len(self.of(m)),
                "S": list(rates) if rates else None,
                "mean_completed": (
                    sum(r.completed for r in self.of(m)) / len(self.of(m)) if self.of(m) else None
                ),
                "first_failures": dict(sorted(failed.items(), key=lambda kv: -kv[1])),
            }
        return {
            "suite": "chains",
            "chain_length": CHAIN_LENGTH,
            "chains_asked": self.chains,
            "methods": methods,
            "paper": {"row": PAPER_ROW, "S": list(PAPER_S), "note": NOT_COMPARABLE},
            "provenance": self.provenance_lines(),
        }

    def html(self) -> str:
        e = html.escape
        head = "".join(
            f"<th>{e(h)}</th>" for h in ["method", "chains", *(f"S{k}" for k in range(1, 6))]
        )
        rows = []
        for label, n, rates in self._rows():
            cells = [f"{100 * r:.1f}%" for r in rates] if rates else ["-"] * CHAIN_LENGTH
            values = "".join(f'<td class="num">{e(c)}</td>' for c in cells)
            rows.append(f"<tr><td>{e(label)}</td><td>{n or '-'}</td>{values}</tr>")
        chains = []
        for r in self.records:
            steps = []
            for k, name in enumerate(r.tasks):
                result = r.results[k] if k < len(r.results) else None
                mark = "not run" if result is None else ("ok" if result.success else "failed")
                link = f'<a href="{e(result.run_folder)}/">{e(name)}</a>' if result else e(name)
                why = f" ({e(result.check)})" if result is not None and not result.success else ""
                steps.append(f"<li>{link}: {mark}{why}</li>")
            chains.append(
                f"<li>{e(r.method)} · chain {r.seed} ({e(r.start)}): {r.completed}/"
                f"{len(r.tasks)}<ol>{''.join(steps)}</ol></li>"
            )
        provenance = "".join(f"<li>{e(line)}</li>" for line in self.provenance_lines())
        return (
            '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
            "<title>langmp eval: chains</title><style>body{font-family:system-ui,sans-serif;"
            "margin:2em}table{border-collapse:collapse}td,th{border:1px solid #bbb;"
            "padding:.25em .6em}td.num{text-align:right}</style></head><body>"
            f"<h1>Long-horizon chains</h1><ul>{provenance}</ul>"
            "<p>S<i>k</i>: the fraction of chains whose first <i>k</i> tasks all succeeded "
            "(a chain stops at its first failure), as in CALVIN's evaluation.</p>"
            f'<table id="results"><thead><tr>{head}</tr></thead><tbody>{"".join(rows)}'
            f"</tbody></table><p>{e(NOT_COMPARABLE)}</p>"
            f"<h2>Chains ({len(self.records)})</h2><ul>{''.join(chains)}</ul></body></html>\n"
        )


def write_chain_outputs(spec: ChainSpec, records: Sequence[ChainRecord]) -> ChainTable:
    """``table.md``, ``table.csv``, ``summary.json`` and ``report.html`` in ``spec.out``."""
    provenance = make_provenance(spec.methods, spec.options.model, spec.options.judge, spec.chains)
    table = ChainTable(spec.methods, tuple(records), provenance, spec.chains)
    write_json_atomically(spec.out / "table.md", table.markdown())
    write_json_atomically(spec.out / "table.csv", table.csv())
    write_json_atomically(spec.out / "summary.json", json.dumps(table.summary(), indent=2) + "\n")
    write_json_atomically(spec.out / "report.html", table.html())
    return table
