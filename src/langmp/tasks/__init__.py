"""The evaluation suite as data: Table I's rows, the reactive tasks and the CALVIN-style desk.

A ``Task`` is an instruction, a scene drawn from a seed and the checker that judges it.
"""

from langmp.tasks.suite import Tag, Task, get_task, select_tasks, tasks

__all__ = ["Tag", "Task", "get_task", "select_tasks", "tasks"]
