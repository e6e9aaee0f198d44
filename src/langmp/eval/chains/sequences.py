"""Drawing 5-task chains from a seed, as CALVIN's ``multistep_sequences`` does: a start state,
then five distinct tasks, each allowed by the state the previous ones leave, no two of one
category; and S1..S5, the fraction of chains whose first k tasks all succeeded.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np

from langmp.errors import InvalidInputError
from langmp.tasks.desk import DESK_TASKS, DeskState, DeskTask

CHAIN_LENGTH: Final = 5
PAPER_S: Final = (1.0, 0.857, 0.714, 0.428, 0.428)
"""The paper's Long-Horizon Benchmark: S1..S5 of GPT-5.2 LMP, zero-shot on CALVIN's
environment D (PyBullet), over its chains."""


@dataclass(frozen=True)
class Chain:
    """One chain: its seed (which also draws the blocks' poses), its start state and its tasks
    with the state each one leaves."""

    seed: int
    start: DeskState
    tasks: tuple[DeskTask, ...]
    states: tuple[DeskState, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.tasks)


def start_state(rng: np.random.Generator) -> DeskState:
    """CALVIN draws the drawer, the door and both lights' start states at random; the blocks
    start on the table (the desk has no shelf behind the door for them)."""
    drawer, door, led, bulb = (bool(v) for v in rng.integers(0, 2, size=4))
    return DeskState(drawer_open=drawer, door_left=door, led_on=led, bulb_on=bulb)


def _extend(
    state: DeskState, done: tuple[DeskTask, ...], rng: np.random.Generator, length: int
) -> tuple[tuple[DeskTask, ...], tuple[DeskState, ...]] | None:
    """A random valid continuation of ``done`` to ``length`` tasks (depth first), or None."""
    if len(done) == length:
        return (), ()
    used = {t.category for t in done}
    for index in rng.permutation(len(DESK_TASKS)):
        task = DESK_TASKS[int(index)]
        if task.category in used:
            continue
        after = task.next_state(state)
        if after is None:
            continue
        rest = _extend(after, (*done, task), rng, length)
        if rest is not None:
            return (task, *rest[0]), (after, *rest[1])
    return None


def draw_chain(seed: int, length: int = CHAIN_LENGTH) -> Chain:
    """The chain of ``seed``: the same seed always gives the same chain."""
    rng = np.random.default_rng(np.random.SeedSequence((seed, 15)))
    for _ in range(100):
        start = start_state(rng)
        found = _extend(start, (), rng, length)
        if found is not None:
            return Chain(seed, start, found[0], found[1])
    raise InvalidInputError(f"no valid {length}-task chain for seed {seed}")  # pragma: no cover


def success_rates(completed: Sequence[int], length: int = CHAIN_LENGTH) -> tuple[float, ...]:
    """S1..S_length: the fraction of chains whose first k tasks all succeeded, from how many
    tasks each chain completed in a row (a chain stops at its first failure)."""
    if not completed:
        raise InvalidInputError("no chains to measure")
    n = len(completed)
    return tuple(sum(1 for c in completed if c >= k) / n for k in range(1, length + 1))
