"""Per-run usage: calls, tokens, latency percentiles, and cost where the price is known.

Prices are list prices in USD per million tokens (text input / output, standard tier) as
published by the providers; they change, so pass your own table to ``UsageTracker(prices=...)``.
A model matches a price key exactly or as a dated snapshot (``key-2025...``); anything else has
unknown cost (None), never a guessed one.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Price:
    """USD per million input and output tokens."""

    input_usd_per_mtok: float
    output_usd_per_mtok: float


KNOWN_PRICES: Mapping[str, Price] = {
    "gpt-4o": Price(2.50, 10.00),
    "gpt-4o-mini": Price(0.15, 0.60),
    "gpt-4.1": Price(2.00, 8.00),
    "gpt-4.1-mini": Price(0.40, 1.60),
    "gpt-4.1-nano": Price(0.10, 0.40),
    "gpt-5": Price(1.25, 10.00),
    "gpt-5-mini": Price(0.25, 2.00),
    "gpt-5-nano": Price(0.05, 0.40),
    "gemini-2.5-pro": Price(1.25, 10.00),
    "gemini-2.5-flash": Price(0.30, 2.50),
    "gemini-2.5-flash-lite": Price(0.10, 0.40),
    "claude-opus-4-1": Price(15.00, 75.00),
    "claude-sonnet-4": Price(3.00, 15.00),
    "claude-sonnet-4-5": Price(3.00, 15.00),
    "claude-haiku-4-5": Price(1.00, 5.00),
    "claude-3-5-haiku": Price(0.80, 4.00),
}


def price_for(model: str, prices: Mapping[str, Price]) -> Price | None:
    """The price of ``model`` (exact key or dated snapshot of a key), else None."""
    name = model.removeprefix("models/")
    if name in prices:
        return prices[name]
    for key, price in prices.items():
        if name.startswith(key + "-20"):
            return price
    return None


def cost_usd(
    model: str, input_tokens: int | None, output_tokens: int | None, prices: Mapping[str, Price]
) -> float | None:
    price = price_for(model, prices)
    if price is None or input_tokens is None or output_tokens is None:
        return None
    return (
        input_tokens * price.input_usd_per_mtok + output_tokens * price.output_usd_per_mtok
    ) / 1e6


@dataclass(frozen=True)
class CallRecord:
    """One logical call (all its attempts): what ``UsageTracker`` aggregates."""

    provider: str
    model: str
    purpose: str
    ok: bool
    latency_s: float
    attempts: int
    input_tokens: int | None
    output_tokens: int | None
    cost_usd: float | None
    cached: bool = False


@dataclass(frozen=True)
class UsageSummary:
    """Totals over a run. Latency percentiles are over all calls, failed ones included."""

    calls: int
    failed_calls: int
    cached_calls: int
    attempts: int
    input_tokens: int
    output_tokens: int
    latency_p50_s: float
    latency_p90_s: float
    latency_p99_s: float
    latency_max_s: float
    cost_usd: float
    calls_without_cost: int

    def describe(self) -> str:
        cost = f"${self.cost_usd:.4f}"
        if self.calls_without_cost:
            cost += f" (+{self.calls_without_cost} calls of unknown price)"
        return (
            f"{self.calls} calls ({self.failed_calls} failed, {self.cached_calls} cached, "
            f"{self.attempts} attempts), tokens in/out {self.input_tokens}/{self.output_tokens}, "
            f"latency p50/p90/p99 {self.latency_p50_s:.3f}/{self.latency_p90_s:.3f}/"
            f"{self.latency_p99_s:.3f} s, cost {cost}"
        )


class UsageTracker:
    """Thread-safe accumulator; share one between the models of a run to get run totals."""

    def __init__(self, prices: Mapping[str, Price] = KNOWN_PRICES) -> None:
        self.prices = prices
        self._records: list[CallRecord] = []
        self._lock = threading.Lock()

    def cost_usd(
        self, model: str, input_tokens: int | None, output_tokens: int | None
    ) -> float | None:
        return cost_usd(model, input_tokens, output_tokens, self.prices)

    def record(self, record: CallRecord) -> None:
        with self._lock:
            self._records.append(record)

    def records(self) -> tuple[CallRecord, ...]:
        with self._lock:
            return tuple(self._records)

    def summary(self, purpose: str | None = None) -> UsageSummary:
        """Totals over all calls, or only those tagged ``purpose``."""
        rows = [r for r in self.records() if purpose is None or r.purpose == purpose]
        latencies = np.array([r.latency_s for r in rows], dtype=np.float64)
        pct = np.percentile(latencies, [50, 90, 99]) if rows else np.zeros(3)
        return UsageSummary(
            calls=len(rows),
            failed_calls=sum(not r.ok for r in rows),
            cached_calls=sum(r.cached for r in rows),
            attempts=sum(r.attempts for r in rows),
            input_tokens=sum(r.input_tokens or 0 for r in rows),
            output_tokens=sum(r.output_tokens or 0 for r in rows),
            latency_p50_s=float(pct[0]),
            latency_p90_s=float(pct[1]),
            latency_p99_s=float(pct[2]),
            latency_max_s=float(latencies.max()) if rows else 0.0,
            cost_usd=sum(r.cost_usd or 0.0 for r in rows),
            calls_without_cost=sum(r.cost_usd is None and not r.cached for r in rows),
        )
