"""Open-vocabulary detector adapter: OWLv2 boxes from text queries, SAM masks inside the boxes.

Optional extra (``torch`` and ``transformers``). Weights load from a local folder or the user's
Hugging Face cache only, never from the network at run time: when they are missing the error says
how to fetch them once. Without a segmenter, each mask is the detection's filled box.
``SamPointSegmenter`` prompts SAM with points instead (for the VLM labeler).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from langmp.camera import RGBDFrame
from langmp.errors import InvalidInputError, MissingExtraError, MissingWeightsError
from langmp.perception.detector import Detection

DEFAULT_DETECTOR: Final = "google/owlv2-base-patch16-ensemble"
DEFAULT_SEGMENTER: Final = "facebook/sam-vit-base"
EXTRA_HINT: Final = "pip install 'langmp[vision]'"


def _backend() -> tuple[ModuleType, ModuleType]:
    """Import torch and transformers, or say how to install them."""
    try:
        torch = importlib.import_module("torch")
        transformers = importlib.import_module("transformers")
    except ImportError as error:
        raise MissingExtraError(
            f"the open-vocabulary detector needs torch and transformers ({error.name} is "
            f"missing); install them with: {EXTRA_HINT}"
        ) from error
    return torch, transformers


def _load(cls: Any, path: str, what: str) -> Any:
    try:
        return cls.from_pretrained(path, local_files_only=True)
    except OSError as error:
        raise MissingWeightsError(
            f"{what} weights {path!r} are not in that folder nor in the local Hugging Face cache "
            f"(~/.cache/huggingface, or $HF_HOME); download them once with "
            f"`huggingface-cli download {path}` on a machine with internet, or pass the path of a "
            f"folder holding config.json and the weights"
        ) from error


def sam_masks(
    segmenter: Any, processor: Any, rgb: NDArray[np.uint8], prompt_kind: str, prompts: Any
) -> list[NDArray[np.bool_]]:
    """One SAM mask per prompt; ``prompt_kind`` is ``"input_boxes"`` or ``"input_points"``."""
    torch, _ = _backend()
    inputs = processor(images=rgb, return_tensors="pt", **{prompt_kind: prompts})
    with torch.no_grad():
        outputs = segmenter(
            pixel_values=inputs["pixel_values"],
            multimask_output=False,
            **{prompt_kind: inputs[prompt_kind]},
        )
    masks = processor.post_process_masks(
        outputs.pred_masks, inputs["original_sizes"], inputs["reshaped_input_sizes"]
    )[0]
    return [np.asarray(m[0].cpu().numpy(), dtype=bool) for m in masks]


def box_iou(box: NDArray[np.float64], boxes: NDArray[np.float64]) -> NDArray[np.float64]:
    """IoU of one (x0, y0, x1, y1) box against many (K, 4)."""
    x0 = np.maximum(box[0], boxes[:, 0])
    y0 = np.maximum(box[1], boxes[:, 1])
    x1 = np.minimum(box[2], boxes[:, 2])
    y1 = np.minimum(box[3], boxes[:, 3])
    inter = np.clip(x1 - x0, 0, None) * np.clip(y1 - y0, 0, None)
    area = (box[2] - box[0]) * (box[3] - box[1])
    areas = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    return np.asarray(inter / np.maximum(area + areas - inter, 1e-12))


def non_max_suppression(
    boxes: NDArray[np.float64], scores: NDArray[np.float64], iou_threshold: float
) -> list[int]:
    """Indices of boxes kept by greedy NMS, best score first."""
    order = list(np.argsort(-scores, kind="stable"))
    keep: list[int] = []
    while order:
        best = int(order.pop(0))
        keep.append(best)
        if order:
            overlaps = box_iou(boxes[best], boxes[np.array(order)])
            order = [i for i, o in zip(order, overlaps, strict=True) if o <= iou_threshold]
    return keep


def box_mask(box: NDArray[np.float64], height_px: int, width_px: int) -> NDArray[np.bool_]:
    """A filled (H, W) mask of the pixels whose centers lie in the box."""
    mask = np.zeros((height_px, width_px), dtype=bool)
    u0, v0 = max(int(np.ceil(box[0] - 0.5)), 0), max(int(np.ceil(box[1] - 0.5)), 0)
    u1, v1 = (
        min(int(np.floor(box[2] - 0.5)), width_px - 1),
        min(int(np.floor(box[3] - 0.5)), height_px - 1),
    )
    if u1 >= u0 and v1 >= v0:
        mask[v0 : v1 + 1, u0 : u1 + 1] = True
    return mask


@dataclass
class OpenVocabularyDetector:
    """Finds the objects named in ``labels`` with OWLv2, segments them with SAM when given.

    ``detector``/``detector_processor`` are a transformers ``Owlv2ForObjectDetection`` and its
    ``Owlv2Processor``; ``segmenter``/``segmenter_processor`` a ``SamModel`` and ``SamProcessor``.
    """

    labels: Sequence[str]
    detector: Any
    detector_processor: Any
    segmenter: Any = None
    segmenter_processor: Any = None
    score_threshold: float = 0.1
    nms_iou: float = 0.5
    max_per_label: int = 4

    def __post_init__(self) -> None:
        if not self.labels or any(not label.strip() for label in self.labels):
            raise InvalidInputError(f"labels must be non-empty strings, got {list(self.labels)}")
        if (self.segmenter is None) != (self.segmenter_processor is None):
            raise InvalidInputError("give both segmenter and segmenter_processor, or neither")

    @classmethod
    def from_pretrained(
        cls,
        labels: Sequence[str],
        detector_path: str = DEFAULT_DETECTOR,
        segmenter_path: str | None = DEFAULT_SEGMENTER,
        **options: Any,
    ) -> OpenVocabularyDetector:
        """Load OWLv2 (and SAM unless ``segmenter_path`` is None) from a folder or the cache."""
        _, transformers = _backend()
        detector = _load(transformers.Owlv2ForObjectDetection, detector_path, "OWLv2")
        processor = _load(transformers.Owlv2Processor, detector_path, "OWLv2 processor")
        segmenter = segmenter_processor = None
        if segmenter_path is not None:
            segmenter = _load(transformers.SamModel, segmenter_path, "SAM")
            segmenter_processor = _load(transformers.SamProcessor, segmenter_path, "SAM processor")
        return cls(
            labels,
            detector.eval(),
            processor,
            segmenter and segmenter.eval(),
            segmenter_processor,
            **options,
        )

    def _boxes(
        self, rgb: NDArray[np.uint8]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
        torch, _ = _backend()
        queries = [f"a photo of a {label}" for label in self.labels]
        inputs = self.detector_processor(text=[queries], images=rgb, return_tensors="pt")
        with torch.no_grad():
            outputs = self.detector(**inputs)
        # OWLv2 pads the image to a square; scaling to (side, side) maps boxes back to pixels.
        side = max(rgb.shape[0], rgb.shape[1])
        result = self.detector_processor.post_process_grounded_object_detection(
            outputs, threshold=self.score_threshold, target_sizes=[(side, side)]
        )[0]
        return (
            result["boxes"].detach().cpu().numpy().astype(np.float64),
            result["scores"].detach().cpu().numpy().astype(np.float64),
            result["labels"].detach().cpu().numpy().astype(np.int64),
        )

    def _masks(self, rgb: NDArray[np.uint8], boxes: NDArray[np.float64]) -> list[NDArray[np.bool_]]:
        h, w = rgb.shape[:2]
        if self.segmenter is None or boxes.shape[0] == 0:
            return [box_mask(box, h, w) for box in boxes]
        return sam_masks(
            self.segmenter, self.segmenter_processor, rgb, "input_boxes", [boxes.tolist()]
        )

    def detect(self, frame: RGBDFrame) -> list[Detection]:
        h, w = frame.rgb.shape[:2]
        boxes, scores, label_ids = self._boxes(frame.rgb)
        boxes = np.clip(boxes, 0.0, [w, h, w, h])
        valid = (boxes[:, 2] > boxes[:, 0]) & (boxes[:, 3] > boxes[:, 1])
        boxes, scores, label_ids = boxes[valid], scores[valid], label_ids[valid]
        kept: list[int] = []
        for label_id in range(len(self.labels)):
            same = np.flatnonzero(label_ids == label_id)
            best = non_max_suppression(boxes[same], scores[same], self.nms_iou)
            kept.extend(int(same[i]) for i in best[: self.max_per_label])
        kept.sort(key=lambda i: (-scores[i], i))
        masks = self._masks(frame.rgb, boxes[kept])
        return [
            Detection(self.labels[int(label_ids[i])], mask, float(np.clip(scores[i], 0.0, 1.0)))
            for i, mask in zip(kept, masks, strict=True)
        ]


@dataclass
class SamPointSegmenter:
    """A ``PointSegmenter`` (see ``point_segment``) that prompts SAM with one point per object.

    ``segmenter``/``segmenter_processor`` are a transformers ``SamModel`` and ``SamProcessor``;
    points are continuous pixel coordinates (u, v) of the full-resolution frame.
    """

    segmenter: Any
    segmenter_processor: Any

    @classmethod
    def from_pretrained(cls, segmenter_path: str = DEFAULT_SEGMENTER) -> SamPointSegmenter:
        """Load SAM from a folder or the local Hugging Face cache (never the network)."""
        _, transformers = _backend()
        segmenter = _load(transformers.SamModel, segmenter_path, "SAM")
        processor = _load(transformers.SamProcessor, segmenter_path, "SAM processor")
        return cls(segmenter.eval(), processor)

    def segment(
        self, frame: RGBDFrame, points_uv_px: NDArray[np.float64]
    ) -> list[NDArray[np.bool_]]:
        uv = np.asarray(points_uv_px, dtype=np.float64).reshape(-1, 2)
        if uv.shape[0] == 0:
            return []
        # One point batch per object, one positive point each: shape (1 image, K, 1, 2).
        prompts = [[[[float(u), float(v)]] for u, v in uv]]
        return sam_masks(
            self.segmenter, self.segmenter_processor, frame.rgb, "input_points", prompts
        )
