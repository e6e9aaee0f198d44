"""One retry policy for every provider: per-attempt timeout, backoff with jitter, total budget.

The SDKs' own retries are switched off (``max_retries=0``, Gemini ``attempts=1``) so this is the
only place that decides. Retryable: ``TransientProviderError`` (429, 408, 409, 5xx, connection
errors) and ``ProviderTimeoutError``. A server's Retry-After is honoured when it fits the
remaining budget; otherwise the call fails at once rather than sleeping past its deadline.
Cancellation (``asyncio.CancelledError``) is never caught, so a cancelled call stops immediately.
"""

from __future__ import annotations

import asyncio
import email.utils
import math
import random
import time
from collections.abc import Awaitable, Callable, Mapping
from dataclasses import dataclass
from types import ModuleType
from typing import TypeVar

from langmp.errors import InvalidInputError, ModelError, ProviderError, ProviderTimeoutError

R = TypeVar("R")

RETRYABLE_STATUS: frozenset[int] = frozenset({408, 409, 429, 500, 502, 503, 504, 529})


class TransientProviderError(ProviderError):
    """A failure worth retrying; ``retry_after_s`` is the server's hint, if it gave one."""

    def __init__(
        self, message: str, *, status_code: int | None = None, retry_after_s: float | None = None
    ) -> None:
        super().__init__(message)
        self.status_code = status_code
        self.retry_after_s = retry_after_s


@dataclass(frozen=True)
class RetryPolicy:
    """Limits for one logical call (all its attempts and corrective rounds together).

    ``jitter`` is the fraction of each backoff that is randomised: delay = base * (1 - jitter *
    u), u uniform in [0, 1). ``max_attempts`` counts attempts per round trip, the first included.
    """

    max_attempts: int = 5
    request_timeout_s: float = 120.0
    total_timeout_s: float = 600.0
    initial_backoff_s: float = 0.5
    max_backoff_s: float = 20.0
    jitter: float = 0.5

    def __post_init__(self) -> None:
        if self.max_attempts < 1:
            raise InvalidInputError(f"max_attempts={self.max_attempts}; must be >= 1")
        for name in ("request_timeout_s", "total_timeout_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise InvalidInputError(f"{name}={value}; must be finite and > 0")
        if not 0 <= self.initial_backoff_s <= self.max_backoff_s:
            raise InvalidInputError(
                f"initial_backoff_s={self.initial_backoff_s}, max_backoff_s={self.max_backoff_s};"
                " need 0 <= initial <= max"
            )
        if not 0 <= self.jitter <= 1:
            raise InvalidInputError(f"jitter={self.jitter}; must be in [0, 1]")


def backoff_delay_s(
    policy: RetryPolicy, retry_index: int, retry_after_s: float | None, rng: random.Random
) -> float:
    """Delay before retry number ``retry_index`` (0 = first retry).

    Exponential with jitter; a server's Retry-After is a floor (it knows its own rate limits).
    """
    base = min(policy.max_backoff_s, policy.initial_backoff_s * (2.0**retry_index))
    delay = base * (1.0 - policy.jitter * rng.random())
    if retry_after_s is not None and math.isfinite(retry_after_s) and retry_after_s > 0:
        delay = max(delay, retry_after_s)
    return delay


def parse_retry_after_s(
    headers: Mapping[str, str] | None, now_unix_s: float | None = None
) -> float | None:
    """Seconds from ``retry-after-ms``, ``retry-after`` (seconds or HTTP date); None if absent."""
    if headers is None:
        return None
    lowered = {k.lower(): v for k, v in headers.items()}
    millis = lowered.get("retry-after-ms")
    if millis is not None:
        try:
            return max(0.0, float(millis) / 1000.0)
        except ValueError:
            pass
    value = lowered.get("retry-after")
    if value is None:
        return None
    try:
        return max(0.0, float(value))
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    now = time.time() if now_unix_s is None else now_unix_s
    return max(0.0, when.timestamp() - now)


class Deadline:
    """Monotonic time budget shared by all attempts of one call."""

    def __init__(self, total_s: float) -> None:
        self.total_s = total_s
        self._start = time.monotonic()

    def elapsed_s(self) -> float:
        return time.monotonic() - self._start

    def remaining_s(self) -> float:
        return self.total_s - self.elapsed_s()


AttemptHook = Callable[[int, BaseException, float | None], None]
"""Called after a failed attempt with (attempt number from 1, error, delay before next or None)."""


async def acall_with_retries(
    attempt: Callable[[float], Awaitable[R]],
    policy: RetryPolicy,
    deadline: Deadline,
    *,
    rng: random.Random,
    on_failure: AttemptHook | None = None,
) -> tuple[R, int]:
    """Run ``attempt(timeout_s)`` until it succeeds; return (result, attempts used).

    Each attempt is bounded by ``asyncio.wait_for`` as well as by the SDK's own timeout, so a
    server that trickles bytes cannot outlast the limit.
    """
    last: BaseException | None = None
    for number in range(1, policy.max_attempts + 1):
        remaining = deadline.remaining_s()
        if remaining <= 0:
            break
        timeout_s = min(policy.request_timeout_s, remaining)
        try:
            result = await asyncio.wait_for(attempt(timeout_s), timeout=timeout_s)
            return result, number
        except TimeoutError as exc:
            last = exc if isinstance(exc, ProviderTimeoutError) else _timeout(timeout_s)
            retry_after = None
        except TransientProviderError as exc:
            last, retry_after = exc, exc.retry_after_s
        delay = backoff_delay_s(policy, number - 1, retry_after, rng)
        will_retry = number < policy.max_attempts and delay < deadline.remaining_s()
        if on_failure is not None:
            on_failure(number, last, delay if will_retry else None)
        if not will_retry:
            break
        await asyncio.sleep(delay)
    raise _final_error(last, policy, deadline)


def _timeout(timeout_s: float) -> ProviderTimeoutError:
    return ProviderTimeoutError(f"no answer within {timeout_s:.3g} s (request_timeout_s)")


def _final_error(
    last: BaseException | None, policy: RetryPolicy, deadline: Deadline
) -> ProviderError | ProviderTimeoutError:
    spent = f"after {deadline.elapsed_s():.3g} s of total_timeout_s={policy.total_timeout_s:g}"
    if last is None or isinstance(last, TimeoutError):
        detail = str(last) if last is not None else "no time left for an attempt"
        return ProviderTimeoutError(
            f"provider timed out {spent} (max_attempts={policy.max_attempts}): {detail}; "
            "raise request_timeout_s / total_timeout_s if the model is just slow"
        )
    return ProviderError(
        f"provider kept failing {spent} (max_attempts={policy.max_attempts}): {last}"
    )


def stainless_sdk_error(
    exc: Exception, sdk: ModuleType, label: str, timeout_s: float, endpoint: str
) -> ModelError:
    """Our error for an exception of the openai or anthropic SDK (both generated by Stainless,
    with the same ``APITimeoutError``/``APIConnectionError``/``APIStatusError`` hierarchy).

    Timeouts, connection failures and retryable statuses become retryable errors; anything else,
    such as a 200 whose body is not JSON, is final.
    """
    if isinstance(exc, sdk.APITimeoutError):
        return ProviderTimeoutError(f"{label} gave no answer within {timeout_s:.3g} s")
    if isinstance(exc, sdk.APIConnectionError):
        return TransientProviderError(f"{label} connection failed ({endpoint}): {exc}")
    if isinstance(exc, sdk.APIStatusError):
        text = f"{label} HTTP {exc.status_code}: {exc.message}"
        if exc.status_code in RETRYABLE_STATUS:
            return TransientProviderError(
                text,
                status_code=exc.status_code,
                retry_after_s=parse_retry_after_s(exc.response.headers),
            )
        return ProviderError(text)
    return ProviderError(f"{label} failed: {exc!r}")
