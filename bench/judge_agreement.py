"""The simulator judge against the task checkers on every Table I row (issue 22): for each row,
how many expert motions the judge accepts subtask by subtask, and how many of the row's wrong
motions it rejects for a reason the checker gives too. Writes a markdown table.

Run: ``.venv/bin/python bench/judge_agreement.py [--rows a,b] [--out FILE]`` (minutes: every row
test of ``tests/suite`` runs once; the table goes to ``bench/judge_agreement.md`` and stdout).
Exit code 1 when a row disagrees or a row test fails its own assertions.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "suite"))

from agreement import run, table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", default="", help="task names joined by ',' (default: all)")
    parser.add_argument(
        "--out", type=Path, default=Path(__file__).resolve().with_name("judge_agreement.md")
    )
    args = parser.parse_args(argv)
    rows = {r.strip() for r in args.rows.split(",") if r.strip()} or None
    outcomes, failed = run(rows)
    text = table(outcomes)
    disagreed = [o for o in outcomes if not o.agreed]
    details = [
        f"- {o.task} ({'expert' if o.expert else 'wrong'}, checker: "
        f"{', '.join(sorted(k.value for k in o.checker_kinds)) or 'passed'}): {o.describe()}"
        for o in disagreed
    ]
    report = "\n".join(
        [
            "# The simulator judge against the task checkers (Table I)",
            "",
            text,
            "",
            *(["Disagreements:", "", *details, ""] if details else []),
            *(["Row tests that failed their own assertions:", "", *failed, ""] if failed else []),
        ]
    )
    args.out.write_text(report)
    print(report)
    return 1 if disagreed or failed else 0


if __name__ == "__main__":
    sys.exit(main())
