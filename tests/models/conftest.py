"""Fixtures for the model-layer tests: a live scripted server and fast retry limits."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from vlm_servers import VLMServer

from langmp.models import RetryPolicy


@pytest.fixture
def server() -> Iterator[VLMServer]:
    with VLMServer() as running:
        yield running


@pytest.fixture
def fast_retry() -> RetryPolicy:
    """Real backoff logic, scaled down so the suite stays fast."""
    return RetryPolicy(
        max_attempts=4,
        request_timeout_s=3.0,
        total_timeout_s=8.0,
        initial_backoff_s=0.01,
        max_backoff_s=0.05,
        jitter=0.5,
    )


@pytest.fixture
def transcript_path(tmp_path: Path) -> Path:
    return tmp_path / "run" / "transcript.jsonl"
