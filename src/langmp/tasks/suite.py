"""The task suite: one registry of ``Task`` that ``langmp eval``, ``langmp tasks`` and
``langmp run --task`` read. It starts with the 31 rows of Table I (``TABLE_ONE``), in the
paper's order, then the reactive tasks of Tables II and III (``langmp.tasks.dynamic``: selected
by ``moving`` and ``dynamic``, not by ``all``); other tasks join through ``register_task``.
"""

from __future__ import annotations

from langmp.errors import InvalidInputError, UnknownNameError
from langmp.tasks.dynamic import DYNAMIC_TASKS, MOVING_TASKS
from langmp.tasks.rotational import ROTATIONAL_SELECTION, ROTATIONAL_TASKS
from langmp.tasks.table_one import TABLE_ONE
from langmp.tasks.task import Dynamics, Tag, Task

_REGISTRY: dict[str, Task] = {}


def register_task(task: Task) -> Task:
    """Add ``task`` to the suite (a name is registered once)."""
    if task.name in _REGISTRY:
        raise InvalidInputError(f"task {task.name!r} is already registered")
    _REGISTRY[task.name] = task
    return task


def tasks(*, reactive: bool = False) -> tuple[Task, ...]:
    """Every static task, in registration order (Table I's row order); with ``reactive``, the
    reactive tasks of Tables II and III after them."""
    return tuple(t for t in _REGISTRY.values() if reactive or t.dynamics is None)


def get_task(name: str) -> Task:
    try:
        return _REGISTRY[name.strip()]
    except KeyError:
        raise UnknownNameError(
            f"unknown task {name!r}; tasks: {', '.join(_REGISTRY)} (see `langmp tasks`)"
        ) from None


def select_tasks(selection: str) -> tuple[Task, ...]:
    """``all`` (the static tasks), one tag (``obstacle`` or ``obstacle awareness``),
    ``rotational`` (the quaternion-against-Euler set, ``langmp.tasks.rotational``), or task names
    and reactive families (``moving``, ``dynamic``) joined by commas."""
    text = selection.strip()
    if not text:
        raise InvalidInputError("--tasks is empty; pass all, a tag or task names joined by ','")
    if text.lower() == "all":
        return tasks()
    if text.lower() == ROTATIONAL_SELECTION:
        return tuple(get_task(t.task) for t in ROTATIONAL_TASKS)
    try:
        tag = Tag.parse(text)
    except UnknownNameError:
        pass
    else:
        return tuple(t for t in tasks() if tag in t.tags)
    families = {d.value: d for d in Dynamics}
    names = []
    for item in (n.strip() for n in text.split(",") if n.strip()):
        if item.lower() in families:
            names += [t.name for t in tasks(reactive=True) if t.dynamics is families[item.lower()]]
        else:
            names.append(item)
    unknown = [n for n in names if n not in _REGISTRY]
    if unknown:
        raise UnknownNameError(
            f"--tasks {selection!r}: unknown task(s) {', '.join(map(repr, unknown))}; use all, "
            f"a tag ({', '.join(t.value for t in Tag)}), rotational, moving, dynamic or names "
            "from: "
            f"{', '.join(_REGISTRY)}"
        )
    return tuple(dict.fromkeys(get_task(n) for n in names))


for _task in (*TABLE_ONE, *MOVING_TASKS, *DYNAMIC_TASKS):
    register_task(_task)
