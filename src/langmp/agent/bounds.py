"""Algorithm 1's bounds over one task run, so that every run ends on its own.

``RunBounds`` counts what ``AgentConfig`` bounds (subtask slots, the generator's attempts, the
model requests recorded in the run's ``UsageTracker``, the exhaustions of each subtask) and
raises ``RunBoundError``, naming the option, before a run would exceed one.
"""

from __future__ import annotations

from collections import Counter

from langmp.agent.config import AgentConfig
from langmp.errors import RunBoundError
from langmp.models.usage import UsageTracker


class RunBounds:
    """The counts of one ``LMPAgent.run``; ``usage`` (None: no model requests are counted) is
    the run's tracker, whose earlier records (an earlier task of a chain) are not this run's."""

    def __init__(self, config: AgentConfig, usage: UsageTracker | None = None) -> None:
        self.config = config
        self._usage = usage
        self._requests_before = len(usage.records()) if usage is not None else 0
        self.attempts = 0
        self.exhaustions: Counter[str] = Counter()

    @property
    def model_requests(self) -> int:
        """Model calls made since the run began."""
        if self._usage is None:
            return 0
        return len(self._usage.records()) - self._requests_before

    def before_model_request(self) -> None:
        """Called before anything that may ask a model (a look, a policy request)."""
        limit = self.config.max_model_requests
        if self.model_requests >= limit:
            raise RunBoundError(
                "max_model_requests",
                f"stopped: the run made max_model_requests={limit} model requests, the most "
                "it may make; raise AgentConfig.max_model_requests to let it go on",
            )

    def before_slot(self, slots: int) -> None:
        """Called before subtask slot ``slots + 1`` begins."""
        limit = self.config.max_subtasks
        if slots >= limit:
            raise RunBoundError(
                "max_subtasks",
                f"stopped: the decomposer proposed a subtask after max_subtasks={limit} "
                "subtasks (accepted or exhausted) without saying done",
            )

    def before_attempt(self) -> None:
        """Called before the generator plans an attempt; counts it."""
        limit = self.config.max_attempts_total
        if self.attempts >= limit:
            raise RunBoundError(
                "max_attempts_total",
                f"stopped: the run used max_attempts_total={limit} attempts, over all its "
                "subtasks, before the decomposer said done",
            )
        self.attempts += 1

    def after_exhaustion(self, subtask: str) -> None:
        """Called when ``subtask`` is exhausted; the run may go on only up to the rule's count."""
        self.exhaustions[subtask] += 1
        limit = self.config.max_exhaustions_per_subtask
        if self.exhaustions[subtask] > limit:
            raise RunBoundError(
                "max_exhaustions_per_subtask",
                f"stopped: {subtask} was exhausted {self.exhaustions[subtask]} times (the run "
                f"goes on after at most max_exhaustions_per_subtask={limit} exhaustions of one "
                "subtask): the judge rejected every attempt at it each time",
            )
