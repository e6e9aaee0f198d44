"""One ``langmp run`` as a typed spec, and its ``spec.json``: what ``--resume`` reads back.

Paths in a spec are as the user gave them, relative to ``cwd``; ``resolved`` makes them
absolute, so a resumed run needs no change of directory.
"""

from __future__ import annotations

import math
import unicodedata
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Final

from pydantic import TypeAdapter

from langmp.config.options import MethodOptions
from langmp.config.spec import DetectorSpec, JudgeSpec, PolicySource, PolicySpec
from langmp.errors import InvalidInputError

SPEC_FILE: Final = "spec.json"
MAX_INSTRUCTION_CHARS: Final = 2000
"""Longer instructions are refused: no task needs more, and every prompt repeats it."""
MAX_SEED: Final = 2**32 - 1
"""Seeds are NumPy's 32-bit range, so a seed names the same scene everywhere."""
MAX_VIDEO_FPS: Final = 120.0


def validate_instruction(text: str) -> str:
    """The instruction, stripped; refused if empty, too long, or holding control characters."""
    stripped = text.strip()
    if not stripped:
        raise InvalidInputError("the instruction is empty; say what the robot should do")
    if len(stripped) > MAX_INSTRUCTION_CHARS:
        raise InvalidInputError(
            f"the instruction has {len(stripped)} characters; at most {MAX_INSTRUCTION_CHARS} "
            "are accepted"
        )
    controls = sorted({c for c in stripped if unicodedata.category(c) in ("Cc", "Cf")})
    if controls:
        shown = ", ".join(f"U+{ord(c):04X}" for c in controls[:5])
        raise InvalidInputError(
            f"the instruction holds control characters ({shown}); write it as plain text on "
            "one line"
        )
    return stripped


def validate_seed(seed: int) -> int:
    if not 0 <= seed <= MAX_SEED:
        raise InvalidInputError(f"--seed must be an integer in 0..{MAX_SEED}, got {seed}")
    return seed


def validate_fps(fps: float) -> float:
    if not (math.isfinite(fps) and 0 < fps <= MAX_VIDEO_FPS):
        raise InvalidInputError(f"--fps must be a number in (0, {MAX_VIDEO_FPS:g}], got {fps}")
    return fps


@dataclass(frozen=True)
class RunSpec:
    """One ``langmp run``, validated. ``task`` names a suite task (its instruction and scene are
    the run's), None for a free instruction. ``method`` is the registered method whose loop runs
    the ``policies`` (``langmp.methods``), with its ``options``. ``video_fps`` None: no video.
    ``robot`` is a ``module:factory`` string (``langmp.run.robots``), None for the built-in
    simulator. ``cwd`` is where relative paths in it are from."""

    instruction: str
    scene: str
    seed: int
    policies: PolicySpec
    out: Path
    overwrite: bool = False
    video_fps: float | None = 12.0
    robot: str | None = None
    resume: bool = False
    plots: bool = True
    task: str | None = None
    method: str = "lmp"
    options: MethodOptions = field(default_factory=MethodOptions)
    randomize: bool = False
    command: tuple[str, ...] = ()
    """The ``langmp`` arguments the run was started with (recorded, never re-parsed)."""
    cwd: Path = field(default_factory=Path.cwd)

    def to_json(self) -> str:
        return _ADAPTER.dump_json(self, indent=2).decode("utf-8") + "\n"

    @classmethod
    def from_json(cls, text: str | bytes) -> RunSpec:
        return _ADAPTER.validate_json(text)

    def resolved(self) -> RunSpec:
        """This spec with its relative paths (``--out``, a scene file, ``replay:`` and
        ``manual:`` models) made absolute against ``cwd``."""
        base = Path(self.cwd)
        scene = str(base / self.scene) if (base / self.scene).is_file() else self.scene
        policies = self.policies
        return replace(
            self,
            out=base / self.out,
            scene=scene,
            policies=replace(
                policies,
                decomposer=_source(policies.decomposer, base),
                generator=_source(policies.generator, base) or policies.generator,
                judge=_judge(policies.judge, base),
                detector=_detector(policies.detector, base),
            ),
            options=replace(
                self.options,
                model=_model(self.options.model, base),
                judge=_judge(self.options.judge, base),
            ),
            cwd=base,
        )


_ADAPTER: Final = TypeAdapter(RunSpec)
_FILE_PROVIDERS: Final = ("replay:", "manual:")


def _model(model: str | None, base: Path) -> str | None:
    if model is None or not model.startswith(_FILE_PROVIDERS):
        return model
    provider, _, path = model.partition(":")
    if path == "-" or Path(path).is_absolute():
        return model
    return f"{provider}:{base / path}"


def _source(source: PolicySource | None, base: Path) -> PolicySource | None:
    return None if source is None else replace(source, model=_model(source.model, base))


def _judge(judge: JudgeSpec, base: Path) -> JudgeSpec:
    return replace(judge, model=_model(judge.model, base))


def _detector(detector: DetectorSpec, base: Path) -> DetectorSpec:
    return replace(detector, model=_model(detector.model, base))
