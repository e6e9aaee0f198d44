"""One adaptive motion: the robot's step callback that moves the goal and swaps the weights.

At each look (``AdaptSettings.tracking_rate_hz`` of the robot's clock) perception finds the
target again and the constant-velocity filter (``langmp.perception.tracker``) moves the goal;
with re-generation on, a request for new weights goes out on its own thread whenever none is
in flight. Whenever the goal or the weights change, the rest of the motion is rolled out again
from the reference's position, velocity and phase at this tick (``langmp.dmp.resume``), checked
against the envelope, and handed to the robot, which applies it from the next tick. The control
loop never waits: a reply not yet released is simply not used yet.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from langmp.agent.adapt.metrics import per_dof_changes
from langmp.agent.adapt.records import MotionAdaptation
from langmp.agent.adapt.requests import Pending, WallPacer, submit
from langmp.agent.adapt.settings import AdaptSettings, LatencyMode
from langmp.arrays import FloatArray
from langmp.constants import YAW
from langmp.dmp import CartesianDMP
from langmp.dmp.resume import RunningDMP, resume_rollout
from langmp.errors import LangmpError
from langmp.perception.scene import SceneState
from langmp.perception.tracker import FilterConfig, TargetTracker
from langmp.policy.anchored import AnchoredPlan, anchor_plan
from langmp.policy.generator import MotionPlan
from langmp.robot import EndEffectorState, Robot
from langmp.safety import check_trajectory
from langmp.sim.reference import sample_at
from langmp.trajectory import CartesianTrajectory, without_settled_tail

Look = Callable[[SceneState | None], tuple[SceneState, float]]
"""One look: the scene merged with the last one, and the robot's clock (s) when it was taken."""
Regenerate = Callable[[SceneState, float], Callable[[], MotionPlan]]
"""From a look and the motion's phase, the request to send (it runs on a worker thread)."""
Record = Callable[..., None]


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
        look: Look,
        regenerate: Regenerate | None,
        record: Record,
        motion: MotionAdaptation,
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
        self.regenerate = regenerate
        self.record = record
        self.motion = motion
        self.original = RunningDMP.from_parameters(anchored.parameters, self.start_pose)
        self.running = self.original
        self.current = anchored.trajectory
        self.k0 = -1
        """The tick at which ``current``'s first sample was the reference."""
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
        self._request_s = 0.0
        self._sensing_s = 0.0
        """Wall time of the last look's camera frame and perception (not the control loop's)."""

    # --- the step callback ----------------------------------------------------------------

    def _t(self, k: int) -> float:
        """The reference's DMP time (s from the motion's start) at tick ``k``."""
        return float(
            min(self.current.times_s[0] + (k - self.k0) * self.dt_s, self.current.times_s[-1])
        )

    def on_step(self, k: int, state: EndEffectorState) -> CartesianTrajectory | None:
        now = (k + 1) * self.dt_s  # the motion's own clock: time since its first tick began
        changed = False
        sensing_s = 0.0
        self._request_s = 0.0
        if k % self.look_every == 0:
            changed |= self._look(k, now)
            sensing_s = self._sensing_s
        if self.pacer is not None:
            self.pacer.tick(now, sensing_s)
        started = time.monotonic()
        if self.pending is not None and self.pending.released(now):
            changed |= self._apply_reply(k, now)
            self._request(k, now)  # the next one at once, with the newest look
        self._request_s += time.monotonic() - started
        self._count_request_time()
        if not changed:
            return None
        return self._replace(k)

    def _look(self, k: int, now: float) -> bool:
        started = time.monotonic()
        scene, clock_s = self.look(self.last_scene)
        self._sensing_s = time.monotonic() - started
        self.last_scene = scene
        if self.start_clock_s is None:
            self.start_clock_s = clock_s - now
            self.motion.started_s = self.start_clock_s
            if self.settings.mode is LatencyMode.REAL_TIME:
                self.pacer = WallPacer(now, self.dt_s, self.settings.wall_s_per_sim_s)
        changed = False
        if self.tracker is not None:
            tracks = self.tracker.update(scene, now)
            goal = self._goal_from(tracks)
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
        started = time.monotonic()
        self._request(k, now)
        self._request_s += time.monotonic() - started
        return changed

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
        phase = self._t(k) / self.running.duration_s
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

    def _goal_from(self, tracks: dict[str, Any]) -> FloatArray:
        """The plan's goal anchored at the filtered positions (yaw as first seen)."""
        objects = tuple(
            replace(o, position_m=np.asarray(tracks[o.name].position_m, dtype=np.float64))
            if o.name in tracks
            else o
            for o in self.scene.objects
        )
        moved = replace(self.scene, objects=objects)
        return anchor_plan(self.plan, moved, float(self.start_pose[YAW])).goal

    def _apply_reply(self, k: int, now: float) -> bool:
        pending, self.pending = self.pending, None
        assert pending is not None
        try:
            plan = pending.result()
        except LangmpError as error:
            self.record(
                "adapt.reply", subtask=self.motion.subtask, tick=k, sim_s=self._clock(now),
                error=str(error),
            )  # fmt: skip
            return False
        weights = np.asarray(plan.weights, dtype=np.float64)
        if weights.shape != self.running.weights.shape:
            self.record(
                "adapt.reply", subtask=self.motion.subtask, tick=k, sim_s=self._clock(now),
                error=f"weights of shape {weights.shape}, the running DMP's are "
                f"{self.running.weights.shape}",
            )  # fmt: skip
            return False
        before = self.running.weights
        self.running = self.running.with_shape(weights)
        differs = not np.allclose(before, self.running.weights, atol=1e-9)
        self.motion.weight_updates += 1
        self.motion.shape_changes += int(differs)
        self.motion.swap_times_s.append(self._clock(now + self.dt_s))
        self.motion.swap_request_times_s.append(self._clock(pending.sent_s))
        self.motion.swap_changed.append(differs)
        self.record(
            "adapt.swap", subtask=self.motion.subtask, tick=k, sim_s=self._clock(now),
            requested_sim_s=self._clock(pending.sent_s), changed=differs,
            weights=[[round(float(v), 5) for v in row] for row in self.running.weights],
        )  # fmt: skip
        return differs

    def _clock(self, motion_s: float) -> float:
        return round((self.start_clock_s or 0.0) + motion_s, 4)

    def _replace(self, k: int) -> CartesianTrajectory | None:
        t = self._t(k)
        position = sample_at(self.current, np.array([t]))[0]
        velocity = hermite_velocity(self.current, t)
        try:
            rest = resume_rollout(
                self.running, t / self.running.duration_s, position, velocity,
                1.0 / self.rate_hz, self.dmp, start_time_s=t,
            )  # fmt: skip
        except LangmpError as error:
            self._refuse(k, str(error))
            return None
        if self.tolerance is not None:
            rest = without_settled_tail(rest, self.tolerance)
        report = check_trajectory(rest, self.robot.description.envelope, position)
        if not report.ok:
            self._refuse(k, report.summary())
            return None
        self.current, self.k0 = rest, k
        self.pieces.append((k, rest))
        return rest

    def _refuse(self, k: int, why: str) -> None:
        """Keep the motion that runs; its goal and weights stay the executed ones."""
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
        m = self.motion
        m.shaping_s = round(m.swap_times_s[-1] - m.first_request_s, 4) if m.swap_times_s else 0.0
        changes = per_dof_changes(
            self.original.weights, self.running.weights, self.running.goal,
            self.running.duration_s, self.start_pose, self.dmp,
        )  # fmt: skip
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
