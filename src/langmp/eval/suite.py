"""The task suite: each Table I row as a typed ``Task`` (instruction, tags, scene generator,
checker), in one registry that ``langmp eval``, ``langmp tasks`` and ``langmp run --task`` read.

It holds the tasks the project can check today: the built-in scenes with a checker
(``langmp.checkers.SCENE_TASKS``). The paper's other rows join through ``register_task``.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

from langmp.checkers.base import TaskChecker
from langmp.checkers.registry import SCENE_TASKS
from langmp.errors import InvalidInputError, UnknownNameError
from langmp.sim.builtin_scenes import get_scene
from langmp.sim.scene_spec import SceneSpec


class Tag(enum.Enum):
    """Table I's category tags."""

    SEMANTIC = "semantic understanding"
    OBSTACLE = "obstacle awareness"
    SPATIAL = "spatial reasoning"

    @classmethod
    def parse(cls, text: str) -> Tag:
        """A tag by its words or its short name (``semantic``, ``obstacle``, ``spatial``)."""
        lowered = text.strip().lower()
        for tag in cls:
            if lowered in (tag.value, tag.name.lower(), tag.value.split()[0]):
                return tag
        raise UnknownNameError(
            f"unknown tag {text!r}; tags: " + ", ".join(repr(t.value) for t in cls)
        )


@dataclass(frozen=True)
class Task:
    """One row of Table I.

    ``scene(seed)`` draws the scene; ``make_checker()`` builds a fresh checker for one episode,
    whose rule ``checker_line`` states in one line. ``objects`` are the scene objects the
    instruction is about (the failure-mode rules compare perception and subtasks against
    them); ``paper_row`` is the Table I row it stands for, as the paper words it (None: not a
    row of the paper); ``approximations`` says what the simulation simplifies, or is empty.
    """

    name: str
    instruction: str
    tags: frozenset[Tag]
    scene_name: str
    scene: Callable[[int], SceneSpec]
    make_checker: Callable[[], TaskChecker]
    checker_line: str
    objects: tuple[str, ...]
    paper_row: str | None = None
    approximations: str = ""

    def __post_init__(self) -> None:
        if not self.tags:
            raise InvalidInputError(f"task {self.name!r} needs at least one tag")

    @property
    def tag_names(self) -> tuple[str, ...]:
        """The tags' words, in Table I's column order."""
        return tuple(t.value for t in Tag if t in self.tags)


_REGISTRY: dict[str, Task] = {}


def register_task(task: Task) -> Task:
    """Add ``task`` to the suite (a name is registered once)."""
    if task.name in _REGISTRY:
        raise InvalidInputError(f"task {task.name!r} is already registered")
    _REGISTRY[task.name] = task
    return task


def tasks() -> tuple[Task, ...]:
    """Every task, in registration order (Table I's row order)."""
    return tuple(_REGISTRY.values())


def get_task(name: str) -> Task:
    try:
        return _REGISTRY[name.strip()]
    except KeyError:
        raise UnknownNameError(
            f"unknown task {name!r}; tasks: {', '.join(_REGISTRY)} (see `langmp tasks`)"
        ) from None


def select_tasks(selection: str) -> tuple[Task, ...]:
    """``all``, one tag (``obstacle`` or ``obstacle awareness``), or task names joined by commas."""
    text = selection.strip()
    if not text:
        raise InvalidInputError("--tasks is empty; pass all, a tag or task names joined by ','")
    if text.lower() == "all":
        return tasks()
    try:
        tag = Tag.parse(text)
    except UnknownNameError:
        pass
    else:
        return tuple(t for t in tasks() if tag in t.tags)
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in _REGISTRY]
    if unknown:
        raise UnknownNameError(
            f"--tasks {selection!r}: unknown task(s) {', '.join(map(repr, unknown))}; use all, "
            f"a tag ({', '.join(t.value for t in Tag)}) or names from: {', '.join(_REGISTRY)}"
        )
    return tuple(dict.fromkeys(get_task(n) for n in names))


def _builtin(
    name: str,
    tags: frozenset[Tag],
    checker_line: str,
    objects: tuple[str, ...],
    paper_row: str | None,
) -> Task:
    scene_task = SCENE_TASKS[name]
    return Task(
        name=name,
        instruction=scene_task.instruction,
        tags=tags,
        scene_name=name,
        scene=partial(get_scene, name),
        make_checker=scene_task.make_checker,
        checker_line=checker_line,
        objects=objects,
        paper_row=paper_row,
    )


register_task(
    _builtin(
        "pick-and-place",
        frozenset({Tag.SPATIAL}),
        "the cube rests on the plate (within 9 cm of its center, released)",
        ("cube", "plate"),
        None,
    )
)
register_task(
    _builtin(
        "banana-plate-obstacle",
        frozenset({Tag.OBSTACLE, Tag.SPATIAL}),
        "the banana rests on the plate (within 9 cm, released); nothing touched the bottle, "
        "which stayed upright within 3 cm",
        ("banana", "plate"),
        "put the banana on the plate (obstacles included)",
    )
)
register_task(
    _builtin(
        "wipe-plate",
        frozenset({Tag.SPATIAL}),
        "the sponge slid at least 12 cm over the plate, in contact with its top",
        ("sponge", "plate"),
        None,
    )
)
