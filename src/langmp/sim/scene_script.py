"""Scripted changes of the tabletop while the arm moves: a target that slides, an obstacle that
appears on the path or is taken away (the paper's Tables II and III).

A script is frozen data drawn from the seed; ``ScriptDriver`` plays it on a ``SimRobot`` every
control tick as a function of simulated time, so a snapshot restored to an earlier time replays
it exactly. A moving object is kinematic (its free joint's x, y and their velocities are set
each tick, or a fixed kind's body is moved) until the arm touches it; from then on physics
alone moves it. A parked obstacle waits below the floor, out of every camera's view. An
obstacle due to appear where it would overlap the arm or what the arm holds waits until it
would not: it appears on the way, as a person would set it down, never inside the robot.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Final

import mujoco
import numpy as np

from langmp.arrays import FloatArray
from langmp.sim.assets.panda import LINK_PREFIX
from langmp.sim.world import TABLE

if TYPE_CHECKING:
    from langmp.sim.robot import SimRobot


PARKED_M: Final = (0.4, 0.0, -2.0)
"""Where an absent obstacle waits: under the floor, which hides it from the cameras."""
TOUCH_MARGIN_M: Final = 0.005
"""How far apart an appearing obstacle's box and anything else's must be for it to appear."""
LIFTED_M: Final = 0.03
"""How far above its start an object counts as lifted (a script's ``after_lift`` clock)."""


def _after(lifted: str | None) -> str:
    return f" after the {lifted} is lifted" if lifted else ""


@dataclass(frozen=True)
class TargetMotion:
    """``object`` slides from ``start_s`` at ``speed_m_s`` along ``heading_rad`` (0: +x) for
    ``first_leg_s``; then it stops (``turn_rad`` None) or turns by ``turn_rad`` and goes on for
    ``second_leg_s``. Times are seconds of simulated time after the script starts, or, with
    ``after_lift``, after that object was first lifted ``LIFTED_M`` (so it moves while the arm
    carries something to it)."""

    object: str
    start_s: float
    speed_m_s: float
    heading_rad: float
    first_leg_s: float
    turn_rad: float | None = None
    second_leg_s: float = 0.0
    after_lift: str | None = None

    def offset_m(self, t_s: float) -> FloatArray:
        """Displacement (2,) from the start position at ``t_s``."""
        first = np.clip(t_s - self.start_s, 0.0, self.first_leg_s)
        d1 = np.array([math.cos(self.heading_rad), math.sin(self.heading_rad)])
        offset = self.speed_m_s * first * d1
        if self.turn_rad is not None:
            second = np.clip(t_s - self.start_s - self.first_leg_s, 0.0, self.second_leg_s)
            heading = self.heading_rad + self.turn_rad
            offset = offset + self.speed_m_s * second * np.array(
                [math.cos(heading), math.sin(heading)]
            )
        return np.asarray(offset, dtype=np.float64)

    def velocity_m_s(self, t_s: float) -> FloatArray:
        """Velocity (2,) at ``t_s``."""
        since = t_s - self.start_s
        if 0.0 <= since < self.first_leg_s:
            heading = self.heading_rad
        elif self.turn_rad is not None and 0.0 <= since - self.first_leg_s < self.second_leg_s:
            heading = self.heading_rad + self.turn_rad
        else:
            return np.zeros(2)
        return self.speed_m_s * np.array([math.cos(heading), math.sin(heading)])

    @property
    def end_s(self) -> float:
        return self.start_s + self.first_leg_s + (self.second_leg_s if self.turn_rad else 0.0)

    def describe(self) -> str:
        then = (
            "then stops"
            if self.turn_rad is None
            else f"then turns {math.degrees(self.turn_rad):+.0f} deg for {self.second_leg_s:.1f} s"
        )
        return (
            f"{self.object} moves at {100 * self.speed_m_s:.1f} cm/s heading "
            f"{math.degrees(self.heading_rad):.0f} deg from t={self.start_s:.1f} s"
            f"{_after(self.after_lift)} for "
            f"{self.first_leg_s:.1f} s, {then}"
        )


class ObstacleChange(enum.Enum):
    APPEARS = "appears"
    REMOVED = "removed"


@dataclass(frozen=True)
class ObstacleEvent:
    """At ``time_s`` the obstacle ``object`` appears at its scene pose (parked until then), or
    is removed from it (parked from then on); with ``after_lift``, ``time_s`` counts from that
    object's first lift (as ``TargetMotion``)."""

    object: str
    change: ObstacleChange
    time_s: float
    after_lift: str | None = None

    def present(self, t_s: float) -> bool:
        before = t_s < self.time_s
        return before if self.change is ObstacleChange.REMOVED else not before

    def describe(self) -> str:
        return (
            f"{self.object} {self.change.value} at t={self.time_s:.1f} s{_after(self.after_lift)}"
        )


@dataclass(frozen=True)
class SceneScript:
    """What changes during an episode (empty: a static scene)."""

    motions: tuple[TargetMotion, ...] = ()
    events: tuple[ObstacleEvent, ...] = ()

    def describe(self) -> str:
        return "; ".join([m.describe() for m in self.motions] + [e.describe() for e in self.events])


def draw_motion(
    object_name: str,
    seed: int,
    *,
    toward: tuple[float, float] | None = None,
    after_lift: str | None = None,
) -> TargetMotion:
    """A motion drawn from ``seed``: start 0.3-1.5 s, 2-4 cm/s, a heading within 60 deg of the
    direction ``toward`` (say, to the table's center, so the target stays on the table) or any,
    for 1.5-3 s, then a stop or a turn of 60-120 deg either way for 1-2 s (at most 20 cm)."""
    rng = np.random.default_rng([seed, 1313])
    base = 0.0 if toward is None else math.atan2(toward[1], toward[0])
    spread = math.pi if toward is None else math.pi / 3
    turns = bool(rng.random() < 0.5)
    return TargetMotion(
        object_name,
        start_s=float(rng.uniform(0.3, 1.5)),
        speed_m_s=float(rng.uniform(0.02, 0.04)),
        heading_rad=float(base + rng.uniform(-spread, spread)),
        first_leg_s=float(rng.uniform(1.5, 3.0)),
        turn_rad=float(rng.choice([-1, 1]) * rng.uniform(math.pi / 3, 2 * math.pi / 3))
        if turns
        else None,
        second_leg_s=float(rng.uniform(1.0, 2.0)) if turns else 0.0,
        after_lift=after_lift,
    )


def draw_event(
    object_name: str, change: ObstacleChange, seed: int, *, after_lift: str | None = None
) -> ObstacleEvent:
    """An obstacle change drawn from ``seed`` 0.2-0.8 s after the script's clock starts."""
    rng = np.random.default_rng([seed, 1314])
    return ObstacleEvent(object_name, change, float(rng.uniform(0.2, 0.8)), after_lift)


class ScriptDriver:
    """Plays a ``SceneScript`` on a ``SimRobot`` from the moment it is attached."""

    def __init__(self, robot: SimRobot, script: SceneScript) -> None:
        self.robot = robot
        self.script = script
        world = robot.world
        self.t0_s = world.time_s
        model = world.model
        poses = world.object_poses()
        self._start_xy = {m.object: poses[m.object].position_m[:2].copy() for m in script.motions}
        self._scene_pos = {e.object: poses[e.object].position_m.copy() for e in script.events}
        self._scene_quat = {e.object: poses[e.object].quat_wxyz.copy() for e in script.events}
        names = world.entity_names
        self._robot_entities = {i for i, n in enumerate(names) if n.startswith(LINK_PREFIX)}
        self._entity = {n: i for i, n in enumerate(names)}
        lifted = {m.after_lift for m in script.motions} | {e.after_lift for e in script.events}
        self._lift_z = {n: float(poses[n].position_m[2]) for n in lifted if n is not None}
        self._lifted_at: dict[str, float] = {}
        """Script time at which each ``after_lift`` object was first lifted."""
        self._released: set[str] = set()
        self._present: dict[str, bool] = {}
        self.event_times_s: dict[str, float] = {}
        """Simulated time (the robot's clock) at which each obstacle change happened."""
        self._joint: dict[str, tuple[int, int] | None] = {}
        for name in {*self._start_xy, *self._scene_pos}:
            try:
                joint = model.joint(f"{name}/free")
            except KeyError:
                self._joint[name] = None
            else:
                self._joint[name] = (int(joint.qposadr[0]), int(joint.dofadr[0]))
        self._body = {name: model.body(name).id for name in self._joint}
        self.apply()

    def attach(self) -> None:
        self.robot.add_tick_listener(self._on_tick, every_s=self.robot.world.config.timestep_s)

    def detach(self) -> None:
        self.robot.remove_tick_listener(self._on_tick)

    def time_s(self) -> float:
        """Seconds of simulated time since the script started."""
        return self.robot.world.time_s - self.t0_s

    def _on_tick(self, _robot: object) -> None:
        self.apply()

    def _touched_by_robot(self, name: str) -> bool:
        entity = self._entity.get(name)
        for (a, b), _ in self.robot.world.contacts.active_pairs():
            if (a == entity and b in self._robot_entities) or (
                b == entity and a in self._robot_entities
            ):
                return True
        return False

    def _clock_s(self, t: float, after_lift: str | None) -> float:
        """Time on an item's own clock: script time, or time since ``after_lift`` was lifted
        (-inf before)."""
        if after_lift is None:
            return t
        return t - self._lifted_at.get(after_lift, np.inf)

    def _watch_lifts(self, t: float) -> None:
        if not self._lift_z:
            return
        poses = self.robot.world.object_poses()
        for name, z0 in self._lift_z.items():
            if name in self._lifted_at and t < self._lifted_at[name]:
                del self._lifted_at[name]  # a restore went back before the lift
            if name not in self._lifted_at and poses[name].position_m[2] > z0 + LIFTED_M:
                self._lifted_at[name] = t

    def apply(self) -> None:
        """Put every scripted object where the script has it now."""
        now = self.time_s()
        self._watch_lifts(now)
        data, model = self.robot.world.data, self.robot.world.model
        for motion in self.script.motions:
            name = motion.object
            t = self._clock_s(now, motion.after_lift)
            if t < motion.start_s:
                self._released.discard(name)  # a restore went back before the motion
                continue
            if name in self._released or t > motion.end_s + 0.5:
                continue
            if self._touched_by_robot(name):
                self._released.add(name)
                continue
            xy = self._start_xy[name] + motion.offset_m(t)
            joint = self._joint[name]
            if joint is None:
                model.body_pos[self._body[name]][:2] = xy
            else:
                q, v = joint
                data.qpos[q : q + 2] = xy
                data.qvel[v : v + 2] = motion.velocity_m_s(t)
        for event in self.script.events:
            present = event.present(self._clock_s(now, event.after_lift))
            previous = self._present.get(event.object)
            if previous == present and present:
                continue
            if present and previous is not True and self._would_touch(event.object):
                present = False  # it waits until it can stand there without touching anything
            self._place(event.object, present)  # a parked obstacle is held there every tick
            if previous is not None and previous != present:  # a change, not the first placement
                if present is (event.change is ObstacleChange.APPEARS):
                    self.event_times_s[event.object] = self.robot.world.time_s
                else:
                    self.event_times_s.pop(event.object, None)  # a restore undid it
            self._present[event.object] = present
        mujoco.mj_kinematics(model, data)

    def _would_touch(self, name: str) -> bool:
        """Whether ``name`` set at its scene pose now would overlap anything but the table (the
        geoms' world-aligned bounding boxes, ``TOUCH_MARGIN_M`` apart)."""
        world = self.robot.world
        model, data = world.model, world.data
        self._place(name, True)
        mujoco.mj_kinematics(model, data)
        low, high = _geom_boxes(model, data)
        self._place(name, False)
        mujoco.mj_kinematics(model, data)
        own = world.geom_entity == self._entity[name]
        others = ~own & (world.geom_entity != self._entity[TABLE]) & (model.geom_bodyid != 0)
        if not np.any(own) or not np.any(others):
            return False
        lo, hi = low[own].min(axis=0) - TOUCH_MARGIN_M, high[own].max(axis=0) + TOUCH_MARGIN_M
        overlap = np.all((low[others] <= hi) & (high[others] >= lo), axis=1)
        return bool(np.any(overlap))

    def _place(self, name: str, present: bool) -> None:
        data, model = self.robot.world.data, self.robot.world.model
        position = self._scene_pos[name] if present else np.array(PARKED_M)
        joint = self._joint[name]
        if joint is None:
            model.body_pos[self._body[name]] = position
            return
        q, v = joint
        data.qpos[q : q + 3] = position
        data.qpos[q + 3 : q + 7] = self._scene_quat[name]
        data.qvel[v : v + 6] = 0.0


def _geom_boxes(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[FloatArray, FloatArray]:
    """Every geom's world-aligned bounding box (ngeom, 3) low and high corners, from its local
    box ``geom_aabb`` and its pose."""
    center_local, half_local = model.geom_aabb[:, :3], model.geom_aabb[:, 3:]
    rotation = data.geom_xmat.reshape(-1, 3, 3)
    center = data.geom_xpos + np.einsum("gij,gj->gi", rotation, center_local)
    half = np.einsum("gij,gj->gi", np.abs(rotation), half_local)
    return center - half, center + half
