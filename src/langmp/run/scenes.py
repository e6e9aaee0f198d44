"""``--scene``: a built-in scene by name, or a scene file whose poses are used as written.

A scene file is JSON: ``{"name": "mine", "objects": [{"name": "cube", "kind": "box",
"xy_m": [0.5, 0.1], "yaw_rad": 0.3}, ...]}``. Objects that give ``xy_m`` stand exactly there
(validated: finite, on the reachable table region, no overlaps); the others are placed from the
seed around them. ``--randomize`` re-draws every pose from the seed. ``calvin-desk`` is the
CALVIN-style desk of the chains (``langmp.tasks.desk_scene``), its blocks drawn from the
seed; an instruction that is one of its tasks' is judged by that task's oracle.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Final

from langmp.checkers.base import TaskChecker
from langmp.checkers.registry import checker_for_scene
from langmp.errors import InvalidInputError, UnknownNameError
from langmp.sim.builtin_scenes import builtin_scenes, get_scene
from langmp.sim.scene_spec import ObjectSpec, SceneSpec, placement_problems, randomize_poses

MAX_SCENE_FILE_BYTES: Final = 1_000_000
DESK_SCENE: Final = "calvin-desk"
"""The chains' desk (``langmp.tasks.desk_scene.SCENE_NAME``, checked by a test)."""
_EXAMPLE: Final = (
    '{"name": "mine", "objects": [{"name": "cube", "kind": "box", "xy_m": [0.5, 0.1]}]}'
)
_FIELDS: Final = frozenset(ObjectSpec.__dataclass_fields__)


def _object(item: object, index: int) -> tuple[ObjectSpec, bool]:
    if not isinstance(item, dict):
        raise InvalidInputError(f"object {index} is not a JSON object")
    unknown = sorted(set(item) - _FIELDS)
    if unknown:
        raise InvalidInputError(
            f"object {index} has unknown fields {unknown}; known: {', '.join(sorted(_FIELDS))}"
        )
    missing = [name for name in ("name", "kind") if name not in item]
    if missing:
        raise InvalidInputError(f"object {index} needs {' and '.join(map(repr, missing))}")
    fields: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in item.items()}
    try:
        return ObjectSpec(**fields), "xy_m" in item
    except TypeError as error:
        raise InvalidInputError(f"object {index}: {error}") from None


def read_scene_file(path: Path) -> tuple[SceneSpec, tuple[str, ...]]:
    """The scene in ``path`` and the names of the objects whose position it gives."""
    if path.stat().st_size > MAX_SCENE_FILE_BYTES:
        raise InvalidInputError(f"scene file {str(path)!r} is over {MAX_SCENE_FILE_BYTES} bytes")
    try:
        data = json.loads(path.read_text("utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise InvalidInputError(
            f"scene file {str(path)!r} is not valid JSON ({error}); expected JSON like {_EXAMPLE}"
        ) from None
    if not isinstance(data, dict) or not isinstance(data.get("objects"), list):
        raise InvalidInputError(
            f'scene file {str(path)!r} needs an "objects" list; expected JSON like {_EXAMPLE}'
        )
    if not data["objects"]:
        raise InvalidInputError(f"scene file {str(path)!r} has no objects; add at least one")
    try:
        parsed = [_object(item, i) for i, item in enumerate(data["objects"])]
        scene = SceneSpec(
            objects=tuple(o for o, _ in parsed), name=str(data.get("name", path.stem))
        )
    except InvalidInputError as error:
        raise InvalidInputError(f"scene file {str(path)!r} is not a valid scene: {error}") from None
    return scene, tuple(o.name for o, placed in parsed if placed)


def load_scene(source: str, seed: int, *, randomize: bool = False) -> SceneSpec:
    """A built-in scene drawn from ``seed``, or a scene file (see the module docstring)."""
    path = Path(source)
    if path.is_dir():
        raise InvalidInputError(
            f"--scene {source!r} is a directory; pass a scene JSON file or a built-in name"
        )
    if not path.is_file():
        if path.suffix == ".json" or "/" in source:
            raise UnknownNameError(f"scene file {source!r} does not exist")
        if source == DESK_SCENE:
            from langmp.tasks.desk_scene import desk_scene

            return desk_scene(seed)
        return get_scene(source, seed)
    scene, placed = read_scene_file(path)
    keep = () if randomize else placed
    if len(keep) < len(scene.objects):
        scene = randomize_poses(scene, seed, keep=keep)
    problems = placement_problems(scene)
    if problems:
        raise InvalidInputError(
            f"scene file {source!r} cannot be used as written: " + "; ".join(problems)
        )
    return scene


def is_builtin(source: str) -> bool:
    names = {s.name for s in builtin_scenes()} | {DESK_SCENE}
    return not Path(source).exists() and source in names


def scene_checker(scene_name: str, instruction: str) -> TaskChecker | None:
    """A fresh checker for a run of ``instruction`` in the built-in scene ``scene_name``: the
    scene's own task, or on the desk the task whose instruction it is; None if there is none."""
    if scene_name != DESK_SCENE:
        return checker_for_scene(scene_name)
    from langmp.tasks.desk import DESK_TASKS

    def words(text: str) -> str:
        return " ".join(text.lower().split())

    wanted = words(instruction)
    return next((t.make_checker() for t in DESK_TASKS if words(t.instruction) == wanted), None)
