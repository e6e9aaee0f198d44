"""The safety envelope: checked before anything moves; refuse with a report, or clamp on request.

Pure functions of a ``CartesianTrajectory`` and a ``SafetyEnvelope``, usable by any robot: each
robot describes its own envelope (``RobotDescription.envelope``), with its arm's reach passed in
as an ``ArmReach``; nothing here knows which arm it is. A violation names the sample, its
time, the DoF or limit and by how much it is exceeded. ``clamp_trajectory`` clips positions
into the workspace and slows the whole trajectory down uniformly until speed and acceleration
fit; its report lists what changed.

Position limits are checked on the path a robot tracks, not only at the samples: the cubic
Hermite interpolant of positions and velocities (``hermite_critical_poses``), whose extremum in
each coordinate on each segment is found in closed form. ``clamp_trajectory`` picks velocities
that keep that path inside (monotone tangents, then straight segments where needed). The box
and the floor are exact this way; curved limits (reach, wrist reach, wrist yaw) are checked where
a coordinate peaks and at the 500 Hz ticks between 100 Hz samples (``BETWEEN_FRACTIONS``).

Speed and acceleration are checked on the given derivatives *and* on the positions themselves,
because the robot tracks the positions (``SimRobot`` interpolates positions with the given
velocities; it never reads the accelerations):

- *between samples*: ``|p[i+1] - p[i]| / h`` is the mean speed over a segment, so any motion
  through the samples reaches at least that speed; the second divided difference of positions is
  a weighted mean of the acceleration over two segments (Peano kernel), so any motion reaches at
  least that acceleration. Neither can refuse a trajectory whose true motion is inside the limits.
- *mismatch*: a motion whose acceleration stays within ``max_accel_m_s2`` has a mean speed over a
  segment within ``max_accel_m_s2 * h / 2`` of its velocity at either end. A larger gap means the
  given velocities do not belong to the positions (or the acceleration limit is broken inside the
  segment), and the interpolated reference would jerk.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator

from langmp.angles import unwrap_near
from langmp.constants import GRIPPER, TCP_MIN_HEIGHT_M, YAW
from langmp.errors import SafetyViolationError
from langmp.orientation import (
    angle_between_rad,
    angular_velocity_rad_s,
    tilt_rad,
    tool_quaternion,
    turned_about_z,
)
from langmp.trajectory import CartesianTrajectory

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ArmReach:
    """Where the wrist centre of a downward-pointing gripper is, and how far it may be from the
    shoulder: the reach model of a 7-DoF arm with a wrist offset (Panda-like).

    The wrist centre sits ``wrist_lift_m`` above the TCP and ``wrist_offset_m`` closer to the
    base axis; ``shoulder_height_m`` is the shoulder (joint 2 axis) above the base origin.
    Beyond ``max_wrist_reach_m`` from the shoulder, differential IK stops tracking.
    """

    shoulder_height_m: float
    wrist_lift_m: float
    wrist_offset_m: float
    max_wrist_reach_m: float


@dataclass(frozen=True)
class SafetyEnvelope:
    """Limits on the end-effector reference (base frame, TCP = point between the finger pads).

    ``table_height_m`` is the table top's z in the base frame (0 when the base stands on it);
    ``min_height_m`` is the lowest TCP height above it. Speed limits are on the norm of the
    linear velocity and on |yaw rate|. ``max_reach_m`` bounds the TCP's horizontal distance from
    the base axis; ``arm_reach``, when given, also bounds the wrist centre's distance from the
    shoulder (``wrist_reach_m``), which the box alone cannot: it lets through poses the arm
    cannot reach. ``yaw_from_azimuth_range_rad``, when given, bounds ``yaw - atan2(y, x)``:
    for an arm whose last joint turns the hand, the joint's range seen from the base (the yaw is
    the continuous one the wrist turns through, not wrapped). ``max_start_offset_m`` is how far
    the first sample may be from the robot's commanded pose.
    """

    x_range_m: tuple[float, float] = (0.15, 0.85)
    y_range_m: tuple[float, float] = (-0.55, 0.55)
    z_max_m: float = 0.75
    table_height_m: float = 0.0
    min_height_m: float = TCP_MIN_HEIGHT_M
    max_reach_m: float = 0.86
    arm_reach: ArmReach | None = None
    yaw_from_azimuth_range_rad: tuple[float, float] | None = None
    max_speed_m_s: float = 1.0
    max_yaw_rate_rad_s: float = 3.0
    max_accel_m_s2: float = 12.0
    max_yaw_accel_rad_s2: float = 40.0
    max_start_offset_m: float = 0.01
    max_start_yaw_offset_rad: float = 0.1
    max_tilt_rad: float = 0.5
    max_angular_speed_rad_s: float = 3.0
    max_angular_accel_rad_s2: float = 40.0

    @property
    def floor_m(self) -> float:
        """The lowest TCP z in the base frame."""
        return self.table_height_m + self.min_height_m


def wrist_centers(positions: FloatArray, reach: ArmReach) -> FloatArray:
    """Wrist centres (N, 3) for TCP poses (N, >=3) with the gripper pointing down.

    The configuration a posture task keeps; the offset could point elsewhere, but only farther
    from the shoulder.
    """
    p = np.asarray(positions, dtype=np.float64)
    radius = np.linalg.norm(p[:, :2], axis=1)
    inward = np.where(radius > 1e-9, 1.0 - reach.wrist_offset_m / np.maximum(radius, 1e-9), 1.0)
    return np.column_stack((p[:, 0] * inward, p[:, 1] * inward, p[:, 2] + reach.wrist_lift_m))


def wrist_reach_m(positions: FloatArray, reach: ArmReach) -> FloatArray:
    """Distance (N,) from the shoulder to the wrist centre for each TCP pose."""
    shoulder = [0.0, 0.0, reach.shoulder_height_m]
    return np.asarray(np.linalg.norm(wrist_centers(positions, reach) - shoulder, axis=1))


def yaw_from_azimuth_rad(positions: FloatArray) -> FloatArray:
    """``yaw - atan2(y, x)`` (N,) of poses (N, 5): what a wrist-yaw range bounds."""
    p = np.asarray(positions, dtype=np.float64)
    return np.asarray(p[:, YAW] - np.arctan2(p[:, 1], p[:, 0]))


def hermite_critical_poses(
    trajectory: CartesianTrajectory,
) -> tuple[NDArray[np.int64], FloatArray, FloatArray]:
    """Where the tracked path (the cubic Hermite interpolant of positions and velocities, as
    ``langmp.sim.reference.sample_at`` evaluates it) turns inside a segment.

    Returns ``(segment, times_s, poses)``: for every interior extremum of any coordinate, the
    segment index (M,), its time (M,) and the whole pose there (M, 5). With the samples, these
    hold the path's extremes in each coordinate exactly: per segment, the cubic
    ``p(s) = d + c s + b s^2 + a s^3`` has its extrema where ``3 a s^2 + 2 b s + c = 0``.
    """
    t, p, v = trajectory.times_s, trajectory.positions, trajectory.velocities
    h = np.diff(t)[:, None]
    p0, p1, m0, m1 = p[:-1], p[1:], v[:-1] * h, v[1:] * h
    a = 2 * p0 + m0 - 2 * p1 + m1
    b = -3 * p0 - 2 * m0 + 3 * p1 - m1
    c = m0
    disc = np.maximum(b * b - 3 * a * c, 0.0)
    cubic = np.abs(a) > 1e-12
    safe_a = np.where(cubic, a, 1.0)
    safe_b = np.where(np.abs(b) > 1e-12, b, 1.0)
    roots = np.stack(
        (
            np.where(cubic, (-b + np.sqrt(disc)) / (3 * safe_a), -c / (2 * safe_b)),
            np.where(cubic, (-b - np.sqrt(disc)) / (3 * safe_a), np.nan),
        )
    )  # (2, N-1, 5)
    valid = np.isfinite(roots) & (roots > 0.0) & (roots < 1.0)
    valid &= cubic | (np.abs(b) > 1e-12)
    _, segment, _ = np.nonzero(valid)
    s = roots[valid][:, None]
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    poses = h00 * p0[segment] + h10 * m0[segment] + h01 * p1[segment] + h11 * m1[segment]
    times = t[segment] + s[:, 0] * h[segment, 0]
    return (
        segment.astype(np.int64),
        np.asarray(times, dtype=np.float64),
        np.asarray(poses, dtype=np.float64).reshape(-1, 5),
    )


YAW_CLIP_INSET_RAD: Final = 0.01
"""``clip_to_workspace`` puts a clipped wrist yaw this far inside its range: the azimuth bends
along the path between samples (about 1 mrad over a 3 cm segment at 0.3 m from the base)."""

BETWEEN_FRACTIONS: Final = (0.2, 0.4, 0.6, 0.8)
"""Points inside each segment where curved limits are also checked: the 500 Hz ticks a robot
tracks between 100 Hz samples."""


def _between_poses(
    trajectory: CartesianTrajectory,
) -> tuple[NDArray[np.int64], FloatArray, FloatArray]:
    """``hermite_critical_poses`` plus the path at ``BETWEEN_FRACTIONS`` of every segment."""
    segment, times, poses = hermite_critical_poses(trajectory)
    t = trajectory.times_s
    h = np.diff(t)
    inner = (t[:-1, None] + np.asarray(BETWEEN_FRACTIONS)[None] * h[:, None]).ravel()
    index = np.repeat(np.arange(len(h)), len(BETWEEN_FRACTIONS))
    return (
        np.concatenate((segment, index)),
        np.concatenate((times, inner)),
        np.vstack((poses, _hermite_at(trajectory, index, inner))),
    )


def _hermite_at(
    trajectory: CartesianTrajectory, segment: NDArray[np.int64], times_s: FloatArray
) -> FloatArray:
    """The tracked path at ``times_s`` (M,), each inside its ``segment``."""
    t, p, v = trajectory.times_s, trajectory.positions, trajectory.velocities
    h = (t[segment + 1] - t[segment])[:, None]
    s = (times_s - t[segment])[:, None] / h
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    out = h00 * p[segment] + h10 * v[segment] * h + h01 * p[segment + 1] + h11 * v[segment + 1] * h
    return np.asarray(out, dtype=np.float64)


@dataclass(frozen=True)
class Violation:
    """One broken limit at one sample: ``value`` exceeds ``limit`` by ``excess`` (same units)."""

    sample_index: int
    time_s: float
    limit: str
    value: float
    bound: float
    between: bool = False
    """True when found on the tracked path inside segment ``sample_index``, not at a sample."""

    @property
    def excess(self) -> float:
        return abs(self.value - self.bound)

    def describe(self) -> str:
        where = "after sample" if self.between else "at sample"
        return (
            f"{self.limit} {where} {self.sample_index} (t = {self.time_s:.3f} s): "
            f"{self.value:.4f} vs limit {self.bound:.4f} (off by {self.excess:.4f})"
        )


@dataclass(frozen=True)
class SafetyReport:
    """All violations of one trajectory, worst per limit first in ``summary``; ``span_s`` is the
    trajectory's (first, last) time, so ``feedback`` can say how far into the motion."""

    violations: tuple[Violation, ...]
    span_s: tuple[float, float] = (0.0, 0.0)

    @property
    def ok(self) -> bool:
        return not self.violations

    def worst(self) -> dict[str, Violation]:
        out: dict[str, Violation] = {}
        for v in self.violations:
            if v.limit not in out or v.excess > out[v.limit].excess:
                out[v.limit] = v
        return out

    def summary(self) -> str:
        if self.ok:
            return "trajectory inside the safety envelope"
        worst = self.worst()
        lines = [
            f"{len(self.violations)} samples violate the safety envelope; worst per limit:",
            *(f"- {v.describe()}" for v in worst.values()),
        ]
        return "\n".join(lines)

    def feedback(self) -> str:
        """What a generator can change to pass, per violated limit, in plain words: the goal
        offsets (dz, dyaw), the weights of a named DoF early, midway or late in the motion, or
        the duration. Limits a plan cannot change (where the motion starts) are left out."""
        if self.ok:
            return "The motion is inside the safety envelope."
        advice: dict[str, str] = {}
        worst_first = sorted(self.worst().values(), key=_ratio, reverse=True)
        for v in worst_first:
            found = _advice(v, self._phase(v.time_s))
            if found is not None:
                advice.setdefault(*found)
        if not advice:
            return "The robot could not start this motion where it is now; send it again."
        return "The motion was refused by the safety envelope. " + " ".join(advice.values())

    def _phase(self, time_s: float) -> tuple[str, float]:
        start, end = self.span_s
        fraction = (time_s - start) / (end - start) if end > start else 1.0
        word = "early" if fraction < 1 / 3 else "midway" if fraction < 2 / 3 else "late"
        return word, fraction


def _ratio(v: Violation) -> float:
    return abs(v.value / v.bound) if v.bound else v.excess


def _advice(v: Violation, phase: tuple[str, float]) -> tuple[str, str] | None:
    """(kind, one sentence) for one violated limit, or None for limits the plan cannot change;
    one sentence per kind goes back, the worst."""
    word, fraction = phase
    when = f"{word} in the motion (about {fraction:.0%} of the way)"
    at_goal = fraction > 0.9
    cm = max(1, int(np.ceil(v.excess * 100)))
    limit = v.limit
    if limit.startswith("start"):
        return None
    if limit.startswith("height above table"):
        if at_goal:
            return "low", f"The goal is {cm} cm too low: increase dz by at least {cm / 100:.2f} m."
        return "low", (
            f"The hand dips {cm} cm too low {when}: make the z weights there less negative "
            "(or larger), or increase dz."
        )
    if limit.startswith("z max"):
        return (
            "high",
            f"The hand rises {cm} cm too high {when}: smaller z weights there, or a lower dz.",
        )
    if limit[:2] in ("x ", "y "):
        dof = limit[0]
        return (
            dof,
            f"The hand leaves the workspace in {dof} by {cm} cm {when}: smaller {dof} weights.",
        )
    if "reach" in limit:
        return "reach", (
            f"The hand goes {cm} cm beyond the arm's reach {when}: smaller x and y weights "
            "that push away from the robot base; a lower dz helps far from the base."
        )
    if limit.startswith("wrist yaw"):
        return "wrist", (
            f"The wrist would turn {v.excess:.1f} rad past its joint limit {when}: use smaller "
            "yaw weights (they turn the wrist on top of the goal's yaw), or a dyaw that turns "
            "less far from the gripper's yaw now."
        )
    if limit.startswith("tilt"):
        return "tilt", (
            f"The tool tilts {v.excess:.2f} rad past {v.bound:.2f} rad from pointing straight "
            f"down {when}: smaller rx and ry weights there, or a goal rotation closer to "
            "straight down."
        )
    if limit.startswith("angular"):
        factor = _slower_by(v)
        return "turn", (
            f"The tool rotates too fast {when}: increase duration_s about {factor:.1f} times, "
            "or smaller rx, ry, rz weights."
        )
    if limit.startswith("gripper"):
        return "gripper", "The gripper weights add up beyond fully open or closed: smaller steps."
    if limit.startswith("yaw"):
        factor = _slower_by(v)
        return "turn", (
            f"The wrist turns too fast {when}: increase duration_s about {factor:.1f} times, or "
            "smaller yaw weights and dyaw."
        )
    factor = _slower_by(v)
    return "speed", (
        f"The hand moves too fast {when}: increase duration_s about {factor:.1f} times, or "
        "smaller x, y and z weights."
    )


def _slower_by(v: Violation) -> float:
    """How much longer the motion must take: speed scales with 1/T, acceleration with 1/T^2,
    a velocity mismatch with 1/T against a bound growing with T."""
    ratio = v.value / v.bound if v.bound > 0 else 2.0
    root = "accel" in v.limit or "mismatch" in v.limit
    return float(np.ceil(10 * max(1.1, np.sqrt(ratio) if root else ratio)) / 10)


class EnvelopeViolationError(SafetyViolationError):
    """A trajectory was refused; ``report`` says where and by how much."""

    def __init__(self, report: SafetyReport) -> None:
        super().__init__(report.summary())
        self.report = report


def _exceed(
    out: list[Violation],
    times: FloatArray,
    values: FloatArray,
    bound: float | FloatArray,
    name: str,
    upper: bool,
) -> None:
    bounds = np.broadcast_to(np.asarray(bound, dtype=np.float64), values.shape)
    bad = values > bounds + 1e-9 if upper else values < bounds - 1e-9
    for i in np.flatnonzero(bad):
        out.append(Violation(int(i), float(times[i]), name, float(values[i]), float(bounds[i])))


@dataclass(frozen=True)
class SampledRates:
    """Speed and acceleration implied by the positions alone, and how far the given velocities
    are from them (see the module docstring). Per segment (N-1,) or per inner sample (N-2,)."""

    segment_s: FloatArray
    speed_m_s: FloatArray
    yaw_rate_rad_s: FloatArray
    accel_m_s2: FloatArray
    yaw_accel_rad_s2: FloatArray
    velocity_mismatch_m_s: FloatArray
    yaw_rate_mismatch_rad_s: FloatArray


def sampled_rates(trajectory: CartesianTrajectory) -> SampledRates:
    """Divided differences of the positions and their gap to the given velocities."""
    t, p, v = trajectory.times_s, trajectory.positions, trajectory.velocities
    h = np.diff(t)
    chord = np.diff(p, axis=0) / h[:, None]
    # Second divided difference times 2: a mean of the acceleration over [t[i-1], t[i+1]].
    second = 2.0 * np.diff(chord, axis=0) / (h[:-1] + h[1:])[:, None]
    linear_gap = np.maximum(
        np.linalg.norm(chord[:, :3] - v[:-1, :3], axis=1),
        np.linalg.norm(chord[:, :3] - v[1:, :3], axis=1),
    )
    return SampledRates(
        segment_s=h,
        speed_m_s=np.linalg.norm(chord[:, :3], axis=1),
        yaw_rate_rad_s=np.abs(chord[:, YAW]),
        accel_m_s2=np.linalg.norm(second[:, :3], axis=1),
        yaw_accel_rad_s2=np.abs(second[:, YAW]),
        velocity_mismatch_m_s=linear_gap,
        yaw_rate_mismatch_rad_s=np.maximum(
            np.abs(chord[:, YAW] - v[:-1, YAW]), np.abs(chord[:, YAW] - v[1:, YAW])
        ),
    )


def _position_limits(out: list[Violation], t: FloatArray, p: FloatArray, e: SafetyEnvelope) -> None:
    """Workspace, reach, wrist and gripper limits of poses ``p`` (N, 5) at times ``t``."""
    _exceed(out, t, p[:, 0], e.x_range_m[0], "x min (m)", upper=False)
    _exceed(out, t, p[:, 0], e.x_range_m[1], "x max (m)", upper=True)
    _exceed(out, t, p[:, 1], e.y_range_m[0], "y min (m)", upper=False)
    _exceed(out, t, p[:, 1], e.y_range_m[1], "y max (m)", upper=True)
    _exceed(out, t, p[:, 2] - e.table_height_m, e.min_height_m, "height above table (m)", False)
    _exceed(out, t, p[:, 2], e.z_max_m, "z max (m)", upper=True)
    _exceed(out, t, np.linalg.norm(p[:, :2], axis=1), e.max_reach_m, "reach (m)", True)
    if e.arm_reach is not None:
        reach = wrist_reach_m(p, e.arm_reach)
        bound = e.arm_reach.max_wrist_reach_m
        _exceed(out, t, reach, bound, "wrist reach from shoulder (m)", upper=True)
    if e.yaw_from_azimuth_range_rad is not None:
        low, high = e.yaw_from_azimuth_range_rad
        relative = yaw_from_azimuth_rad(p)
        _exceed(out, t, relative, low, "wrist yaw from azimuth (rad)", upper=False)
        _exceed(out, t, relative, high, "wrist yaw from azimuth (rad)", upper=True)
    _exceed(out, t, p[:, GRIPPER], 0.0, "gripper closure", upper=False)
    _exceed(out, t, p[:, GRIPPER], 1.0, "gripper closure", upper=True)


def check_trajectory(
    trajectory: CartesianTrajectory,
    envelope: SafetyEnvelope,
    start_pose: FloatArray | None = None,
    start_orientation: FloatArray | None = None,
) -> SafetyReport:
    """Every sample that leaves ``envelope``; ``start_pose`` (5,) also checks the first sample is
    where the robot's reference is now (a jump would mean unbounded speed), and
    ``start_orientation`` (w, x, y, z) the same for the full orientation (a five-DoF trajectory
    starts pointing down), for a robot whose tool may be tilted.

    Limits checked on the positions themselves are reported at the first sample of the segment
    (or at the middle sample of the pair of segments) they belong to.
    """
    t, p = trajectory.times_s, trajectory.positions
    v, a = trajectory.velocities, trajectory.accelerations
    e = envelope
    out: list[Violation] = []
    _position_limits(out, t, p, e)
    segment, between_t, between = _between_poses(trajectory)
    if len(segment):
        inner: list[Violation] = []
        _position_limits(inner, between_t, between, e)
        out.extend(
            Violation(
                int(segment[x.sample_index]), x.time_s, x.limit, x.value, x.bound, between=True
            )
            for x in inner
        )
    speed = np.linalg.norm(v[:, :3], axis=1)
    _exceed(out, t, speed, e.max_speed_m_s, "speed (m/s)", upper=True)
    _exceed(out, t, np.abs(v[:, YAW]), e.max_yaw_rate_rad_s, "yaw rate (rad/s)", True)
    accel = np.linalg.norm(a[:, :3], axis=1)
    _exceed(out, t, accel, e.max_accel_m_s2, "acceleration (m/s^2)", upper=True)
    _exceed(out, t, np.abs(a[:, YAW]), e.max_yaw_accel_rad_s2, "yaw acceleration (rad/s^2)", True)
    rates = sampled_rates(trajectory)
    seg_t, mid_t = t[:-1], t[1:-1]
    h = rates.segment_s
    _exceed(out, seg_t, rates.speed_m_s, e.max_speed_m_s, "speed between samples (m/s)", upper=True)
    _exceed(
        out,
        seg_t,
        rates.yaw_rate_rad_s,
        e.max_yaw_rate_rad_s,
        "yaw rate between samples (rad/s)",
        upper=True,
    )
    _exceed(
        out,
        mid_t,
        rates.accel_m_s2,
        e.max_accel_m_s2,
        "acceleration between samples (m/s^2)",
        upper=True,
    )
    _exceed(
        out,
        mid_t,
        rates.yaw_accel_rad_s2,
        e.max_yaw_accel_rad_s2,
        "yaw acceleration between samples (rad/s^2)",
        upper=True,
    )
    _exceed(
        out,
        seg_t,
        rates.velocity_mismatch_m_s,
        e.max_accel_m_s2 * h / 2,
        "velocity mismatch with positions (m/s)",
        upper=True,
    )
    _exceed(
        out,
        seg_t,
        rates.yaw_rate_mismatch_rad_s,
        e.max_yaw_accel_rad_s2 * h / 2,
        "yaw rate mismatch with positions (rad/s)",
        upper=True,
    )
    if start_pose is not None:
        offset = float(np.linalg.norm(p[0, :3] - start_pose[:3]))
        if offset > e.max_start_offset_m:
            out.append(
                Violation(
                    0, float(t[0]), "start offset from robot (m)", offset, e.max_start_offset_m
                )
            )
        start_yaw = float(start_pose[YAW])
        dyaw = abs(unwrap_near(float(p[0, YAW]), start_yaw) - start_yaw)
        if dyaw > e.max_start_yaw_offset_rad:
            out.append(
                Violation(
                    0,
                    float(t[0]),
                    "start yaw offset from robot (rad)",
                    dyaw,
                    e.max_start_yaw_offset_rad,
                )
            )
    if trajectory.orientations is not None:
        _orientation_limits(out, t, trajectory.orientations, e)
    if start_orientation is not None:
        first = trajectory.orientations
        q0 = first[0] if first is not None else tool_quaternion(float(p[0, YAW]))
        turn = float(angle_between_rad(q0, start_orientation))
        if turn > e.max_start_yaw_offset_rad:
            out.append(
                Violation(
                    0,
                    float(t[0]),
                    "start orientation offset from robot (rad)",
                    turn,
                    e.max_start_yaw_offset_rad,
                )
            )
    return SafetyReport(
        tuple(sorted(out, key=lambda x: (x.sample_index, x.limit))), (float(t[0]), float(t[-1]))
    )


def _angular_rates(q: FloatArray, t: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Mean angular speed per segment (N-1,) and the acceleration between segments (N-2,)."""
    omega = angular_velocity_rad_s(q, t)
    h = np.diff(t)
    accel = 2.0 * np.diff(omega, axis=0) / (h[:-1] + h[1:])[:, None]
    return np.linalg.norm(omega, axis=1), np.linalg.norm(accel, axis=1)


def _orientation_limits(
    out: list[Violation], t: FloatArray, q: FloatArray, e: SafetyEnvelope
) -> None:
    """Tilt at the samples, angular speed and acceleration between them (the robot interpolates
    neighbouring samples along the short arc, a few milliradians, so the samples bound it)."""
    _exceed(out, t, tilt_rad(q), e.max_tilt_rad, "tilt from tool-down (rad)", upper=True)
    speed, accel = _angular_rates(q, t)
    _exceed(
        out, t[:-1], speed, e.max_angular_speed_rad_s, "angular speed between samples (rad/s)", True
    )
    _exceed(
        out,
        t[1:-1],
        accel,
        e.max_angular_accel_rad_s2,
        "angular acceleration between samples (rad/s^2)",
        upper=True,
    )


def clip_to_workspace(positions: FloatArray, envelope: SafetyEnvelope) -> FloatArray:
    """Poses (N, 5) moved into the workspace: the box, the horizontal reach, the wrist reach,
    the wrist's yaw range and gripper closure in [0, 1]. One place for every caller that clips
    a target."""
    p = np.array(positions, dtype=np.float64, ndmin=2, copy=True)
    e = envelope
    for _ in range(4):  # box and reach sphere alternate; a few rounds settle any corner
        p[:, 0] = np.clip(p[:, 0], *e.x_range_m)
        p[:, 1] = np.clip(p[:, 1], *e.y_range_m)
        p[:, 2] = np.clip(p[:, 2], e.floor_m, e.z_max_m)
        radius = np.linalg.norm(p[:, :2], axis=1)
        p[:, :2] *= np.minimum(1.0, e.max_reach_m / np.maximum(radius, 1e-9))[:, None]
        arm = e.arm_reach
        if arm is None:
            break
        reach = wrist_reach_m(p, arm)
        far = reach > arm.max_wrist_reach_m
        if not far.any():
            break
        # Pull the wrist centre straight towards the shoulder onto the reach sphere, then put the
        # TCP back under it: its direction from the base axis does not change.
        shoulder = np.array([0.0, 0.0, arm.shoulder_height_m])
        wrist = wrist_centers(p[far], arm) - shoulder
        wrist *= (arm.max_wrist_reach_m * (1 - 1e-9) / reach[far])[:, None]
        radius = np.linalg.norm(p[far, :2], axis=1)
        new_radius = np.linalg.norm(wrist[:, :2], axis=1) + arm.wrist_offset_m
        p[far, :2] *= (new_radius / np.maximum(radius, 1e-9))[:, None]
        p[far, 2] = wrist[:, 2] + arm.shoulder_height_m - arm.wrist_lift_m
    if e.yaw_from_azimuth_range_rad is not None:
        azimuth = np.arctan2(p[:, 1], p[:, 0])
        low, high = e.yaw_from_azimuth_range_rad
        inset = YAW_CLIP_INSET_RAD
        p[:, YAW] = azimuth + np.clip(p[:, YAW] - azimuth, low + inset, high - inset)
    p[:, GRIPPER] = np.clip(p[:, GRIPPER], 0.0, 1.0)
    return p


def _contained_tangents(
    t: FloatArray, p: FloatArray, given: FloatArray, envelope: SafetyEnvelope
) -> FloatArray:
    """Velocities at the samples ``p`` (N, 5) whose Hermite path stays inside ``envelope``.

    Monotone (PCHIP) tangents keep each coordinate of each segment between its two samples, so
    inside the box; the first and last velocities are the given ones where that keeps their
    segment inside. A segment whose path still leaves a curved limit (reach, wrist) gets zero
    tangents at both ends: every coordinate then follows one smoothstep, a straight chord.
    Stretching time later does not change the path's shape.
    """
    v = np.asarray(PchipInterpolator(t, p, axis=0).derivative()(t), dtype=np.float64)
    ends = v.copy()
    ends[[0, -1]] = given[[0, -1]]
    if not _leaving_segments(t, p, ends, envelope)[[0, -1]].any():
        v = ends
    for _ in range(len(t)):
        bad = _leaving_segments(t, p, v, envelope)
        if not bad.any():
            break
        v[np.flatnonzero(bad)] = 0.0
        v[np.flatnonzero(bad) + 1] = 0.0
    return v


def _leaving_segments(
    t: FloatArray, p: FloatArray, v: FloatArray, envelope: SafetyEnvelope
) -> NDArray[np.bool_]:
    """Per segment (N-1,): does the Hermite path through ``p`` with ``v`` leave a position limit
    between the samples?"""
    segment, times, poses = _between_poses(CartesianTrajectory(t, p, v, np.zeros_like(v)))
    out: list[Violation] = []
    _position_limits(out, times, poses, envelope)
    bad = np.zeros(len(t) - 1, dtype=bool)
    bad[segment[[x.sample_index for x in out]]] = True
    return bad


def clamp_trajectory(
    trajectory: CartesianTrajectory, envelope: SafetyEnvelope
) -> tuple[CartesianTrajectory, SafetyReport]:
    """A trajectory inside ``envelope`` and the report of what the original violated.

    Positions are clipped into the workspace (``clip_to_workspace``). Where they changed, where
    the given velocities do not match them, or where the tracked path leaves the workspace
    between samples, velocities are chosen so that path stays inside (``_contained_tangents``)
    and accelerations are their finite differences. Time is then stretched uniformly until
    speed and acceleration fit, both the given ones and those between samples. The start offset
    cannot be fixed here and stays in the report if present.
    """
    report = check_trajectory(trajectory, envelope)
    if report.ok:
        return trajectory, report
    e = envelope
    p = clip_to_workspace(trajectory.positions, e)
    t = trajectory.times_s - trajectory.times_s[0]
    mismatch = any("mismatch" in v.limit for v in report.violations)
    between = any(v.between for v in report.violations)
    if np.array_equal(p, trajectory.positions) and not (mismatch or between):
        v, a = trajectory.velocities, trajectory.accelerations
    else:
        v = _contained_tangents(t, p, trajectory.velocities, e)
        a = np.gradient(v, t, axis=0)
    rates = sampled_rates(CartesianTrajectory(t, p, v, a))
    h = rates.segment_s
    q = trajectory.orientations
    turn: list[float] = []
    if q is not None:
        # A clipped wrist yaw turns the whole orientation with it; a tilt is never clamped.
        q = turned_about_z(q, p[:, YAW] - trajectory.positions[:, YAW])
        speed, accel = _angular_rates(q, t)
        turn = [
            float(speed.max()) / e.max_angular_speed_rad_s,
            float(np.sqrt(np.max(accel, initial=0.0) / e.max_angular_accel_rad_s2)),
        ]
    # Stretching time by s divides speeds by s, accelerations by s^2, and the mismatch by s
    # while its bound (max accel * h / 2) grows by s.
    stretch = max(
        1.0,
        float(np.linalg.norm(v[:, :3], axis=1).max()) / e.max_speed_m_s,
        float(np.abs(v[:, YAW]).max()) / e.max_yaw_rate_rad_s,
        float(rates.speed_m_s.max()) / e.max_speed_m_s,
        float(rates.yaw_rate_rad_s.max()) / e.max_yaw_rate_rad_s,
        float(np.sqrt(np.linalg.norm(a[:, :3], axis=1).max() / e.max_accel_m_s2)),
        float(np.sqrt(np.abs(a[:, YAW]).max() / e.max_yaw_accel_rad_s2)),
        float(np.sqrt(np.max(rates.accel_m_s2, initial=0.0) / e.max_accel_m_s2)),
        float(np.sqrt(np.max(rates.yaw_accel_rad_s2, initial=0.0) / e.max_yaw_accel_rad_s2)),
        float(np.sqrt((2 * rates.velocity_mismatch_m_s / (e.max_accel_m_s2 * h)).max())),
        float(np.sqrt((2 * rates.yaw_rate_mismatch_rad_s / (e.max_yaw_accel_rad_s2 * h)).max())),
        *turn,
    ) * (1.0 + 1e-6)
    clamped = CartesianTrajectory(
        times_s=trajectory.times_s[0] + t * stretch,
        positions=p,
        velocities=v / stretch,
        accelerations=a / stretch**2,
        orientations=q,
    )
    return clamped, report


def admit_trajectory(
    trajectory: CartesianTrajectory,
    envelope: SafetyEnvelope,
    start_pose: FloatArray,
    *,
    clamp: bool,
    start_orientation: FloatArray | None = None,
) -> CartesianTrajectory:
    """What a robot may track: ``trajectory`` if it passes ``envelope`` from ``start_pose`` (and
    ``start_orientation``), else (``clamp``) its clamped version if that passes; otherwise
    ``EnvelopeViolationError``. Every backend admits trajectories through this one function."""
    report = check_trajectory(trajectory, envelope, start_pose, start_orientation)
    if report.ok:
        return trajectory
    if not clamp:
        raise EnvelopeViolationError(report)
    clamped, _ = clamp_trajectory(trajectory, envelope)
    clamped_report = check_trajectory(clamped, envelope, start_pose, start_orientation)
    if not clamped_report.ok:
        raise EnvelopeViolationError(clamped_report)
    return clamped
