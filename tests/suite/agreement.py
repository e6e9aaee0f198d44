"""The simulator judge against the task checkers, on every Table I row: the judge must accept
each subtask of the expert motion and reject the row's wrong motions for a reason the checker
gives too.

``Harness`` listens to ``experts.episode`` (``experts.LISTENER``): at each ``subtask`` marker of a
motion it closes the simulator judge's window (``SimJudge.observe``); after the run every window
is judged as the row's subtask of that marker's verb (``SUBTASKS``), so a wrong motion (the
apple carried instead of the banana) is judged as the subtask the task asks for.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import functools
import importlib
import inspect
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import experts
import numpy as np

from langmp.checkers.base import CheckResult, ProblemKind, TaskChecker
from langmp.policy.judge import JudgeRequest
from langmp.policy.sim_judge import SimJudge
from langmp.policy.sim_judge.judge import Evidence
from langmp.policy.sim_judge.wording import Finding
from langmp.policy.subtask import TABLE, parse_subtask
from langmp.sim import SimRobot
from langmp.sim.scene_spec import SceneSpec
from langmp.tasks.suite import get_task, tasks
from langmp.tasks.table_one.layouts import xy as spot

Step = tuple[str, str, str | None]
"""A subtask as the verb (with its qualifier), the object and the target, by simulator name."""


def _referent(task: str, scene: SceneSpec) -> str:
    return get_task(task).objects(scene)[0]


def _nearest_other(task: str, scene: SceneSpec) -> str:
    lonely = _referent(task, scene)
    others = [o.name for o in scene.objects if o.name != lonely]
    here = spot(scene, lonely)
    return min(others, key=lambda n: float(np.linalg.norm(spot(scene, n) - here)))


def _carry(obj: str, verb: str, target: str) -> Callable[[str, SceneSpec], dict[str, Step]]:
    return lambda task, scene: {"GRASP": ("GRASP", obj, None), "PLACE": (verb, obj, target)}


SUBTASKS: dict[str, Callable[[str, SceneSpec], dict[str, Step]]] = {
    **{
        name: lambda task, scene: {"GRASP": ("PICK", _referent(task, scene), None)}
        for name in (
            "pick-left-chip-bag",
            "pick-rightmost-can",
            "pick-middle-fruit",
            "pick-chip-bag-right-of-can",
        )
    },
    "move-right-fruit-to-bottle": lambda task, scene: {
        "GRASP": ("GRASP", _referent(task, scene), None),
        "PLACE": ("PLACE", _referent(task, scene), "bottle"),
    },
    "banana-near-pear": _carry("banana", "PLACE_NEAR", "pear"),
    "banana-near-pear-obstacle": _carry("banana", "PLACE_NEAR", "pear"),
    "can-to-table-center": _carry("can", "PLACE", TABLE),
    "lonely-object-to-others": lambda task, scene: {
        "GRASP": ("GRASP", _referent(task, scene), None),
        "PLACE": ("PLACE_NEAR", _referent(task, scene), _nearest_other(task, scene)),
    },
    "apple-in-bowl": _carry("apple", "PLACE", "bowl"),
    "apple-in-bowl-obstacle": _carry("apple", "PLACE", "bowl"),
    "apple-from-bowl-to-table": _carry("apple", "PLACE", TABLE),
    "wipe-plate": lambda task, scene: {
        "GRASP": ("GRASP", "sponge", None),
        "WIPE": ("WIPE", "plate", None),
    },
    "ball-into-cup": _carry("ball", "DROP", "cup"),
    "ball-into-cup-obstacle": _carry("ball", "DROP", "cup"),
    "insert-bread-into-toaster": _carry("bread", "INSERT", "toaster"),
    "pick-up-bowl": lambda task, scene: {"GRASP": ("PICK", "bowl", None)},
    "hang-shirt": _carry("shirt", "HANG", "hanger"),
    "banana-on-plate": _carry("banana", "PLACE", "plate"),
    "banana-plate-obstacle": _carry("banana", "PLACE", "plate"),
    "knock-over-left-bottle": lambda task, scene: {
        "PUSH": ("KNOCK_OVER", _referent(task, scene), None)
    },
    "push-bottle-to-orange": lambda task, scene: {"PUSH": ("PUSH", "bottle", "orange")},
    "push-can-right": lambda task, scene: {"PUSH": ("PUSH_RIGHT", "can", None)},
    "stir-mug": lambda task, scene: {
        "GRASP": ("GRASP", "spoon", None),
        "STIR": ("STIR", "mug", None),
    },
    "draw-star": lambda task, scene: {
        "GRASP": ("GRASP", "marker", None),
        "DRAW": ("DRAW_STAR", "marker", None),
    },
    "move-pan-left": lambda task, scene: {"PUSH": ("PUSH_LEFT", "pan", None)},
    "wipe-table-sponge": lambda task, scene: {
        "GRASP": ("GRASP", "sponge", None),
        "WIPE": ("WIPE", "sponge", TABLE),
    },
    "draw-circle-gripper": lambda task, scene: {"DRAW": ("DRAW_CIRCLE", TABLE, None)},
    "unplug-charger": lambda task, scene: {"GRASP": ("PULL", "charger", None)},
    "take-out-tissue": lambda task, scene: {"GRASP": ("PICK", "tissue", None)},
    "open-bottle-cap": lambda task, scene: {"OPEN": ("OPEN", "bottle", None)},
}
"""Each Table I row's subtasks, by the verb of the marker that starts them."""

PARAMETRIZED: dict[tuple[str, str], tuple[str, ...]] = {
    ("test_picking_rows", "test_the_expert_pick_passes_and_the_look_alike_or_a_nudge_fails"): (
        "pick-left-chip-bag",
        "pick-rightmost-can",
        "pick-middle-fruit",
        "pick-chip-bag-right-of-can",
    ),
}
"""Row tests that take the row's task as a parameter; every other ``test_`` function of a row
module that runs episodes takes none."""
MODULES = (
    "test_picking_rows",
    "test_moving_rows",
    "test_containers_rows",
    "test_grasping_rows",
    "test_pushing_rows",
    "test_tools_rows",
    "test_mechanisms_rows",
)


@dataclass
class Episode:
    """One run of a motion: its row, the checker's verdict, and each marked subtask's evidence."""

    task: str
    seed: int
    scene: SceneSpec
    judge: SimJudge
    verbs: list[str] = field(default_factory=list)
    evidence: list[Evidence] = field(default_factory=list)
    result: CheckResult | None = None
    rest: Evidence | None = None
    """The end, after nothing more happened: the subtasks a motion stopped short of."""


@dataclass(frozen=True)
class Judged:
    """One subtask of an episode: its text and what the judge found wrong (nothing: accepted)."""

    text: str
    findings: tuple[Finding, ...]


@dataclass(frozen=True)
class Outcome:
    """An episode judged: expert (the checker passed) or wrong, and whether the judge agreed."""

    task: str
    expert: bool
    checker_kinds: frozenset[ProblemKind]
    judged: tuple[Judged, ...]

    @property
    def agreed(self) -> bool:
        """Expert: every subtask accepted. Wrong: a subtask rejected for a reason the checker
        gives too."""
        if self.expert:
            return bool(self.judged) and all(not j.findings for j in self.judged)
        kinds = {f.kind for j in self.judged for f in j.findings}
        return bool(kinds & self.checker_kinds)

    def describe(self) -> str:
        parts = [
            f"{j.text}: " + (" ".join(f.text for f in j.findings) or "accepted")
            for j in self.judged
        ]
        return "; ".join(parts)


class Harness:
    """An ``experts.SubtaskListener`` that collects each episode's subtask windows."""

    def __init__(self, *, checked: bool = True) -> None:
        self.episodes: list[Episode] = []
        self.checked = checked
        """False: the judge works without the task's checker (as on a scene that has none)."""
        self._current: Episode | None = None

    def begin(
        self, task: str, seed: int, robot: SimRobot, scene: SceneSpec, checker: TaskChecker
    ) -> None:
        judge = SimJudge(robot, scene, checker if self.checked else None)
        self._current = Episode(task, seed, scene, judge)

    def start(self, verb: str) -> None:
        episode = self._current
        assert episode is not None, "a subtask marker outside an episode"
        evidence = episode.judge.observe()
        if episode.verbs:
            episode.evidence.append(evidence)
        episode.verbs.append(verb)

    def end(self, result: CheckResult) -> None:
        episode = self._current
        assert episode is not None
        if episode.verbs:
            episode.evidence.append(episode.judge.observe())
        episode.rest = episode.judge.observe()
        episode.judge.close()
        episode.result = result
        self.episodes.append(episode)
        self._current = None


def judge_step(episode: Episode, index: int, step: Step) -> Judged:
    """The ``index``-th marked subtask of ``episode`` judged as ``step`` (past the last one: on
    the end, where the motion did nothing of it)."""
    evidence = episode.evidence[index] if index < len(episode.evidence) else episode.rest
    assert evidence is not None
    action, obj, target = step
    names = episode.judge._names(dict(evidence.window.start or evidence.poses))
    said = names.get(obj, obj)
    text = f"{action}({said})" + (f" TO ({names.get(target, target)})" if target else "")
    request = JudgeRequest(
        get_task(episode.task).instruction, text, "", "", parsed_subtask=parse_subtask(text)
    )
    return Judged(text, tuple(episode.judge.findings(request, evidence)))


def judge_episode(episode: Episode, steps: dict[str, Step] | None = None) -> Outcome:
    """Every marked subtask of ``episode`` judged as the row's subtask of its verb (or as
    ``steps`` says)."""
    assert episode.result is not None
    if steps is None:
        steps = SUBTASKS[episode.task](episode.task, episode.scene)
    judged = [judge_step(episode, k, steps[verb]) for k, verb in enumerate(episode.verbs)]
    order = list(steps)
    last = max((order.index(v) for v in episode.verbs), default=-1)
    judged += [  # the subtasks the motion stopped short of, as nothing done
        judge_step(episode, len(episode.evidence), steps[verb]) for verb in order[last + 1 :]
    ]
    return Outcome(
        episode.task,
        episode.result.success,
        frozenset(p.kind for p in episode.result.problems),
        tuple(judged),
    )


@contextmanager
def listening(harness: Harness) -> Iterator[Harness]:
    token = experts.LISTENER.set(harness)
    try:
        yield harness
    finally:
        experts.LISTENER.reset(token)


def row_calls(rows: set[str] | None = None) -> list[tuple[str, Callable[[], None]]]:
    """The row tests to run (those whose episodes are of ``rows``, all when None), as
    (name, call)."""
    calls: list[tuple[str, Callable[[], None]]] = []
    for module_name in MODULES:
        module = importlib.import_module(module_name)
        for name in dir(module):
            if not name.startswith("test_"):
                continue
            func = getattr(module, name)
            params = PARAMETRIZED.get((module_name, name), ())
            if params:
                calls += [
                    (f"{name}[{t}]", functools.partial(func, task=t))
                    for t in params
                    if rows is None or t in rows
                ]
                continue
            if func.__code__.co_argcount:
                continue
            body = inspect.getsource(func)
            if "episode(" not in body:
                continue
            if rows is not None and not any(f'"{r}"' in body for r in rows):
                continue
            calls.append((name, func))
    return calls


def run(rows: set[str] | None = None) -> tuple[list[Outcome], list[str]]:
    """Run the row tests under the judge; the outcomes, and the row tests that failed."""
    failed: list[str] = []
    harness = Harness()
    with listening(harness):
        for name, call in row_calls(rows):
            try:
                call()
            except AssertionError as error:
                failed.append(f"{name}: {error}")
    return [judge_episode(e) for e in harness.episodes if rows is None or e.task in rows], failed


def table(outcomes: list[Outcome]) -> str:
    """A markdown table, one line per Table I row that ran: the expert motions' subtasks the
    judge accepted (and which they were), and the wrong motions it rejected for a reason the
    checker gives too."""
    lines = [
        "| row | expert subtasks accepted | the expert's subtasks "
        "| wrong motions rejected for the checker's reason |",
        "|---|---|---|---|",
    ]
    for task in tasks():
        mine = [o for o in outcomes if o.task == task.name]
        if not mine:
            continue
        subtasks = [j for o in mine if o.expert for j in o.judged]
        accepted = sum(not j.findings for j in subtasks)
        wrong = [o for o in mine if not o.expert]
        lines.append(
            f"| {task.name} | {accepted}/{len(subtasks)} "
            f"| {', '.join(j.text for j in subtasks)} "
            f"| {sum(o.agreed for o in wrong)}/{len(wrong)} |"
        )
    return "\n".join(lines)
