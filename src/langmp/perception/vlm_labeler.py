"""The VLM labeler: a vision-language model names the objects and points at them, as the paper
does with Gemini Robotics-ER; a ``PointSegmenter`` turns each point into a mask.

Point convention (Gemini Robotics-ER's): ``point`` is ``[y, x]``, normalized to 0..1000 of the
image height and width, (0, 0) the top-left corner, y down, x right. It does not depend on the
resolution the image was sent at. The reply schema bounds both numbers to [0, 1000] and the list
to ``MAX_POINTED_OBJECTS``; the model layer sends violations back to the model and raises
``ReplyValidationError`` when they stay (malformed JSON, a missing field, a point outside
[0, 1000]).

What is skipped rather than raised, each reported in ``LabelingResult.skipped``:
- a label not in ``labels`` (when a vocabulary is given; labels compare lowercased, with
  whitespace collapsed and a leading "a", "an" or "the" dropped);
- a point on no object surface (table, background, or no depth there).
The detector's ``detect`` returns only the detections, so it plugs into ``perceive`` like any
other ``Detector``. The model reports no confidence, so every detection scores 1.0.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated, Final

import numpy as np
from pydantic import BaseModel, Field, StringConstraints

from langmp.camera import RGBDFrame
from langmp.errors import InvalidInputError
from langmp.models.base import ImagePart, ModelReply, ModelRequest, VisionLanguageModel
from langmp.perception.detector import Detection
from langmp.perception.point_segment import (
    DepthRegionSegmenter,
    PointSegmenter,
    normalized_yx_to_pixels,
)

MAX_POINTED_OBJECTS: Final = 40
PURPOSE: Final = "perception"

NormalizedCoordinate = Annotated[float, Field(ge=0.0, le=1000.0)]
Label = Annotated[str, StringConstraints(strip_whitespace=True, min_length=1, max_length=64)]


class PointedObject(BaseModel):
    """One object instance the model named, with a point on it: ``[y, x]`` in 0..1000."""

    label: Label
    point: list[NormalizedCoordinate] = Field(min_length=2, max_length=2)


class PointingReply(BaseModel):
    """The model's answer: every object instance it sees, one entry each."""

    objects: list[PointedObject] = Field(max_length=MAX_POINTED_OBJECTS)


SYSTEM_PROMPT: Final = (
    "You are the perception of a robot arm looking at a table. Point at every distinct object "
    "on the table, one entry per object instance (repeat a label for each instance). Do not "
    "point at the table, the robot or the background. Each point is [y, x], normalized to "
    "0-1000 of the image height and width, with [0, 0] the top-left corner; put it on the "
    "object's visible surface, near the middle of what you see of it. The label is a short "
    "lowercase name of the object."
)


def labeling_prompt(labels: Sequence[str]) -> str:
    """The user text: the vocabulary when there is one, and the reply format."""
    vocabulary = (
        "Use only these labels: " + ", ".join(labels) + "." if labels else "Name each object."
    )
    return (
        f"{vocabulary} Reply with one JSON object: "
        '{"objects": [{"label": "<label>", "point": [y, x]}, ...]}; '
        'an empty list when there is no object: {"objects": []}.'
    )


_ARTICLE = re.compile(r"^(a|an|the)\s+")


def normalize_label(text: str) -> str:
    """Lowercase, whitespace collapsed, a leading article dropped: "The  Red Can" -> "red can"."""
    collapsed = " ".join(text.lower().split())
    return _ARTICLE.sub("", collapsed)


@dataclass(frozen=True)
class SkippedPoint:
    """A pointed object that yielded no detection, and why."""

    label: str
    point_yx: tuple[float, float]
    reason: str


@dataclass(frozen=True)
class LabelingResult:
    """Detections, the points that gave none, and the model reply they came from."""

    detections: tuple[Detection, ...]
    skipped: tuple[SkippedPoint, ...]
    reply: ModelReply[PointingReply] = field(repr=False)


@dataclass(frozen=True)
class VLMLabelerDetector:
    """A ``Detector`` whose labels and points come from ``model`` and masks from ``segmenter``.

    ``labels``, when given, is the vocabulary the model is asked to use; labels outside it are
    skipped. The default segmenter grows depth regions from the points (no model weights
    needed); ``langmp.perception.open_vocab.SamPointSegmenter`` uses SAM instead.
    """

    model: VisionLanguageModel
    labels: tuple[str, ...] = ()
    segmenter: PointSegmenter = field(default_factory=DepthRegionSegmenter)
    system_prompt: str = SYSTEM_PROMPT
    temperature: float | None = 0.0

    def __post_init__(self) -> None:
        if any(not label.strip() for label in self.labels):
            raise InvalidInputError(f"labels must be non-empty strings, got {list(self.labels)}")
        object.__setattr__(self, "labels", tuple(normalize_label(label) for label in self.labels))

    def request(self, frame: RGBDFrame) -> ModelRequest[PointingReply]:
        """The model request for one frame: the RGB image and the labeling instruction."""
        return ModelRequest(
            system=self.system_prompt,
            user=(
                ImagePart(frame.rgb, label=f"Camera {frame.camera.name}:"),
                labeling_prompt(self.labels),
            ),
            output_schema=PointingReply,
            purpose=PURPOSE,
            temperature=self.temperature,
        )

    def label_frame(self, frame: RGBDFrame) -> LabelingResult:
        """Ask the model (blocking), then segment at its points."""
        return self.from_reply(frame, self.model.complete(self.request(frame)))

    async def alabel_frame(self, frame: RGBDFrame) -> LabelingResult:
        """The async twin of ``label_frame``."""
        return self.from_reply(frame, await self.model.acomplete(self.request(frame)))

    def detect(self, frame: RGBDFrame) -> list[Detection]:
        return list(self.label_frame(frame).detections)

    def from_reply(self, frame: RGBDFrame, reply: ModelReply[PointingReply]) -> LabelingResult:
        """Detections from a validated reply: vocabulary check, then one mask per point."""
        skipped: list[SkippedPoint] = []
        kept: list[tuple[str, tuple[float, float]]] = []
        vocabulary = set(self.labels)
        for pointed in reply.value.objects:
            label = normalize_label(pointed.label)
            point = (float(pointed.point[0]), float(pointed.point[1]))
            if vocabulary and label not in vocabulary:
                skipped.append(
                    SkippedPoint(
                        pointed.label,
                        point,
                        f"label {pointed.label!r} is not in the vocabulary "
                        f"({', '.join(self.labels)})",
                    )
                )
                continue
            kept.append((label, point))
        height_px, width_px = frame.depth_m.shape
        points_yx = np.array([point for _, point in kept], dtype=np.float64).reshape(-1, 2)
        uv = normalized_yx_to_pixels(points_yx, width_px, height_px)
        masks = self.segmenter.segment(frame, uv) if kept else []
        if len(masks) != len(kept):
            raise InvalidInputError(
                f"segmenter {type(self.segmenter).__name__} returned {len(masks)} masks for "
                f"{len(kept)} points; it must return one mask per point"
            )
        detections: list[Detection] = []
        for (label, point), (u, v), mask in zip(kept, uv, masks, strict=True):
            if not mask.any():
                skipped.append(
                    SkippedPoint(
                        label,
                        point,
                        f"no object surface at pixel (u {u:.0f}, v {v:.0f}): table, background "
                        "or no depth there",
                    )
                )
                continue
            detections.append(Detection(label=label, mask=mask))
        return LabelingResult(tuple(detections), tuple(skipped), reply)
