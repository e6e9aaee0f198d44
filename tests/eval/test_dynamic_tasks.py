"""The reactive tasks: Tables II and III in the paper's order, selected by family and not by
``all``; scripts drawn from the seed; the checkers no longer ask the moved object to stay."""

from __future__ import annotations

import numpy as np

from langmp.checkers.undisturbed import Undisturbed
from langmp.sim.scene_script import ObstacleChange, draw_motion
from langmp.tasks.dynamic import DYNAMIC_TASKS, MOVING_TASKS, exempt
from langmp.tasks.suite import select_tasks, tasks
from langmp.tasks.task import Dynamics


def test_the_families_select_tables_two_and_three_and_all_stays_table_one() -> None:
    moving = [t.name for t in select_tasks("moving")]
    assert moving == [
        "apple-in-bowl-moving",
        "wipe-plate-moving",
        "hang-shirt-moving",
        "knock-over-left-bottle-moving",
        "stir-mug-moving",
    ]
    dynamic = [t.name for t in select_tasks("dynamic")]
    assert dynamic == [
        "banana-on-plate-obstacle-appears",
        "banana-on-plate-obstacle-removed",
        "ball-into-cup-obstacle-appears",
        "ball-into-cup-obstacle-removed",
    ]
    assert [t.name for t in select_tasks("moving,dynamic")] == moving + dynamic
    assert all(t.dynamics is None for t in select_tasks("all"))
    assert all(t.dynamics is None for t in select_tasks("obstacle"))
    assert len(tasks(reactive=True)) == len(tasks()) + 9
    assert {t.dynamics for t in MOVING_TASKS} == {Dynamics.MOVING}
    assert {t.dynamics for t in DYNAMIC_TASKS} == {Dynamics.DYNAMIC}


def test_scripts_are_drawn_from_the_seed_and_name_the_tasks_objects() -> None:
    for task in (*MOVING_TASKS, *DYNAMIC_TASKS):
        assert task.script is not None
        scene = task.scene(3)
        script = task.script(scene, 3)
        assert script == task.script(task.scene(3), 3) != task.script(task.scene(4), 4)
        names = {o.name for o in scene.objects}
        assert {m.object for m in script.motions} | {e.object for e in script.events} <= names
        assert script.describe()
    appears = DYNAMIC_TASKS[0].script(DYNAMIC_TASKS[0].scene(0), 0)
    assert appears.events[0].change is ObstacleChange.APPEARS
    assert appears.events[0].after_lift == "banana"


def test_a_drawn_motion_stays_within_twenty_centimeters_and_ends() -> None:
    for seed in range(20):
        motion = draw_motion("bowl", seed, toward=(1.0, 0.0))
        offsets = [np.linalg.norm(motion.offset_m(t)) for t in np.linspace(0, 10, 201)]
        assert max(offsets) <= 0.2
        assert np.all(motion.velocity_m_s(motion.end_s + 0.01) == 0.0)
        assert abs(np.degrees(motion.heading_rad)) <= 60.0


def test_the_moved_object_is_exempt_from_staying_where_it_stood() -> None:
    task = next(t for t in MOVING_TASKS if t.name == "wipe-plate-moving")
    checker = task.make_checker(task.scene(0))
    stays = [p for p in checker.parts if isinstance(p, Undisturbed)]  # type: ignore[attr-defined]
    assert stays and all("plate" not in p.must_stay for p in stays)
    assert all("apple" in p.must_stay for p in stays)  # the others still must stay
    nested = exempt(Undisturbed(must_stay=("a", "b"), must_not_touch=("b",)), "b")
    assert nested.must_stay == ("a",) and nested.must_not_touch == ("b",)
