"""One line per policy call, for the progress display and the run summary.

Every decomposer, generator and judge call (model-backed or rule-based) reports a ``PolicyCall``
to an optional listener, so the agent can show progress without knowing which policy it runs.
"""

from __future__ import annotations

from collections.abc import Callable
from contextvars import ContextVar
from dataclasses import dataclass, replace
from typing import Any

from langmp.models import ModelReply


@dataclass(frozen=True)
class PolicyCall:
    """What one call did: the role, who answered, a one-line summary, and its cost."""

    role: str
    source: str
    summary: str
    latency_s: float = 0.0
    input_tokens: int | None = None
    output_tokens: int | None = None
    corrections: int = 0
    cost_usd: float | None = None
    adapting: bool = False
    """Made by LMP-Adapt while a motion runs (a re-generation), not by a step of Algorithm 1:
    the console shows the adaptation's own lines instead."""

    def line(self) -> str:
        tokens = ""
        if self.input_tokens is not None or self.output_tokens is not None:
            tokens = f", {self.input_tokens or 0}+{self.output_tokens or 0} tokens"
        fixes = f", {self.corrections} corrections" if self.corrections else ""
        return f"{self.role} [{self.source}] {self.latency_s:.2f} s{tokens}{fixes}: {self.summary}"


CallListener = Callable[[PolicyCall], None]

ADAPTING: ContextVar[bool] = ContextVar("langmp_adapting", default=False)
"""Set by LMP-Adapt's request thread: the calls it makes are re-generations."""


def call_from_reply(role: str, reply: ModelReply[Any], summary: str) -> PolicyCall:
    """The call's line; the problems its corrected rounds had are kept, so a fix shows."""
    corrected = "".join(f" (corrected: {problems})" for problems in reply.rejected)
    return PolicyCall(
        role=role,
        source=f"{reply.provider}:{reply.model}",
        summary=summary + corrected,
        latency_s=reply.latency_s,
        input_tokens=reply.input_tokens,
        output_tokens=reply.output_tokens,
        corrections=reply.corrections,
        cost_usd=reply.cost_usd,
    )


def notify(listener: CallListener | None, call: PolicyCall) -> None:
    if listener is not None:
        listener(replace(call, adapting=True) if ADAPTING.get() else call)
