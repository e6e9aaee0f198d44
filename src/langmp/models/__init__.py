"""Every model call in langmp goes through here: structured VLM calls to any provider.

    from langmp.models import ImagePart, ModelRequest, load_model

    model = load_model("openai:gpt-5.2", transcript="runs/x/transcript.jsonl")
    reply = model.complete(ModelRequest(system, ("Which object?", ImagePart(rgb)), MySchema))
    reply.value  # a validated MySchema; reply.latency_s, reply.input_tokens, reply.cost_usd

``await model.acomplete(...)`` is the async twin. Provider SDKs are optional extras, imported
only when their model string is used.
"""

from langmp.models.base import (
    CheckedReply,
    ImagePart,
    ModelReply,
    ModelRequest,
    TextPart,
    Tool,
    ToolCall,
    ToolResult,
    ToolSpec,
    VisionLanguageModel,
)
from langmp.models.images import ImageOptions
from langmp.models.model import StructuredModel
from langmp.models.registry import PROVIDERS, load_model, parse_model_string
from langmp.models.retry import RetryPolicy
from langmp.models.structured import ReplyLimits
from langmp.models.transcript import Transcript
from langmp.models.usage import UsageSummary, UsageTracker

__all__ = [
    "PROVIDERS",
    "CheckedReply",
    "ImageOptions",
    "ImagePart",
    "ModelReply",
    "ModelRequest",
    "ReplyLimits",
    "RetryPolicy",
    "StructuredModel",
    "TextPart",
    "Tool",
    "ToolCall",
    "ToolResult",
    "ToolSpec",
    "Transcript",
    "UsageSummary",
    "UsageTracker",
    "VisionLanguageModel",
    "load_model",
    "parse_model_string",
]
