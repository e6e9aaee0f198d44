"""``ContactRecorder`` reports what a step-by-step reading of MuJoCo's contacts reports.

The reference below is the plain algorithm (every step: group the contacts by entity pair, read
each contact's force with ``mj_contactForce``, start and end pairs); the recorder regroups only
when the touching geoms change and gathers the normal forces from ``efc_force``. Both watch the
same real episode, a grasp, a lift and a release of a banana, and must agree to the bit.
"""

from __future__ import annotations

import mujoco
import numpy as np

from langmp.robot import ContactEvent
from langmp.sim import SimRobot, get_scene
from langmp.sim.reference import min_jerk_to


class ReferenceRecorder:
    """Every step from scratch: pairs by sorted entity name, peak |normal force| per pair."""

    def __init__(self, model: mujoco.MjModel, entity_of_geom: np.ndarray, names: tuple[str, ...]):
        self.model, self.entity_of_geom, self.names = model, entity_of_geom, names
        self.active: dict[tuple[str, str], list[float]] = {}
        self.events: list[ContactEvent] = []
        self.where: dict[tuple[str, str], tuple[float, float, float]] = {}
        self.force = np.zeros(6)

    def begin(self) -> None:
        self.events = []
        self.active = {k: [v[0], -1.0] for k, v in self.active.items()}

    def update(self, data: mujoco.MjData) -> None:
        now: dict[tuple[str, str], list[int]] = {}
        for k in range(data.ncon):
            a, b = (self.names[self.entity_of_geom[g]] for g in data.contact.geom[k])
            if a != b:
                now.setdefault((min(a, b), max(a, b)), []).append(k)
        for key, rows in now.items():
            if key not in self.active:
                self.active[key] = [float(data.time), 0.0]
                self.where[key] = tuple(float(v) for v in data.contact.pos[rows[0]])
            if self.active[key][1] >= 0:
                for k in rows:
                    mujoco.mj_contactForce(self.model, data, k, self.force)
                    self.active[key][1] = max(self.active[key][1], abs(float(self.force[0])))
        for key in [k for k in self.active if k not in now]:
            start, peak = self.active.pop(key)
            if peak >= 0:
                self.events.append(ContactEvent(start, *key, peak, self.where.pop(key, None)))

    def end(self) -> list[ContactEvent]:
        events = self.events + [
            ContactEvent(s, *k, p, self.where.get(k)) for k, (s, p) in self.active.items() if p >= 0
        ]
        return sorted(events, key=lambda e: (e.time_s, e.body_a, e.body_b))


def test_the_recorder_reports_what_a_step_by_step_reading_reports() -> None:
    with SimRobot(get_scene("banana-plate-obstacle", seed=0)) as robot:
        world = robot.world
        reference = ReferenceRecorder(world.model, world.contacts._geom_entity, world.entity_names)
        reference.update(world.data)  # what touches after the settle, as the recorder has it
        step = world.after_step

        def both() -> None:
            step()
            reference.update(world.data)

        world.after_step = both  # type: ignore[method-assign]
        banana_xy = world.object_poses()["banana"].position_m[:2]
        phases = [(0.15, 0.0), (0.012, 0.0), (0.012, 1.0), (0.2, 1.0), (0.012, 1.0), (0.012, 0.0)]
        held: list[ContactEvent] = []
        for z_m, closure in phases:
            reference.begin()
            target = np.array([*banana_xy, z_m, 0.0, closure])
            result = robot.execute(min_jerk_to(robot.commanded_pose(), target, 1.5))
            assert list(result.contacts) == reference.end()
            held += [
                e
                for e in result.contacts
                if "banana" in (e.body_a, e.body_b) and "finger" in e.body_b
            ]
        assert any(e.max_force_n > 0.1 for e in held)  # the fingers' force was measured
