"""One adaptive motion: the robot's step callback that follows the target, lifts the motion over
an obstacle on the way and installs re-generated plans.

At each look (``AdaptSettings.tracking_rate_hz`` of the robot's clock) perception finds the
target again and the constant-velocity filter (``langmp.perception.tracker``) moves the goal;
the reactive layer (``langmp.agent.adapt.reactive``) bends the rest of the motion around an
obstacle the plan did not know, at that same look; with re-generation on, a request for a new
plan goes out on its own thread whenever none is in flight, and its reply replaces weights,
gripper, duration and goal offsets. Whenever any of them changes, the rest of the motion is
rolled out again from the reference's position, velocity and phase at this tick
(``langmp.dmp.resume``), checked against the envelope, and handed to the robot, which applies it
from the next tick. The control loop never waits: a reply not yet released is simply not used
yet.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from langmp.agent.adapt.looks import Look, LooksUnavailableError, ProcessLooks
from langmp.agent.adapt.metrics import per_dof_changes
from langmp.agent.adapt.reactive import (
    Carried,
    ReactiveLift,
    lift_needed_m,
    unplanned_objects,
)
from langmp.agent.adapt.records import MotionAdaptation
from langmp.agent.adapt.requests import Pending, WallPacer, submit
from langmp.agent.adapt.settings import AdaptSettings, LatencyMode
from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, YAW
from langmp.dmp import CartesianDMP, cartesian_rollout
from langmp.dmp.resume import RunningDMP, resume_rollout
from langmp.errors import LangmpError, PlanningError
from langmp.perception.scene import SceneState
from langmp.perception.tracker import FilterConfig, TargetTracker
from langmp.policy.anchored import AnchoredPlan, anchor_plan
from langmp.policy.generator import MotionPlan
from langmp.robot import EndEffectorState, Robot
from langmp.safety import check_trajectory
from langmp.sim.reference import sample_at
from langmp.trajectory import CartesianTrajectory, without_settled_tail

InlineLook = Callable[[SceneState | None], tuple[SceneState, float]]
"""One look taken on the control thread: the scene merged with the last one, and the robot's
clock (s) when it was taken."""
Took = Callable[[Look], tuple[SceneState, float]]
"""What a look from the look process becomes on the control thread: the scene it leaves and
the robot's clock (s) when it was captured."""
Regenerate = Callable[[SceneState, float], Callable[[], MotionPlan]]
"""From a look and the motion's phase, the request to send (it runs on a worker thread)."""
Record = Callable[..., None]
MAX_LEAD_S = 1.5
"""The furthest ahead a moving target is predicted (its filter's velocity, held)."""
RESUME_WINDOW = 0.25
"""How far (in phase) past the running phase a new plan is searched for the arm's place."""
RESUME_TIE_M = 0.002
Announce = Callable[[str], None]
"""One line for the console about an adaptation event."""


def hermite_velocity(trajectory: CartesianTrajectory, t_s: float) -> FloatArray:
    """The reference's velocity (5,) at ``t_s``: the derivative of the cubic Hermite curve the
    robot tracks (``langmp.sim.reference.sample_at``), so a replacement starts on its slope."""
    knots = trajectory.times_s
    t = float(np.clip(t_s, knots[0], knots[-1]))
    i = int(np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2))
    h = float(knots[i + 1] - knots[i])
    s = (t - knots[i]) / h
    p0, p1 = trajectory.positions[i], trajectory.positions[i + 1]
    m0, m1 = trajectory.velocities[i] * h, trajectory.velocities[i + 1] * h
    d00, d10 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1
    d01, d11 = -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    return np.asarray((d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / h)


class AdaptiveMotion:
    """The ``on_step`` of one motion; ``finish`` closes its record."""

    def __init__(
        self,
        robot: Robot[Any],
        anchored: AnchoredPlan,
        start_pose: FloatArray,
        scene: SceneState,
        *,
        dmp: CartesianDMP,
        rollout_rate_hz: float,
        settle_tolerance: tuple[float, ...] | None,
        settings: AdaptSettings,
        look: InlineLook,
        regenerate: Regenerate | None,
        record: Record,
        motion: MotionAdaptation,
        involved: tuple[str, ...] = (),
        predicted: tuple[str, ...] = (),
        announce: Announce | None = None,
        process_looks: tuple[ProcessLooks, Took] | None = None,
    ) -> None:
        self.robot = robot
        self.plan: MotionPlan = anchored.plan
        self.scene = scene
        self.start_pose = np.asarray(start_pose, dtype=np.float64)
        self.dmp = dmp
        self.rate_hz = rollout_rate_hz
        self.tolerance = None if settle_tolerance is None else np.asarray(settle_tolerance)
        self.settings = settings
        self.look = look
        self.process_looks = process_looks
        """Real time on a robot that can capture: looks rendered and perceived in a process of
        their own (``langmp.agent.adapt.looks``)."""
        self._look_pending: Pending[Look] | None = None
        self._look_due = False
        self.regenerate = regenerate
        self.record = record
        self.announce = announce or (lambda line: None)
        self.motion = motion
        self.original = RunningDMP.from_parameters(anchored.parameters, self.start_pose)
        self.running = self.original
        self.executed = (self.original, self.plan)
        """The DMP and plan ``current`` was rolled out from: what a refused change reverts to."""
        self.current = anchored.trajectory
        self.k0 = -1
        """The tick at which ``current``'s first sample was the reference."""
        self.phase0 = 0.0
        """The phase (t / T) of ``current``'s first sample."""
        self.piece_duration_s = self.running.duration_s
        """The T ``current`` was rolled out with."""
        self.involved = (*involved, *self.plan.goal_anchor.objects)
        self.predicted = predicted
        """Targets whose motion is predicted to the end of the shape (the subtask's ``TO``
        target: what the hand carries something to; never what the hand itself pushes)."""
        self.reactive = ReactiveLift(Carried.of(scene, robot.description.tool))
        self._left_to_model: set[str] = set()
        """Obstacles at the goal, recorded once as left to the re-generation."""
        self.dt_s = 1.0 / robot.control_rate_hz
        self.look_every = max(1, round(robot.control_rate_hz / settings.tracking_rate_hz))
        objects = self.plan.goal_anchor.objects
        names = [n for n in objects if n in scene.names and n != scene.held_object]
        self.tracker = (
            TargetTracker(scene, names, 0.0, FilterConfig())
            if names and self.plan.goal_anchor.point_m is None
            else None
        )
        self.pending: Pending[MotionPlan] | None = None
        self.last_scene: SceneState | None = scene
        self.start_clock_s: float | None = None
        self.pacer: WallPacer | None = None
        self.pieces: list[tuple[int, CartesianTrajectory]] = [(-1, anchored.trajectory)]
        self._steering_new = False
        self._resume_phase: float | None = None
        """Where a reply just installed resumes (``_phase_on_new_plan``)."""
        self._asked_s: float | None = None
        """The request time of a reply just installed (the reactive layer may hand over)."""
        self._request_s = 0.0
        self._sensing_s = 0.0
        """Control-thread time in perception this tick: an inline look, or a capture sent and a
        perceived look received (what the look leads to, tracking and reacting, is not)."""

    # --- the step callback ----------------------------------------------------------------

    def _t(self, k: int) -> float:
        """The reference's DMP time (s from the motion's start) at tick ``k``."""
        return float(
            min(self.current.times_s[0] + (k - self.k0) * self.dt_s, self.current.times_s[-1])
        )

    def _phase(self, k: int) -> float:
        """The running DMP's phase (t / T) at tick ``k``."""
        return self.phase0 + (self._t(k) - self.current.times_s[0]) / self.piece_duration_s

    def on_step(self, k: int, state: EndEffectorState) -> CartesianTrajectory | None:
        now = (k + 1) * self.dt_s  # the motion's own clock: time since its first tick began
        changed = False
        self._request_s = 0.0
        if self.pacer is None and self.settings.mode is LatencyMode.REAL_TIME:
            self.pacer = WallPacer(now, self.dt_s, self.settings.wall_s_per_sim_s)

        self._sensing_s = 0.0
        if self.process_looks is not None:
            changed |= self._look_captured(k, now)
        elif k % self.look_every == 0:
            started = time.monotonic()
            scene, clock_s = self.look(self.last_scene)
            self._sensing_s = time.monotonic() - started
            changed |= self._take_look(k, now, scene, clock_s, now)
        if self.pacer is not None:
            self.pacer.tick(now, self._sensing_s)
        started = time.monotonic()
        if self.pending is not None and self.pending.released(now):
            changed |= self._apply_reply(k, now)
            self._request(k, now)  # the next one at once, with the newest look
        self._request_s += time.monotonic() - started
        self._count_request_time()
        if not changed:
            return None
        return self._replace(k)

    def _look_captured(self, k: int, now: float) -> bool:
        """Take a look the look process has perceived, and capture the next one when it is due
        (at once, if the last one overran its period). Without the process, looks go inline."""
        assert self.process_looks is not None
        looks, took = self.process_looks
        changed = False
        pending = self._look_pending
        if pending is not None and pending.arrived:
            self._look_pending = None
            started = time.monotonic()
            try:
                scene, clock_s = took(pending.result())
            except LooksUnavailableError as error:
                return self._looks_inline(k, str(error))
            self._sensing_s += time.monotonic() - started
            changed = self._take_look(k, now, scene, clock_s, pending.sent_s)
        self._look_due |= k % self.look_every == 0
        if self._look_due and self._look_pending is None:
            started = time.monotonic()
            try:
                self._look_pending = looks.start(self.last_scene, now)
            except LooksUnavailableError as error:
                return self._looks_inline(k, str(error)) or changed
            self._sensing_s += time.monotonic() - started
            self._look_due = False
        return changed

    def _looks_inline(self, k: int, why: str) -> bool:
        self.process_looks = None
        self.record("adapt.look", subtask=self.motion.subtask, tick=k, error=why,
                    then="looks taken inline")  # fmt: skip
        return False

    def _take_look(
        self, k: int, now: float, scene: SceneState, clock_s: float, seen_s: float
    ) -> bool:
        """Use a look taken at ``seen_s`` (the motion's clock; ``clock_s`` the robot's)."""
        self.last_scene = scene
        self.motion.looks += 1
        if self.start_clock_s is None:
            self.start_clock_s = clock_s - seen_s
            self.motion.started_s = self.start_clock_s
        changed = False
        if self.tracker is not None:
            tracks = self.tracker.update(scene, seen_s)
            goal = self._goal_from_plan(self.plan, tracks, self._lead_s(k, now - seen_s))
            if float(np.linalg.norm(goal[:3] - self.running.goal[:3])) > (
                self.settings.goal_deadband_m
            ):
                self.running = self.running.with_goal(goal)
                self.motion.goal_updates += 1
                self.record(
                    "adapt.goal",
                    subtask=self.motion.subtask,
                    tick=k,
                    sim_s=self._clock(now),
                    goal=[round(float(v), 5) for v in goal],
                )
                changed = True
        changed |= self._react(k, now, scene)
        started = time.monotonic()
        self._request(k, now)
        self._request_s += time.monotonic() - started
        return changed

    def _react(self, k: int, now: float, scene: SceneState) -> bool:
        """Lift the rest of the motion over what this look shows on the way that the plan did
        not know, and stop lifting over what is gone; True if the rest must be rolled out
        again."""
        gone = self.reactive.forget([n for n in self.reactive.avoided if n not in scene.names])
        if gone:
            self._react_event(k, now, f"{', '.join(gone)} gone: no longer lifted over", gone)
        rest = self._rest_of_current(k)
        threats = []
        for obj in self.reactive.threats(unplanned_objects(self.scene, scene, self.involved),
                                         rest):  # fmt: skip
            if lift_needed_m(rest[-1:], self.reactive.carried, (obj,))[0] > 0.0:
                if obj.name not in self._left_to_model:
                    self._left_to_model.add(obj.name)
                    self._react_event(
                        k, now, f"{obj.name} stands where the motion ends: left to the "
                        "re-generation", (obj.name,),
                    )  # fmt: skip
                continue
            threats.append(obj)
        if not threats:
            return bool(gone)
        self.reactive.add(threats, now)
        names = tuple(o.name for o in threats)
        self.motion.reactions += 1
        self._steering_new = True
        self._react_event(k, now, f"{', '.join(names)} on the way: lifting over it", names)
        return True

    def _react_event(self, k: int, now: float, what: str, names: tuple[str, ...]) -> None:
        self.record(
            "adapt.react", subtask=self.motion.subtask, tick=k, sim_s=self._clock(now),
            objects=list(names), what=what,
        )  # fmt: skip
        self.announce(f"adapt {self._clock(now):.2f} s, {self.motion.subtask}: {what}")

    def _rest_of_current(self, k: int) -> FloatArray:
        """The poses (N, 5) of ``current`` still to come from tick ``k`` (at least the last)."""
        keep = self.current.times_s >= self._t(k) - 1e-12
        keep[-1] = True
        return np.asarray(self.current.positions[keep])

    def _count_request_time(self) -> None:
        """The control loop's time in the request path this tick (send, poll, take a reply):
        more than one control period is a tick that waited on a model."""
        period = self.pacer.period_s if self.pacer is not None else self.dt_s
        self.motion.longest_request_path_ms = max(
            self.motion.longest_request_path_ms, round(1e3 * self._request_s, 3)
        )
        if self._request_s > period:
            self.motion.request_stalls += 1

    def _request(self, k: int, now: float) -> None:
        """Ask for new weights from the last look, unless a request is in flight or the
        forcing has ended (phase 1: the shape is done, only the spring remains)."""
        phase = self._phase(k)
        if self.regenerate is None or self.pending is not None or phase >= 1.0:
            return
        assert self.last_scene is not None
        call = self.regenerate(self.last_scene, phase)
        self.pending = submit(call, now, self.settings.model_latency_s)
        if not self.motion.requests:
            self.motion.first_request_s = self._clock(now)
        self.motion.requests += 1
        self.record(
            "adapt.request", subtask=self.motion.subtask, tick=k, sim_s=self._clock(now),
            phase=round(phase, 4),
        )  # fmt: skip

    def _lead_s(self, k: int, age_s: float = 0.0) -> float:
        """How far ahead a moving target is predicted: to the end of the motion's shape
        (phase 1, where a release or a contact happens), from a look ``age_s`` old, at most
        ``MAX_LEAD_S``."""
        remaining = max(0.0, 1.0 - self._phase(k)) * self.running.duration_s
        return float(min(remaining + age_s, MAX_LEAD_S))

    def _goal_from_plan(
        self, plan: MotionPlan, tracks: dict[str, Any], lead_s: float
    ) -> FloatArray:
        """``plan``'s goal anchored at its targets as filtered, those of ``predicted`` where the
        filter predicts them ``lead_s`` on (in the plane; yaw as first seen)."""

        def where(name: str) -> FloatArray:
            track = tracks[name]
            position = np.array(track.position_m, dtype=np.float64)
            if name in self.predicted:
                position[:2] += lead_s * np.asarray(track.velocity_m_s[:2])
            return position

        objects = tuple(
            replace(o, position_m=where(o.name)) if o.name in tracks else o
            for o in self.scene.objects
        )
        moved = replace(self.scene, objects=objects)
        return anchor_plan(plan, moved, float(self.start_pose[YAW])).goal

    def _apply_reply(self, k: int, now: float) -> bool:
        pending, self.pending = self.pending, None
        assert pending is not None
        try:
            plan = pending.result()
            weights = np.asarray(plan.weights, dtype=np.float64)
            if weights.shape != self.running.weights.shape:
                raise PlanningError(
                    f"weights of shape {weights.shape}, the running DMP's are "
                    f"{self.running.weights.shape}"
                )
            goal = self._goal_of(plan, k)
        except LangmpError as error:
            self.record(
                "adapt.reply", subtask=self.motion.subtask, tick=k, sim_s=self._clock(now),
                error=str(error),
            )  # fmt: skip
            return False
        before = self.running
        self.plan = plan
        self.running = RunningDMP(weights, goal, plan.duration_s, before.gripper_start)
        what = _what_changed(before, self.running)
        differs = bool(what)
        self._resume_phase = self._phase_on_new_plan(k) if differs else None
        self.motion.weight_updates += 1
        self.motion.shape_changes += int(differs)
        self.motion.swap_times_s.append(self._clock(now + self.dt_s))
        self.motion.swap_request_times_s.append(self._clock(pending.sent_s))
        self.motion.swap_changed.append(differs)
        self._asked_s = pending.sent_s
        self.record(
            "adapt.swap", subtask=self.motion.subtask, tick=k, sim_s=self._clock(now),
            requested_sim_s=self._clock(pending.sent_s), changed=differs, what=list(what),
            duration_s=round(plan.duration_s, 4), goal=[round(float(v), 5) for v in goal],
            weights=[[round(float(v), 5) for v in row] for row in self.running.weights],
        )  # fmt: skip
        if differs:
            self.announce(
                f"adapt {self._clock(now):.2f} s, {self.motion.subtask}: new plan from the look "
                f"at {self._clock(pending.sent_s):.2f} s changes {', '.join(what)}"
            )
        return differs

    def _phase_on_new_plan(self, k: int) -> float:
        """Where the arm is on the new plan: the phase at which the plan's own motion (from the
        subtask's start) comes nearest the reference now (the latest such phase within
        ``RESUME_TIE_M``, so a plan that rests at its end does not start its rest again). It is
        searched from the earlier of the running phase and the time elapsed over the new T
        (a detour's longer plan reaches the same place at a lower phase; the elapsed time only
        grows, so a motion never runs back for ever) to ``RESUME_WINDOW`` past the later."""
        running, old = self.running, self._phase(k)
        by_time = self._t(k) / running.duration_s
        lo = max(0.0, min(old, by_time))
        hi = min(1.0, max(old, by_time) + RESUME_WINDOW)
        whole = cartesian_rollout(
            running.parameters, self.start_pose, self.dmp, dt_s=1.0 / self.rate_hz
        )
        phases = (whole.times_s - whole.times_s[0]) / running.duration_s
        window = (phases >= lo) & (phases <= hi)
        if not np.any(window):
            return float(np.clip(old, 0.0, 1.0))
        here = sample_at(self.current, np.array([self._t(k)]))[0, :3]
        distance = np.linalg.norm(whole.positions[window, :3] - here, axis=1)
        nearest = np.flatnonzero(distance <= distance.min() + RESUME_TIE_M)[-1]
        return float(phases[window][nearest])

    def _goal_of(self, plan: MotionPlan, k: int) -> FloatArray:
        """``plan``'s goal, anchored where the tracked target is now (else as planned)."""
        if self.tracker is not None:
            return self._goal_from_plan(plan, self.tracker.tracks, self._lead_s(k))
        return anchor_plan(plan, self.scene, float(self.start_pose[YAW])).goal

    def _clock(self, motion_s: float) -> float:
        return round((self.start_clock_s or 0.0) + motion_s, 4)

    def _replace(self, k: int) -> CartesianTrajectory | None:
        t = self._t(k)
        phase = self._phase(k) if self._resume_phase is None else self._resume_phase
        self._resume_phase = None
        position = sample_at(self.current, np.array([t]))[0]
        velocity = hermite_velocity(self.current, t)

        try:
            rest = resume_rollout(
                self.running, phase, position, velocity, 1.0 / self.rate_hz, self.dmp,
                start_time_s=t,
            )  # fmt: skip
        except LangmpError as error:
            self._refuse(k, str(error))
            return None
        if self.tolerance is not None:
            rest = without_settled_tail(rest, self.tolerance)
        if self._asked_s is not None:
            handed = self.reactive.hand_back(self._asked_s, rest)
            self._asked_s = None
            if handed:
                self._react_event(
                    k, (k + 1) * self.dt_s,
                    f"the new plan clears {', '.join(handed)}: no longer lifted over", handed,
                )  # fmt: skip
        rest, lift = self.reactive.apply(rest)
        if self._steering_new and lift is None:
            self._steering_new = False
            self._react_event(
                k, (k + 1) * self.dt_s, "no lift within the limits clears it before the goal",
                tuple(self.reactive.avoided),
            )  # fmt: skip
        report = check_trajectory(rest, self.robot.description.envelope, position)
        if not report.ok:
            self._refuse(k, report.summary())
            return None
        self.current, self.k0 = rest, k
        self.phase0, self.piece_duration_s = phase, self.running.duration_s
        self.executed = (self.running, self.plan)
        self.pieces.append((k, rest))
        if self._steering_new:
            self.motion.reaction_times_s.append(self._clock((k + 1) * self.dt_s))
            self._steering_new = False
        return rest

    def _refuse(self, k: int, why: str) -> None:
        """Keep the motion that runs; its goal and weights stay the executed ones."""
        self.running, self.plan = self.executed
        self.motion.refused += 1
        self.record("adapt.refused", subtask=self.motion.subtask, tick=k, reason=why[:300])
        return None

    # --- the end of the motion ------------------------------------------------------------

    def finish(self, ticks: int) -> None:
        """Close the record: drop what is still in flight, measure the change of shape."""
        self.motion.ended_s = (self.start_clock_s or 0.0) + ticks * self.dt_s
        if self.pending is not None:
            self.motion.dropped += 1
            self.record(
                "adapt.dropped", subtask=self.motion.subtask,
                sim_s=round(self.motion.ended_s, 4), arrived=self.pending.arrived,
                reason="the motion ended before the reply was released",
            )  # fmt: skip
            self.pending = None
        if self.pacer is not None:
            self.motion.late_ticks = self.pacer.late_ticks
            self.motion.stalled_ticks = self.pacer.stalled_ticks
            self.motion.perception_late_ticks = self.pacer.perception_late_ticks
        m = self.motion
        m.shaping_s = round(m.swap_times_s[-1] - m.first_request_s, 4) if m.swap_times_s else 0.0
        changes = per_dof_changes(self.pieces[0][1], self.executed_reference())
        self.motion.per_dof_diff = [round(v, 6) for v in changes.plain]
        self.motion.per_dof_dtw_diff = [round(v, 6) for v in changes.warped]

    def executed_reference(self) -> CartesianTrajectory:
        """The reference the robot tracked, stitched from the pieces at their switch times."""
        times, positions, velocities, accelerations = [], [], [], []
        for (k, piece), nxt in zip(self.pieces, [*self.pieces[1:], None], strict=True):
            end = np.inf if nxt is None else piece.times_s[0] + (nxt[0] - k) * self.dt_s
            keep = piece.times_s < end - 1e-12
            times.append(piece.times_s[keep])
            positions.append(piece.positions[keep])
            velocities.append(piece.velocities[keep])
            accelerations.append(piece.accelerations[keep])
        return CartesianTrajectory(
            np.concatenate(times),
            np.concatenate(positions),
            np.concatenate(velocities),
            np.concatenate(accelerations),
        )


def _what_changed(before: RunningDMP, after: RunningDMP) -> tuple[str, ...]:
    """Which parts of a plan a reply changed, in words."""
    what = []
    if not np.allclose(before.weights[:GRIPPER], after.weights[:GRIPPER], atol=1e-9):
        what.append("shape")
    if not np.allclose(before.weights[GRIPPER], after.weights[GRIPPER], atol=1e-9):
        what.append("gripper")
    if abs(before.duration_s - after.duration_s) >= 0.05:
        what.append(f"duration {before.duration_s:.1f} -> {after.duration_s:.1f} s")
    if not np.allclose(before.goal, after.goal, atol=1e-3):
        what.append("goal")
    return tuple(what)
