"""Table I rows of this group (see ``langmp.eval.table_one``)."""

from __future__ import annotations

from langmp.eval.task import Task

TASKS: tuple[Task, ...] = ()
