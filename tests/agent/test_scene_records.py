"""scene.json holds the looks of scenes.md as data, and the failure rules read positions from it
exactly as scenes.md printed them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from langmp.agent import RunFolder, RunSummary
from langmp.agent.run_folder import SCENE_FILE, SubtaskRecord, SubtaskStatus
from langmp.agent.scene_records import load_scene_records
from langmp.errors import InvalidInputError
from langmp.perception import describe_scene
from langmp.perception.scene import (
    SceneObject,
    SceneState,
    Support,
    SupportRelation,
    Visibility,
)
from langmp.robot import EndEffectorState
from langmp.run.task import seen_positions


def _object(
    name: str,
    label: str,
    x: float,
    y: float,
    support: Support | None = None,
    visibility: Visibility = Visibility.SEEN,
    lit: bool | None = None,
) -> SceneObject:
    return SceneObject(
        name=name,
        label=label,
        position_m=np.array([x, y, 0.04]),
        top_height_m=0.08,
        extent_m=np.array([0.07, 0.07, 0.08]),
        yaw_rad=None,
        n_pixels=300,
        visibility=visibility,
        support=support,
        lit=lit,
    )


def _scene() -> SceneState:
    pose = np.array([0.3, 0.0, 0.45, 0.0, 0.0])
    return SceneState(
        objects=(
            _object("can 2", "can", 0.50049, -0.20012),
            _object("apple", "apple", 0.61, 0.1, support=Support(SupportRelation.IN, "bowl")),
            _object("can 1", "can", -0.0004, 0.20051, visibility=Visibility.HIDDEN, lit=True),
            _object("bowl", "bowl", 0.6, 0.1),
        ),
        end_effector=EndEffectorState(pose, np.zeros(5), 0.08, 0.0),
    )


def _folder(tmp_path: Path) -> RunFolder:
    return RunFolder(tmp_path, RunSummary("t", "s", 0, "d", "g", "j", "full"))


def test_each_look_is_recorded_in_the_order_scenes_md_lists_it(tmp_path: Path) -> None:
    scene = _scene()
    with _folder(tmp_path) as folder:
        assert load_scene_records(folder.scene_records_path) == ()
        folder.add_scene("1. before subtask 1", scene, describe_scene(scene))
        folder.add_scene("2. after", scene, describe_scene(scene))
    looks = load_scene_records(tmp_path / SCENE_FILE)
    assert [look.heading for look in looks] == ["1. before subtask 1", "2. after"]
    first = looks[0]
    names = [o.name for o in first.objects]
    text = (tmp_path / "scenes.md").read_text()
    assert names == ["apple", "bowl", "can 1", "can 2"]
    assert [text.index(f"- {n}: ") for n in names] == sorted(text.index(f"- {n}: ") for n in names)
    can = first.objects[2]
    assert can.position_m == (-0.0004, 0.20051, 0.04) and can.lit is True
    assert can.visibility is Visibility.HIDDEN and first.objects[0].support is not None
    assert first.objects[0].support.relation is SupportRelation.IN


def test_seen_positions_are_those_scenes_md_printed(tmp_path: Path) -> None:
    scene = _scene()
    with _folder(tmp_path) as folder:
        folder.add_scene("1. before", scene, describe_scene(scene))
        folder.add_scene("2. later", SceneState((), scene.end_effector), "none")
    looks = load_scene_records(tmp_path / SCENE_FILE)
    labels = {"can 2": "can", "red can": "can", "bowl": "bowl", "the apple": "apple"}
    seen = seen_positions(looks, labels)
    # by name; else the first same label (can 1); an object resting on another by name only
    assert seen == {"can 2": (0.5, -0.2), "red can": (0.0, 0.201), "bowl": (0.6, 0.1)}
    assert str(seen["red can"][0]) == "0.0"  # no negative zero, as the text printed it
    assert seen_positions((), labels) == {}


def test_a_folder_without_scene_json_says_so(tmp_path: Path) -> None:
    with pytest.raises(InvalidInputError, match=r"scene\.json"):
        load_scene_records(tmp_path / SCENE_FILE)


def test_statuses_are_the_strings_summary_json_has_always_held() -> None:
    record = SubtaskRecord("PICK(can)")
    assert record.status == "pending"
    record.settle(SubtaskStatus.UNJUDGED)
    assert record.accepted and record.status == "unjudged"
    record.settle(SubtaskStatus.EXHAUSTED)
    assert not record.accepted
    assert [s.value for s in SubtaskStatus] == [
        "pending",
        "accepted",
        "unjudged",
        "exhausted",
        "unsafe",
        "replaced",
    ]
