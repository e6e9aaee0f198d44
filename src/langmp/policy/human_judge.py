"""The human judge of the paper: a person reads the subtask and types feedback, or nothing.

It reads from any text stream (the console by default), so the same code serves an interactive
run and a scripted one. The pictures (before, after, frames during the motion and the path's
trace) are written as PNG files, whose paths it prints. A person who prefers files uses the
model layer's manual provider with the VLM judge instead (``--judge human:DIR``).
"""

from __future__ import annotations

import re
import sys
import tempfile
from pathlib import Path
from typing import TextIO

from PIL import Image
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
        image_dir: str | Path | None = None,
    ) -> None:
        """``image_dir``: where the pictures to look at are written (a new temporary folder
        when None)."""
        self.stream = stream if stream is not None else sys.stdin
        self.console = console or Console(stderr=True)
        self.on_call = on_call
        self.image_dir = Path(image_dir) if image_dir is not None else None
        self._count = 0

    @property
    def name(self) -> str:
        return "human"

    def judge(self, request: JudgeRequest) -> Verdict:
        self.console.print(f"[bold]Judge[/bold] subtask {request.subtask} ({request.execution})")
        self.console.print(request.after_description)
        for path in self._save_images(request):
            self.console.print(f"  {path}")
        self.console.print("Feedback for a retry (empty line accepts): ", end="")
        line = self.stream.readline().strip()
        verdict = Verdict(success=not line, feedback=line or None)
        notify(self.on_call, PolicyCall("judge", self.name, verdict.summary))
        return verdict

    def _save_images(self, request: JudgeRequest) -> list[Path]:
        """Before, after, the key frames and the trace as PNG files a person can open."""
        if self.image_dir is None:
            self.image_dir = Path(tempfile.mkdtemp(prefix="langmp-judge-"))
        self._count += 1
        folder = self.image_dir / f"{self._count:04d}-{_slug(request.subtask)}"
        named = [("before", request.before_image), ("after", request.after_image)]
        named += [(f"during-{i + 1}", f) for i, f in enumerate(request.motion.key_frames)]
        named.append(("trace", request.motion.trace))
        saved = []
        for name, image in named:
            if image is not None:
                folder.mkdir(parents=True, exist_ok=True)
                path = folder / f"{name}.png"
                Image.fromarray(image).save(path)
                saved.append(path)
        return saved


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-")[:48] or "subtask"
