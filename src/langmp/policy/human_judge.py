"""The human judge of the paper: a person reads the subtask and types feedback, or nothing.

It reads from any text stream (the console by default), so the same code serves an interactive
run and a scripted one. A person who prefers files uses the model layer's manual provider with
the VLM judge instead (``--judge human:DIR``).
"""

from __future__ import annotations

import sys
from typing import TextIO

from rich.console import Console

from langmp.policy.calls import CallListener, PolicyCall, notify
from langmp.policy.judge import JudgeRequest, Verdict


class HumanJudge:
    """Asks on ``stream``; an empty line (or end of input) accepts the subtask."""

    def __init__(
        self,
        stream: TextIO | None = None,
        console: Console | None = None,
        *,
        on_call: CallListener | None = None,
    ) -> None:
        self.stream = stream if stream is not None else sys.stdin
        self.console = console or Console(stderr=True)
        self.on_call = on_call

    @property
    def name(self) -> str:
        return "human"

    def judge(self, request: JudgeRequest) -> Verdict:
        self.console.print(f"[bold]Judge[/bold] subtask {request.subtask} ({request.execution})")
        self.console.print(request.after_description)
        self.console.print("Feedback for a retry (empty line accepts): ", end="")
        line = self.stream.readline().strip()
        verdict = Verdict(success=not line, feedback=line or None)
        notify(
            self.on_call,
            PolicyCall("judge", self.name, "accepted" if verdict.success else f"feedback: {line}"),
        )
        return verdict
