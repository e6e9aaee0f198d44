"""The evaluation harness behind ``langmp eval``: tasks x methods x seeds, one run folder per
episode, and the paper's Table I, failure modes and a report from the results.

``suite`` holds the tasks, ``methods`` what runs an episode, ``episode`` one episode in a worker,
``failures`` the rules that name a failed episode's failure mode, ``results`` the resumable
``results.jsonl``, ``tables`` and ``report`` what is written from it, ``backends`` where episodes
run (processes or Ray) and ``harness.run_eval`` the one entry point.
"""

from langmp.eval.harness import EvalSpec, run_eval
from langmp.eval.methods import Method, get_method, methods, register_method
from langmp.eval.suite import Tag, Task, get_task, select_tasks, tasks

__all__ = [
    "EvalSpec",
    "Method",
    "Tag",
    "Task",
    "get_method",
    "get_task",
    "methods",
    "register_method",
    "run_eval",
    "select_tasks",
    "tasks",
]
