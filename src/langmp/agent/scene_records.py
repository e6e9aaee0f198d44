"""``scene.json``: each look at the scene that ``scenes.md`` describes, as typed data.

``scenes.md`` is the text the policy read; ``scene.json`` holds the same looks, object by object
in the order the text lists them, with every estimate at full precision, so the evaluation reads
what perception saw without parsing the text. ``RunFolder.add_scene`` writes both.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from pydantic import TypeAdapter, ValidationError

from langmp.agent.records import FrozenRecord
from langmp.errors import InvalidInputError
from langmp.perception.describe import scene_order_key
from langmp.perception.scene import SceneObject, SceneState, SupportRelation, Visibility


class SupportRecord(FrozenRecord):
    """What an object rests on or in (``langmp.perception.scene.Support``)."""

    relation: SupportRelation
    name: str


class SeenObject(FrozenRecord):
    """One detected object (``langmp.perception.scene.SceneObject``), base frame, meters."""

    name: str
    label: str
    position_m: tuple[float, float, float]
    top_height_m: float
    extent_m: tuple[float, float, float]
    """Length along ``yaw_rad``, width across it, height."""
    yaw_rad: float | None
    """None: round, no defined yaw."""
    n_pixels: int
    score: float
    visibility: Visibility
    support: SupportRecord | None
    """None: the table."""
    lit: bool | None


class SceneLook(FrozenRecord):
    """One look: its ``scenes.md`` heading, the objects as the text lists them, what is held."""

    heading: str
    objects: tuple[SeenObject, ...]
    held_object: str | None


_LOOKS = TypeAdapter(tuple[SceneLook, ...])


def _seen_object(obj: SceneObject) -> SeenObject:
    x, y, z = (float(v) for v in obj.position_m[:3])
    length, width, height = (float(v) for v in obj.extent_m[:3])
    support = obj.support
    return SeenObject(
        name=obj.name,
        label=obj.label,
        position_m=(x, y, z),
        top_height_m=float(obj.top_height_m),
        extent_m=(length, width, height),
        yaw_rad=None if obj.yaw_rad is None else float(obj.yaw_rad),
        n_pixels=int(obj.n_pixels),
        score=float(obj.score),
        visibility=obj.visibility,
        support=None
        if support is None
        else SupportRecord(relation=support.relation, name=support.name),
        lit=obj.lit,
    )


def scene_look(heading: str, scene: SceneState) -> SceneLook:
    """The record of one look (pure: a scene in, a frozen model out)."""
    objects = sorted(scene.objects, key=scene_order_key)
    return SceneLook(
        heading=heading,
        objects=tuple(_seen_object(obj) for obj in objects),
        held_object=scene.held_object,
    )


def dump_scene_records(looks: Sequence[SceneLook]) -> str:
    """``scene.json``'s text: the looks as one JSON list, oldest first."""
    return _LOOKS.dump_json(tuple(looks), indent=2).decode("utf-8")


def load_scene_records(path: Path) -> tuple[SceneLook, ...]:
    """Every look recorded in a run folder's ``scene.json``, oldest first."""
    path = Path(path)
    try:
        return _LOOKS.validate_json(path.read_text("utf-8"))
    except FileNotFoundError:
        raise InvalidInputError(
            f"{str(path)!r} does not exist: run folders written before scene.json have only "
            "scenes.md; run the episode again"
        ) from None
    except ValidationError as error:
        raise InvalidInputError(f"{str(path)!r} is not a scene record: {error}") from None
