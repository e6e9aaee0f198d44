"""``langmp run --resume DIR``: the stopped run's ``spec.json``, its paths made absolute, and
one transcript of every model call its earlier tries made, so only new calls reach a provider.
The run is prompted with the prompt set it was started with (``spec.json``)."""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import replace
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from langmp.agent.prompt_set import PromptSet
from langmp.agent.records import write_bytes_atomically
from langmp.agent.run_folder import RECORDED_TRANSCRIPT, SUMMARY_FILE
from langmp.config.run import SPEC_FILE, RunSpec
from langmp.errors import InvalidInputError
from langmp.models.transcript import read_events


def resume_spec(folder: Path) -> tuple[RunSpec, Path]:
    """The spec of the run in ``folder`` (to run again there, its paths made absolute) and the
    transcript that holds every model call its earlier tries made (``RECORDED_TRANSCRIPT``,
    brought up to date)."""
    spec_path, summary_path = folder / SPEC_FILE, folder / SUMMARY_FILE
    try:
        spec_text = spec_path.read_bytes()
        summary = json.loads(summary_path.read_text("utf-8"))
        recorded_spec = json.loads(spec_text)
    except (OSError, ValueError):
        raise InvalidInputError(
            f"--resume {str(folder)!r}: no langmp run folder with a recorded spec there "
            f"({SPEC_FILE} or {SUMMARY_FILE} missing or unreadable)"
        ) from None
    try:
        spec = RunSpec.from_json(spec_text)
    except ValidationError as error:
        raise InvalidInputError(
            f"--resume {str(folder)!r}: its {SPEC_FILE} is not a run's spec "
            f"({error.error_count()} fields wrong, first: {error.errors()[0]['loc']})"
        ) from None
    if summary.get("error") is None and summary.get("finished"):
        raise InvalidInputError(
            f"--resume {str(folder)!r}: that run finished; there is nothing to resume"
        )
    if not Path(spec.cwd).is_dir():
        raise InvalidInputError(
            f"--resume {str(folder)!r}: the run was started in {str(spec.cwd)!r}, which is "
            "gone; its relative paths cannot be resolved"
        )
    recorded, current = folder / RECORDED_TRANSCRIPT, folder / "transcript.jsonl"
    if current.is_file():
        merged = merge_recordings(
            list(read_events(recorded)) if recorded.is_file() else [], list(read_events(current))
        )
        text = "".join(json.dumps(e) + "\n" for e in merged)
        write_bytes_atomically(recorded, text.encode("utf-8"))
    spec = _with_recorded_prompts(spec, recorded_spec)
    resumed = replace(spec.resolved(), out=folder, overwrite=True, resume=True)
    return resumed, recorded


def _with_recorded_prompts(spec: RunSpec, recorded: Any) -> RunSpec:
    """``spec`` with the prompt set its run was prompted with: a ``spec.json`` written before
    prompt sets were numbered was prompted with set 2 (what the code then sent), not today's
    default."""
    policies = recorded.get("policies") if isinstance(recorded, dict) else None
    if not isinstance(policies, dict) or "prompts" in policies:
        return spec
    old = PromptSet.EXHAUSTED_APART
    return replace(
        spec,
        policies=replace(spec.policies, prompts=old),
        options=replace(spec.options, prompts=old),
    )


def merge_recordings(
    recorded: list[dict[str, Any]], current: list[dict[str, Any]]
) -> list[dict[str, Any]]:
    """Every answered model call of both transcripts, each as often as the more frequent of
    the two holds it: a resumed run replays the recording first, so its own transcript repeats
    the calls it replayed, then adds new ones (which may repeat an earlier request)."""

    def calls(events: list[dict[str, Any]]) -> list[tuple[str, list[dict[str, Any]]]]:
        requests: dict[tuple[object, object], dict[str, Any]] = {}
        pairs = []
        for event in events:
            key = (event.get("call_id"), event.get("request_hash"))
            if event.get("event") == "request":
                requests[key] = event
            elif event.get("event") == "response" and key in requests:
                pairs.append((str(key[1]), [requests.pop(key), event]))
        return pairs

    merged = calls(recorded)
    seen = Counter(h for h, _ in merged)
    for request_hash, pair in calls(current):
        if seen[request_hash] > 0:
            seen[request_hash] -= 1
        else:
            merged.append((request_hash, pair))
    return [event for _, pair in merged for event in pair]
