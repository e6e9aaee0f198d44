"""How an evaluation ends on the console, Table I's and the chains' alike, and its exit code."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Final

from rich.console import Console
from rich.markup import escape

EXIT_OK: Final = 0
EXIT_CRASHED: Final = 1
"""An episode (or a chain) crashed; the others' results are written."""


def report_outcome(
    console: Console,
    units: str,
    ran: int,
    skipped: int,
    out: Path,
    table_markdown: str,
    crashed: Sequence[str],
) -> int:
    """The end of an evaluation (Table I's or the chains'): what ran, where the tables are,
    the table itself and the crashes; the exit code says whether anything crashed."""
    console.print(
        f"ran {ran} {units}, skipped {skipped} finished earlier; "
        f"[green]{escape(str(out / 'table.md'))}[/green], report.html"
    )
    console.print(table_markdown, markup=False, highlight=False)
    for line in crashed:
        console.print(f"[red]crashed:[/red] {escape(line)}")
    return EXIT_CRASHED if crashed else EXIT_OK
