"""The simulator judge agrees with the task checkers (issue 22): on the expert motions of
``tests/suite`` it accepts every subtask, and it rejects the rows' wrong motions for a reason the
checker gives too (``agreement.py``; the table: ``bench/judge_agreement.py``)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest
from agreement import Outcome, run

from langmp.tasks.suite import tasks


def _disagreements(outcomes: list[Outcome]) -> list[str]:
    return [
        f"{o.task} ({'expert' if o.expert else 'wrong'}): {o.describe()}"
        for o in outcomes
        if not o.agreed
    ]


def test_the_judge_agrees_with_the_checker_on_the_banana_on_the_plate() -> None:
    outcomes, failed = run({"banana-on-plate"})
    assert not failed, failed
    assert sum(o.expert for o in outcomes) == 1 and len(outcomes) == 3
    assert not _disagreements(outcomes)


@pytest.mark.slow  # every row test of tests/suite, minutes
def test_the_judge_agrees_with_the_checker_on_every_table_one_row() -> None:
    outcomes, failed = run()
    assert not failed, failed
    rows = {t.name for t in tasks()}
    assert {o.task for o in outcomes if o.expert} == rows
    assert not _disagreements(outcomes)
