"""The open-vocabulary adapter with tiny randomly initialized OWLv2 and SAM models built here.

Skipped when the optional extra (torch, transformers) is not installed.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from langmp.errors import MissingExtraError, MissingWeightsError
from langmp.perception import perceive_frame
from langmp.perception.open_vocab import (
    OpenVocabularyDetector,
    SamPointSegmenter,
    box_mask,
    non_max_suppression,
)
from langmp.perception.point_segment import PointSegmenter
from langmp.robot import EndEffectorState

from .synthetic import Box, look_at_camera, render

torch = pytest.importorskip("torch")
transformers = pytest.importorskip("transformers")


def _tiny_owlv2(folder: Path) -> None:
    """Save a randomly initialized 2-layer OWLv2 and its processor to ``folder``."""
    torch.manual_seed(0)
    config = transformers.Owlv2Config(
        text_config={
            "hidden_size": 32,
            "intermediate_size": 37,
            "num_hidden_layers": 2,
            "num_attention_heads": 4,
            "vocab_size": 16,
            "max_position_embeddings": 16,
            "bos_token_id": 1,
            "eos_token_id": 2,
        },
        vision_config={
            "hidden_size": 32,
            "intermediate_size": 37,
            "num_hidden_layers": 2,
            "num_attention_heads": 4,
            "image_size": 64,
            "patch_size": 16,
        },
        projection_dim=32,
    )
    model = transformers.Owlv2ForObjectDetection(config)
    with torch.no_grad():  # boxes = the patch grid, as an untrained OWLv2 head would give
        model.box_head.dense2.weight.zero_()
        model.box_head.dense2.bias.zero_()
    model.save_pretrained(folder)
    # Token 0 must not be the start token: OWLv2 treats queries starting with id 0 as padding.
    vocab = {"<pad>": 0, "<|startoftext|>": 1, "<|endoftext|>": 2}
    tokenizer = transformers.CLIPTokenizer(vocab=vocab, merges=[], model_max_length=16)
    image_processor = transformers.Owlv2ImageProcessorPil(size={"height": 64, "width": 64})
    transformers.Owlv2Processor(
        image_processor=image_processor, tokenizer=tokenizer
    ).save_pretrained(folder)


def _tiny_sam(folder: Path) -> None:
    torch.manual_seed(0)
    config = transformers.SamConfig(
        vision_config={
            "hidden_size": 32,
            "num_hidden_layers": 2,
            "num_attention_heads": 4,
            "image_size": 64,
            "patch_size": 8,
            "output_channels": 16,
            "intermediate_size": 37,
            "global_attn_indexes": [1],
            "window_size": 4,
            "mlp_dim": 37,
            "num_pos_feats": 8,
        },
        prompt_encoder_config={
            "hidden_size": 16,
            "image_size": 64,
            "patch_size": 8,
            "mask_input_channels": 4,
            "num_point_embeddings": 4,
            "image_embedding_size": 8,
        },
        mask_decoder_config={
            "hidden_size": 16,
            "num_hidden_layers": 2,
            "num_attention_heads": 2,
            "mlp_dim": 32,
            "iou_head_hidden_dim": 16,
            "num_multimask_outputs": 3,
        },
    )
    transformers.SamModel(config).save_pretrained(folder)
    image_processor = transformers.SamImageProcessorPil(
        size={"longest_edge": 64}, pad_size={"height": 64, "width": 64}
    )
    transformers.SamProcessor(image_processor).save_pretrained(folder)


@pytest.fixture(scope="module")
def tiny_models(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("tiny_models")
    _tiny_owlv2(root / "owlv2")
    _tiny_sam(root / "sam")
    return root / "owlv2", root / "sam"


@pytest.mark.parametrize("with_sam", [True, False])
def test_detects_and_feeds_the_pipeline(tiny_models: tuple[Path, Path], with_sam: bool) -> None:
    owlv2, sam = tiny_models
    detector = OpenVocabularyDetector.from_pretrained(
        ["block", "can"],
        detector_path=str(owlv2),
        segmenter_path=str(sam) if with_sam else None,
        score_threshold=0.0,
        max_per_label=2,
    )
    camera = look_at_camera((-0.1, 0.0, 0.9), (0.5, 0.0, 0.0), width_px=64, height_px=48)
    frame = render(camera, [Box("block", (0.5, 0.0), (0.1, 0.1, 0.05))])
    detections = detector.detect(frame)
    # A random model still scores every query box; NMS and the cap leave at most 2 per label.
    assert 1 <= len(detections) <= 4
    assert {d.label for d in detections} <= {"block", "can"}
    for detection in detections:
        assert detection.mask.shape == (48, 64)
        assert 0.0 <= detection.score <= 1.0
    assert detections == sorted(detections, key=lambda d: -d.score)
    ee = EndEffectorState(np.array([0.3, 0.0, 0.4, 0.0, 0.0]), np.zeros(5), 0.08, 0.0)
    result = perceive_frame(frame, ee, detector=detector)
    assert len(result.scene.objects) + len(result.missed) == len(detections)
    for obj in result.scene.objects:
        assert np.all(np.isfinite(obj.position_m))


def test_sam_point_segmenter_gives_one_mask_per_point(tiny_models: tuple[Path, Path]) -> None:
    _, sam = tiny_models
    segmenter = SamPointSegmenter.from_pretrained(str(sam))
    assert isinstance(segmenter, PointSegmenter)
    camera = look_at_camera((-0.1, 0.0, 0.9), (0.5, 0.0, 0.0), width_px=64, height_px=48)
    frame = render(camera, [Box("block", (0.5, 0.0), (0.1, 0.1, 0.05))])
    masks = segmenter.segment(frame, np.array([[32.0, 24.0], [10.5, 40.5], [60.0, 5.0]]))
    assert len(masks) == 3
    for mask in masks:
        assert mask.shape == (48, 64)
        assert mask.dtype == np.bool_
    assert segmenter.segment(frame, np.empty((0, 2))) == []
    with pytest.raises(MissingWeightsError, match="huggingface-cli download"):
        SamPointSegmenter.from_pretrained(str(sam.parent / "none"))


def test_missing_weights_say_what_to_do(tmp_path: Path) -> None:
    with pytest.raises(MissingWeightsError, match="huggingface-cli download"):
        OpenVocabularyDetector.from_pretrained(["can"], detector_path=str(tmp_path / "none"))


def test_missing_extra_names_the_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "transformers", None)  # makes `import transformers` fail
    with pytest.raises(MissingExtraError, match="pip install"):
        OpenVocabularyDetector.from_pretrained(["can"])


def test_nms_and_box_masks() -> None:
    boxes = np.array([[0, 0, 10, 10], [1, 1, 10, 10], [20, 20, 30, 30]], dtype=float)
    scores = np.array([0.5, 0.9, 0.3])
    assert non_max_suppression(boxes, scores, 0.5) == [1, 2]
    mask = box_mask(np.array([1.0, 2.0, 4.0, 3.0]), 5, 6)
    expected: Any = np.zeros((5, 6), bool)
    expected[2, 1:4] = True
    np.testing.assert_array_equal(mask, expected)
    assert not box_mask(np.array([10.0, 10.0, 12.0, 12.0]), 5, 6).any()
