"""The VLM labeler end to end: a real simulator frame, the model layer's real SDKs talking to the
local scripted HTTP server, canned replies that point at the objects' true pixels.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pytest
from vlm_servers import Step, VLMServer, images_sent, texts_sent

from langmp.camera import RGBDFrame, project_points
from langmp.errors import ReplyValidationError
from langmp.models import RetryPolicy, StructuredModel, load_model
from langmp.models.images import decode_image
from langmp.perception import (
    DepthNoiseModel,
    VLMLabelerDetector,
    describe_scene,
    noisy_frame,
    perceive_frame,
)
from langmp.robot import EndEffectorState
from langmp.sim.robot import SimRobot
from langmp.sim.scene_spec import ObjectSpec, SceneSpec

LABELS = ("apple", "box", "can", "mug", "sponge")


@dataclass(frozen=True)
class SimView:
    frame: RGBDFrame
    end_effector: EndEffectorState
    centers_m: dict[str, np.ndarray]
    labels: dict[str, str]
    ids: dict[str, int]


@pytest.fixture(scope="module")
def sim_view() -> SimView:
    scene = SceneSpec(
        (
            ObjectSpec("can", "can", xy_m=(0.45, -0.15)),
            ObjectSpec("can 2", "can", xy_m=(0.55, 0.12)),
            ObjectSpec("sponge", "sponge", xy_m=(0.6, -0.02), yaw_rad=np.radians(30)),
            ObjectSpec("apple", "apple", xy_m=(0.4, 0.05)),
            ObjectSpec("mug", "mug", xy_m=(0.65, 0.2), yaw_rad=0.5),
            ObjectSpec("box", "box", xy_m=(0.52, -0.06)),
        )
    )
    robot = SimRobot(scene)
    truth = robot.ground_truth_object_poses()
    centers = {
        spec.name: truth[spec.name].position_m
        + truth[spec.name].up_axis * spec.resolved_size_m[2] / 2
        for spec in scene.objects
    }
    return SimView(
        frame=robot.render("front"),
        end_effector=robot.end_effector_state(),
        centers_m=centers,
        labels={spec.name: spec.resolved_label for spec in scene.objects},
        ids={spec.name: i for i, spec in enumerate(scene.objects)},
    )


def point_yx(frame: RGBDFrame, point_m: np.ndarray) -> list[int]:
    """Where a model following Gemini Robotics-ER's convention would point: [y, x] in 0..1000."""
    uv, _ = project_points(point_m[None, :], frame.camera)
    k = frame.camera.intrinsics
    return [round(uv[0, 1] / k.height_px * 1000), round(uv[0, 0] / k.width_px * 1000)]


def canned_reply(view: SimView, names: list[str] | None = None) -> list[dict[str, object]]:
    """One entry per object, pointing at the projection of its true center."""
    entries = []
    k = view.frame.camera.intrinsics
    assert view.frame.segmentation is not None
    for name in names or list(view.centers_m):
        y, x = point_yx(view.frame, view.centers_m[name])
        row, col = int(y / 1000 * k.height_px), int(x / 1000 * k.width_px)
        assert view.frame.segmentation[row, col] == view.ids[name], f"{name} point misses it"
        entries.append({"label": view.labels[name], "point": [y, x]})
    return entries


@pytest.fixture
def server() -> Iterator[VLMServer]:
    with VLMServer() as running:
        yield running


def gemini(server: VLMServer, **kwargs: object) -> StructuredModel:
    retry = RetryPolicy(max_attempts=2, request_timeout_s=5.0, total_timeout_s=10.0)
    return load_model(
        "gemini:gemini-robotics-er-test",
        base_url=server.url,
        api_key="k-test",
        retry=retry,
        **kwargs,  # type: ignore[arg-type]
    )


def test_pointed_objects_land_at_their_true_positions(sim_view: SimView, server: VLMServer) -> None:
    entries = canned_reply(sim_view)
    entries[2]["label"] = "The  Sponge"  # labels are normalized before the vocabulary check
    noisy = noisy_frame(sim_view.frame, DepthNoiseModel(), seed=3)
    server.script(*(Step(text=json.dumps({"objects": entries})) for _ in range(2)))
    with gemini(server) as model:
        detector = VLMLabelerDetector(model, labels=LABELS)
        for frame in (sim_view.frame, noisy):
            result = perceive_frame(frame, sim_view.end_effector, detector=detector)
            assert result.missed == ()
            scene = result.scene
            assert scene.names == ("apple", "box", "can 1", "can 2", "mug", "sponge")
            # "can 1" is the leftmost (largest y): the spec's "can 2" at y = 0.12.
            pairs = {"can 1": "can 2", "can 2": "can"}
            for obj in scene.objects:
                truth = sim_view.centers_m[pairs.get(obj.name, obj.name)]
                error = float(np.linalg.norm(obj.position_m - truth))
                assert error < 0.02, f"{obj.name}: {100 * error:.1f} cm off"
            assert describe_scene(scene).count("there is a") == 6
    first = server.received[0]
    ((mime, data),) = images_sent(first)
    assert mime == "image/png"
    np.testing.assert_array_equal(decode_image(data), sim_view.frame.rgb)
    vocabulary = "Use only these labels: apple, box, can, mug, sponge."
    assert any(vocabulary in text for text in texts_sent(first))
    schema = first.body["generationConfig"]["responseJsonSchema"]
    assert "0-1000" in json.dumps(first.body)
    assert "1000" in json.dumps(schema)


def test_masks_match_the_simulator_segmentation(sim_view: SimView, server: VLMServer) -> None:
    server.script(Step(text=json.dumps({"objects": canned_reply(sim_view)})))
    with gemini(server) as model:
        result = VLMLabelerDetector(model, labels=LABELS).label_frame(sim_view.frame)
    assert result.skipped == ()
    assert result.reply.attempts == 1
    assert sim_view.frame.segmentation is not None
    for name, detection in zip(sim_view.centers_m, result.detections, strict=True):
        truth = sim_view.frame.segmentation == sim_view.ids[name]
        iou = np.count_nonzero(detection.mask & truth) / np.count_nonzero(detection.mask | truth)
        assert iou > 0.9, f"{name}: IoU {iou:.2f}"


def test_unknown_labels_and_points_off_any_object_are_skipped(
    sim_view: SimView, server: VLMServer
) -> None:
    entries = canned_reply(sim_view, ["can", "sponge"])
    table_point = point_yx(sim_view.frame, np.array([0.3, 0.3, 0.0]))
    entries.append({"label": "unicorn", "point": entries[0]["point"]})
    entries.append({"label": "box", "point": table_point})
    server.script(Step(text=json.dumps({"objects": entries})))
    with gemini(server) as model:
        result = VLMLabelerDetector(model, labels=LABELS).label_frame(sim_view.frame)
    assert [d.label for d in result.detections] == ["can", "sponge"]
    unknown, off_object = sorted(result.skipped, key=lambda s: s.label, reverse=True)
    assert unknown.label == "unicorn"
    assert "not in the vocabulary" in unknown.reason
    assert off_object.label == "box"
    assert "no object surface" in off_object.reason
    assert off_object.point_yx == (float(table_point[0]), float(table_point[1]))


def test_without_a_vocabulary_every_label_is_kept(sim_view: SimView, server: VLMServer) -> None:
    entries = canned_reply(sim_view, ["apple", "mug"])
    entries[0]["label"] = "red apple"
    server.script(Step(text=json.dumps({"objects": entries})), Step(text='{"objects": []}'))
    with gemini(server) as model:
        detector = VLMLabelerDetector(model)
        assert [d.label for d in detector.detect(sim_view.frame)] == ["red apple", "mug"]
        assert any(t.startswith("Name each object.") for t in texts_sent(server.received[0]))
        empty = perceive_frame(sim_view.frame, sim_view.end_effector, detector=detector)
    assert empty.scene.objects == ()
    assert "Objects: none detected." in describe_scene(empty.scene)


def test_out_of_range_point_is_sent_back_and_corrected(
    sim_view: SimView, server: VLMServer
) -> None:
    good = canned_reply(sim_view, ["box"])
    bad = [{"label": "box", "point": [1500, good[0]["point"][1]]}]  # type: ignore[index]
    server.script(Step(text=json.dumps({"objects": bad})), Step(text=json.dumps({"objects": good})))
    with gemini(server) as model:
        result = VLMLabelerDetector(model, labels=LABELS).label_frame(sim_view.frame)
    assert result.reply.corrections == 1
    assert [d.label for d in result.detections] == ["box"]
    correction = " ".join(texts_sent(server.received[1]))
    assert "objects.0.point.0" in correction and "1000" in correction


@pytest.mark.parametrize(
    "reply",
    [
        "I see a can and a box.",  # no JSON at all
        '{"objects": [{"label": "can"}]}',  # no point
        '{"objects": [{"label": "", "point": [10, 10]}]}',  # empty label
        '{"objects": [{"label": "can", "point": [10, 10, 10]}]}',  # three coordinates
    ],
)
def test_a_reply_that_stays_malformed_raises_a_clear_error(
    sim_view: SimView, server: VLMServer, reply: str
) -> None:
    server.script(Step(text=reply), Step(text=reply))
    with gemini(server, max_corrections=1) as model:
        detector = VLMLabelerDetector(model, labels=LABELS)
        with pytest.raises(ReplyValidationError, match="PointingReply stayed invalid"):
            detector.detect(sim_view.frame)
    assert len(server.received) == 2
