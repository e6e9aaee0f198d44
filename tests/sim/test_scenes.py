"""Scene specs: seeded randomization without overlaps; objects stay put; registry errors."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.errors import UnknownNameError
from langmp.sim import SceneSpec, SimRobot, get_scene, randomize_poses
from langmp.sim.builtin_scenes import builtin_scenes
from langmp.sim.objects import LIBRARY
from langmp.sim.scene_spec import ObjectSpec, PlacementRegion, overlapping_pairs


def test_randomized_scenes_have_no_overlaps_and_are_deterministic() -> None:
    region = PlacementRegion()
    for scene in builtin_scenes():
        for seed in range(10):
            spec = get_scene(scene.name, seed)
            assert overlapping_pairs(spec, margin_m=0.02) == []
            for obj in spec.objects:
                assert region.contains(np.array(obj.xy_m))
    assert get_scene("fruits", 7) == get_scene("fruits", 7)
    assert get_scene("fruits", 7) != get_scene("fruits", 8)


def test_objects_stay_put_when_untouched() -> None:
    kinds = [k for k in LIBRARY if k not in ("pan", "towel", "shirt", "hanger") and not leaning(k)]
    rng = np.random.default_rng(0)
    chosen = rng.choice(kinds, size=6, replace=False)
    scene = randomize_poses(
        SceneSpec(tuple(ObjectSpec(str(k), str(k)) for k in chosen)), seed=4, min_gap_m=0.03
    )
    robot = SimRobot(scene)
    before = robot.ground_truth_object_poses()
    robot.hold(1.5)
    after = robot.ground_truth_object_poses()
    for name, pose in before.items():
        moved = np.linalg.norm(after[name].position_m - pose.position_m)
        assert moved < 0.002, (name, moved)
        assert after[name].up_axis[2] > 0.999, name


def leaning(kind: str) -> bool:
    """A kind built leaning in another (the stirring spoon in a mug) cannot stand alone."""
    return LIBRARY[kind].leans_on is not None


def test_every_library_kind_compiles_and_rests() -> None:
    for kind in (k for k in LIBRARY if not leaning(k)):
        robot = SimRobot(SceneSpec((ObjectSpec(kind, kind, (0.5, 0.0), 0.3),)))
        before = robot.ground_truth_object_poses()[kind].position_m
        robot.hold(0.5)
        after = robot.ground_truth_object_poses()[kind].position_m
        assert np.linalg.norm(after - before) < 0.002, kind
        assert after[2] > -0.001, kind


def test_unknown_scene_lists_known_names() -> None:
    with pytest.raises(UnknownNameError, match="pick-and-place"):
        get_scene("no-such-scene")
    with pytest.raises(UnknownNameError, match="banana"):
        ObjectSpec("x", "no-such-kind")


def test_the_bottle_stands_between_the_banana_and_the_plate() -> None:
    placements = set()
    for seed in range(10):
        spec = get_scene("banana-plate-obstacle", seed)
        xy = {o.name: np.array(o.xy_m) for o in spec.objects}
        segment = xy["plate"] - xy["banana"]
        along = float(np.dot(xy["bottle"] - xy["banana"], segment) / np.dot(segment, segment))
        off = xy["bottle"] - (xy["banana"] + along * segment)
        assert 0.3 < along < 0.7, (seed, along)  # between them, not beside either end
        assert float(np.linalg.norm(off)) <= 0.021, (seed, off)  # on the way, a little off it
        assert overlapping_pairs(spec, margin_m=0.04) == []
        placements.add(tuple(np.round(xy["bottle"], 3)))
    assert len(placements) == 10  # still drawn from the seed
