"""Model strings to ready models: ``provider:rest``, checked before any episode starts.

==============================  ============================================================
``openai:MODEL``                OpenAI; key ``OPENAI_API_KEY``
``openai-compatible:URL#MODEL`` any chat-completions server; key ``OPENAI_API_KEY`` if set,
                                else ``"EMPTY"`` (what vLLM, Ollama and llama.cpp accept)
``gemini:MODEL``                Google Gemini API; key ``GEMINI_API_KEY`` or ``GOOGLE_API_KEY``
``anthropic:MODEL``             Anthropic; key ``ANTHROPIC_API_KEY``
``replay:PATH``                 re-run a recorded transcript (``replay.py``)
``manual:DIR`` / ``manual:-``   a person answers through files in DIR, or on the console
==============================  ============================================================

A missing key raises ``MissingAPIKeyError``, a missing SDK ``MissingExtraError`` naming the extra,
an unknown provider ``UnknownNameError`` listing the known ones; all at construction.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from langmp.errors import InvalidInputError, MissingAPIKeyError, UnknownNameError
from langmp.models.base import Backend
from langmp.models.cache import ReplyCache
from langmp.models.images import ImageOptions
from langmp.models.model import StructuredModel
from langmp.models.retry import RetryPolicy
from langmp.models.structured import ReplyLimits
from langmp.models.transcript import Transcript
from langmp.models.usage import UsageTracker


@dataclass(frozen=True)
class ModelSpec:
    """A parsed model string."""

    provider: str
    model: str
    base_url: str | None = None


PROVIDERS: tuple[str, ...] = (
    "openai",
    "openai-compatible",
    "gemini",
    "anthropic",
    "replay",
    "manual",
)

KEY_VARIABLES: Mapping[str, tuple[str, ...]] = {
    "openai": ("OPENAI_API_KEY",),
    "gemini": ("GEMINI_API_KEY", "GOOGLE_API_KEY"),
    "anthropic": ("ANTHROPIC_API_KEY",),
}


def parse_model_string(text: str) -> ModelSpec:
    """Split ``provider:rest``; for ``openai-compatible`` split ``URL#MODEL``."""
    provider, sep, rest = text.partition(":")
    provider = provider.strip().lower()
    if not sep or not rest:
        raise InvalidInputError(
            f"model string {text!r} is not 'provider:model'; for example 'openai:gpt-5.2', "
            "'gemini:gemini-robotics-er-1.5-preview', "
            "'openai-compatible:http://localhost:8000/v1#qwen2.5-vl-7b'"
        )
    if provider not in PROVIDERS:
        raise UnknownNameError(
            f"unknown model provider {provider!r} in {text!r}; known providers: "
            + ", ".join(PROVIDERS)
        )
    if provider == "openai-compatible":
        url, hash_sign, model = rest.rpartition("#")
        if not hash_sign or not url or not model:
            raise InvalidInputError(
                f"model string {text!r} needs 'openai-compatible:BASE_URL#MODEL', for example "
                "'openai-compatible:http://localhost:8000/v1#qwen2.5-vl-7b'"
            )
        return ModelSpec(provider, model, url)
    return ModelSpec(provider, rest)


def api_key_for(provider: str, env: Mapping[str, str]) -> str:
    """The first non-empty key among the provider's variables, else ``MissingAPIKeyError``."""
    names = KEY_VARIABLES[provider]
    for name in names:
        value = env.get(name, "").strip()
        if value:
            return value
    raise MissingAPIKeyError(
        f"provider {provider!r} needs an API key; set {' or '.join(names)} in the environment "
        "(or pass api_key=...)"
    )


def load_model(
    model: str,
    *,
    transcript: Transcript | str | os.PathLike[str] | None = None,
    retry: RetryPolicy | None = None,
    max_corrections: int = 2,
    images: ImageOptions | None = None,
    cache_dir: str | os.PathLike[str] | None = None,
    usage: UsageTracker | None = None,
    api_key: str | None = None,
    base_url: str | None = None,
    env: Mapping[str, str] | None = None,
    seed: int | None = None,
    limits: ReplyLimits | None = None,
    **provider_options: Any,
) -> StructuredModel:
    """Build the model a string names.

    A ``transcript`` given as a path is opened here and closed with the model; pass a
    ``Transcript`` to share one between models. ``base_url`` overrides the provider's endpoint
    (tests, proxies); ``provider_options`` go to the backend (for example
    ``schema_mode="text"``, or ``timeout_s`` and ``poll_interval_s`` for ``manual``).

    Args:
        model: ``provider:model`` (``openai:``, ``gemini:``, ``anthropic:``,
            ``openai-compatible:URL#MODEL``, ``replay:FILE``, ``manual:DIR``).
        api_key: the provider's key; default the provider's environment variable in ``env``.

    Returns:
        A ``StructuredModel`` whose replies are validated against the caller's schema.

    Raises:
        InvalidInputError: a malformed model string; ``UnknownNameError``: an unknown
            provider; ``MissingAPIKeyError``: no key for a provider that needs one.
    """
    spec = parse_model_string(model)
    backend = make_backend(
        spec,
        api_key=api_key,
        base_url=base_url,
        env=os.environ if env is None else env,
        options=provider_options,
    )
    owns_transcript = isinstance(transcript, str | os.PathLike)
    if isinstance(transcript, str | os.PathLike):
        transcript = Transcript(transcript)
    if retry is None and spec.provider == "manual":
        # The person's own wait limit governs; the outer bound only backs it up.
        wait_s = float(provider_options.get("timeout_s", 3600.0)) + 1.0
        rounds = max_corrections + 1
        retry = RetryPolicy(
            max_attempts=1, request_timeout_s=wait_s, total_timeout_s=wait_s * rounds
        )
    return StructuredModel(
        backend,
        retry=retry,
        max_corrections=max_corrections,
        images=images,
        transcript=transcript,
        cache=ReplyCache(cache_dir) if cache_dir is not None else None,
        usage=usage,
        seed=seed,
        owns_transcript=owns_transcript,
        limits=limits,
    )


def make_backend(
    spec: ModelSpec,
    *,
    api_key: str | None,
    base_url: str | None,
    env: Mapping[str, str],
    options: Mapping[str, Any],
) -> Backend:
    """The backend for a parsed spec; imports each SDK only when its provider is used."""
    factory = _FACTORIES[spec.provider]
    return factory(spec, api_key, base_url, env, dict(options))


def _openai(
    spec: ModelSpec, key: str | None, url: str | None, env: Mapping[str, str], opts: dict[str, Any]
) -> Backend:
    key = key or api_key_for("openai", env)
    from langmp.models.openai_compatible import OpenAICompatibleBackend

    opts.setdefault("token_limit_field", "max_completion_tokens")
    return OpenAICompatibleBackend(spec.model, api_key=key, base_url=url, provider="openai", **opts)


def _openai_compatible(
    spec: ModelSpec, key: str | None, url: str | None, env: Mapping[str, str], opts: dict[str, Any]
) -> Backend:
    key = key or env.get("OPENAI_API_KEY", "").strip() or "EMPTY"
    from langmp.models.openai_compatible import OpenAICompatibleBackend

    return OpenAICompatibleBackend(spec.model, api_key=key, base_url=url or spec.base_url, **opts)


def _gemini(
    spec: ModelSpec, key: str | None, url: str | None, env: Mapping[str, str], opts: dict[str, Any]
) -> Backend:
    key = key or api_key_for("gemini", env)
    from langmp.models.gemini import GeminiBackend

    return GeminiBackend(spec.model, api_key=key, base_url=url, **opts)


def _anthropic(
    spec: ModelSpec, key: str | None, url: str | None, env: Mapping[str, str], opts: dict[str, Any]
) -> Backend:
    key = key or api_key_for("anthropic", env)
    from langmp.models.anthropic import AnthropicBackend

    return AnthropicBackend(spec.model, api_key=key, base_url=url, **opts)


def _replay(
    spec: ModelSpec, key: str | None, url: str | None, env: Mapping[str, str], opts: dict[str, Any]
) -> Backend:
    from langmp.models.replay import ReplayBackend

    return ReplayBackend(Path(spec.model), **opts)


def _manual(
    spec: ModelSpec, key: str | None, url: str | None, env: Mapping[str, str], opts: dict[str, Any]
) -> Backend:
    from langmp.models.manual import ConsoleBackend, ManualBackend

    if spec.model == "-":
        return ConsoleBackend(**opts)
    return ManualBackend(Path(spec.model), **opts)


_FACTORIES: Mapping[
    str,
    Callable[[ModelSpec, str | None, str | None, Mapping[str, str], dict[str, Any]], Backend],
] = {
    "openai": _openai,
    "openai-compatible": _openai_compatible,
    "gemini": _gemini,
    "anthropic": _anthropic,
    "replay": _replay,
    "manual": _manual,
}
