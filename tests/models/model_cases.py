"""Shared test inputs: a bounded schema, a good answer, and a model factory per provider."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, Field
from vlm_servers import VLMServer

from langmp.models import StructuredModel, load_model

PROVIDER_KINDS = ("openai", "gemini", "anthropic")


class Grasp(BaseModel):
    """A small schema with bounds, like the generator's DMP parameters."""

    object_name: str
    height_m: float = Field(ge=0.0, le=0.5)
    weights: list[float] = Field(min_length=3, max_length=3)


GOOD = '{"object_name": "red_cube", "height_m": 0.12, "weights": [0.1, -0.2, 0.3]}'


def make_model(kind: str, server: VLMServer, **kwargs: Any) -> StructuredModel:
    """A model of provider ``kind`` whose real SDK talks to ``server``."""
    if kind == "openai":
        return load_model(f"openai-compatible:{server.url}/v1#test-vlm", **kwargs)
    if kind == "gemini":
        return load_model("gemini:gemini-test", base_url=server.url, api_key="k-test", **kwargs)
    if kind == "anthropic":
        return load_model("anthropic:claude-test", base_url=server.url, api_key="k-test", **kwargs)
    raise AssertionError(kind)
