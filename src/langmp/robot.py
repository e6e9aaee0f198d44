"""The robot interface: what the agent needs from any arm, simulated or real.

The MuJoCo tabletop (``langmp.sim``) and the PyBullet Panda (``langmp.pybullet``) implement it;
a driver for a real arm implements the same protocol, so nothing above this layer knows which
one it talks to. A robot describes itself (``RobotDescription``): where the table is, its tool's
geometry and its safety envelope; perception, planners, prompts and checkers read that, not
constants of one simulator.

Frames and conventions, the same for every robot:

- Poses are in the robot's base frame: x forward, y left, z up, meters.
- The tool points down. The TCP is the point between the finger pads.
- ``yaw`` is the rotation of the hand about base z, in radians: at yaw 0 the fingers close along
  base y (the hand's opening spans y); at yaw pi/2 they close along base x. Yaw and yaw + pi
  are the same grasp for a symmetric hand, but not the same wrist configuration.
- Gripper closure is 0 fully open to 1 fully closed.

Execution contract, the same for every backend:

- *Envelope*: ``execute`` refuses (``EnvelopeViolationError``) a trajectory that leaves the
  robot's envelope, checked on the path the robot will track, not only at the samples.
- *Tracking watchdog*: while a trajectory runs, the robot stops smoothly and reports an
  ``AbortReport`` (``ExecutionResult.abort``) when the measured TCP is more than
  ``TRACKING_POSITION_BOUND_M`` or ``TRACKING_YAW_BOUND_RAD`` from the reference at that tick
  (kind ``WATCHDOG``), or when a part of the arm other than the fingers touches something it
  must not: the links anything, the hand (with the wrist flange that carries it) the table
  (kind ``COLLISION``).
- *Held arm*: contact may hold the arm off its reference within the watchdog's bounds (a hand
  pressed on an object's top). The next ``execute`` may start at the *measured* pose: the robot
  then first settles its reference onto where the arm is (no motion, the pressing force is
  released), so a motion planned from the measured state always passes the start check.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Final, Protocol, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from langmp.angles import unwrap_near
from langmp.arrays import FloatArray
from langmp.camera import RGBDFrame
from langmp.constants import GRIPPER_MAX_OPENING_M, YAW
from langmp.errors import InvalidInputError
from langmp.safety import SafetyEnvelope
from langmp.trajectory import CartesianTrajectory

YAW_ZERO_CLOSING_AXIS: Final = "y"
"""At yaw 0 the fingers close along this base axis (see the module docstring)."""


@dataclass(frozen=True)
class ToolGeometry:
    """The gripper as planners, prompts and perception need it (meters, in the tool frame).

    ``finger_below_tcp_m``: how far the fingertips reach below the TCP. ``max_opening_m``: the
    finger gap at closure 0; an object wider than this cannot be grasped across.
    ``continuous_gripper``: False for a binary gripper (closure is then thresholded at 0.5).
    ``palm_above_tcp_m`` and ``hand_width_m`` (along the closing direction) bound the hand's
    body, for clearance; ``hand_depth_m`` (across the closing direction) and ``hand_height_m``
    complete it. Each finger is ``finger_thickness_m`` thick along the closing direction and
    ``finger_width_m`` wide across it, so the open fingers span ``outer_width_m``.

    The defaults are the MuJoCo Panda hand's contact geoms (``langmp.sim.assets.panda``),
    measured from the compiled model by ``tests/policy/test_robot_facts.py``.
    """

    max_opening_m: float = GRIPPER_MAX_OPENING_M
    finger_below_tcp_m: float = 0.009
    continuous_gripper: bool = True
    palm_above_tcp_m: float = 0.045
    hand_width_m: float = 0.20
    hand_depth_m: float = 0.05
    hand_height_m: float = 0.06
    finger_thickness_m: float = 0.012
    finger_width_m: float = 0.022

    @property
    def outer_width_m(self) -> float:
        """Across the outsides of the fully open fingers: what must fit between neighbours."""
        return self.max_opening_m + 2 * self.finger_thickness_m

    def __post_init__(self) -> None:
        for name in (
            "max_opening_m",
            "palm_above_tcp_m",
            "hand_width_m",
            "hand_depth_m",
            "hand_height_m",
            "finger_thickness_m",
            "finger_width_m",
        ):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InvalidInputError(f"ToolGeometry.{name} must be > 0, got {value}")
        if not (np.isfinite(self.finger_below_tcp_m) and self.finger_below_tcp_m >= 0):
            raise InvalidInputError(
                f"ToolGeometry.finger_below_tcp_m must be >= 0, got {self.finger_below_tcp_m}"
            )


@dataclass(frozen=True)
class TrailingLink:
    """An arm link that follows the hand at a fixed offset while the tool points down: a
    cylinder of ``radius_m`` whose axis is ``behind_m`` horizontally from the TCP toward the
    robot's base (at its nearest), its underside ``underside_above_tcp_m`` above the TCP (at its
    lowest). A tall object beside the path can touch it though the hand clears it."""

    name: str
    behind_m: float
    underside_above_tcp_m: float
    radius_m: float


PANDA_TRAILING_LINKS: Final = (
    TrailingLink("link 7 (the wrist flange)", 0.0, 0.085, 0.045),
    TrailingLink("link 6", 0.088, 0.160, 0.05),
    TrailingLink("link 5 (the forearm, rising toward the elbow)", 0.10, 0.19, 0.05),
)
"""The MuJoCo Panda's links nearest the hand, measured from its collision capsules over the
workspace (``tests/policy/test_robot_facts.py``)."""


@dataclass(frozen=True)
class RobotDescription:
    """What a robot tells the layers above it about itself.

    ``table_height_m`` is the table top's z in the base frame (0 when the base stands on the
    table, negative when it is mounted above it). ``table_center_xy_m`` and ``table_size_xy_m``
    place the usable table top in the base frame, so "the center of the table" and "nearest"
    mean the same on every robot. ``envelope`` is the robot's own safety envelope; it must use
    the same table height. ``trailing_links`` are the arm links that ride near the hand.
    """

    name: str
    envelope: SafetyEnvelope
    tool: ToolGeometry = field(default_factory=ToolGeometry)
    table_height_m: float = 0.0
    table_center_xy_m: tuple[float, float] = (0.5, 0.0)
    table_size_xy_m: tuple[float, float] = (0.7, 1.1)
    trailing_links: tuple[TrailingLink, ...] = PANDA_TRAILING_LINKS

    @property
    def drawing_gap_m(self) -> float:
        """How far the fingertips are above the table with the TCP at the envelope's floor: the
        lowest a drawing contact may go (the sim marks a pad within 1.5 mm as touching)."""
        return self.envelope.min_height_m - self.tool.finger_below_tcp_m

    def __post_init__(self) -> None:
        if not np.isfinite(self.table_height_m):
            raise InvalidInputError(f"table_height_m must be finite, got {self.table_height_m}")
        if abs(self.envelope.table_height_m - self.table_height_m) > 1e-9:
            raise InvalidInputError(
                f"the envelope's table height {self.envelope.table_height_m} m differs from the "
                f"robot's {self.table_height_m} m"
            )


@dataclass(frozen=True)
class EndEffectorState:
    """Measured gripper pose, gripper pointing down, and the gripper's last command.

    ``pose`` is (x_m, y_m, z_m, yaw_rad, gripper_closure) in the robot base frame, the same
    column order as ``CartesianTrajectory``; ``velocity`` is its time derivative.
    ``gripper_width_m`` is the measured finger opening. ``gripper_command`` is the closure last
    commanded (0 open, 1 closed): fingers stopped on a held object measure well below it, so
    whether the gripper is closed, and where the next motion's gripper starts, follow the command.
    """

    pose: FloatArray
    velocity: FloatArray
    gripper_width_m: float
    gripper_command: float
    orientation_wxyz: FloatArray | None = None
    """The measured tool orientation (w, x, y, z), base frame, from a backend that tracks full
    orientations (the quaternion option); None from one that tracks yaw only."""

    @property
    def position_m(self) -> FloatArray:
        return self.pose[:3]

    @property
    def yaw_rad(self) -> float:
        return float(self.pose[3])

    @property
    def gripper_closure(self) -> float:
        return float(self.pose[4])

    @property
    def planning_pose(self) -> FloatArray:
        """The pose a motion starts from: measured, but the gripper at its last *command*.

        The measured closure of fingers stopped on an object is well below the command; a DMP
        started from it would open the gripper and drop the object.
        """
        pose = self.pose.copy()
        pose[4] = self.gripper_command
        return pose


@dataclass(frozen=True)
class Observation:
    """What the robot senses at one instant: camera frames by name, end effector and joints."""

    frames: Mapping[str, RGBDFrame]
    end_effector: EndEffectorState
    joint_positions_rad: FloatArray = field(repr=False)
    time_s: float


@dataclass(frozen=True)
class ContactEvent:
    """Two bodies started touching at ``time_s``; ``body_a`` < ``body_b`` alphabetically.

    ``position_m`` is where they first touched (robot base frame), so the touched object can be
    named as the scene names it; None when the backend does not measure it.
    """

    time_s: float
    body_a: str
    body_b: str
    max_force_n: float
    position_m: tuple[float, float, float] | None = None


TRACKING_POSITION_BOUND_M: Final = 0.03
"""Largest distance of the measured TCP from the reference before the watchdog stops the arm.
Free-space tracking stays under 1 mm; a hand pressed on an object's top is held 1-2.2 cm off; a
sponge wiped over a plate lags 3-6 mm, but 6 cm when the finger pads drag on the plate; a wrist
at its joint limit leaves the reference by tens of centimetres."""

ENVELOPE_TOLERANCE_M: Final = 0.005
"""How far a *measured* TCP may be outside the envelope's workspace (box, floor, reach) while
the reference is inside it: the free-space tracking error, with room for a hand deflected by
contact. Wider than this, the watchdog (position bound) is the backstop."""

TRACKING_YAW_BOUND_RAD: Final = 0.2
"""Largest |measured - reference| yaw before the watchdog stops the arm (free space: < 0.01)."""


class AbortKind(StrEnum):
    """Why a running trajectory was stopped before its end."""

    WATCHDOG = "watchdog"
    """The measured pose left the reference by more than the tracking bounds."""
    COLLISION = "collision"
    """A part of the arm that must not touch anything touched something."""
    REPLACEMENT_REFUSED = "replacement refused"
    """A replacement from ``on_step`` failed the envelope."""


@dataclass(frozen=True)
class AbortReport:
    """A typed abort: what stopped the arm, when, and by how much.

    ``position_error_m`` and ``yaw_error_rad`` are |measured - reference| at the abort tick;
    ``bodies`` are the two entities in contact (``COLLISION``); ``message`` is the full text.
    """

    kind: AbortKind
    time_s: float
    message: str
    position_error_m: float = 0.0
    yaw_error_rad: float = 0.0
    bodies: tuple[str, str] | None = None

    def feedback(self) -> str:
        """What a generator can change after this abort, in plain words (no tick numbers)."""
        if self.kind is AbortKind.COLLISION:
            assert self.bodies is not None
            return (
                f"the arm hit something: {self.bodies[0]} touched {self.bodies[1]}. Keep the "
                "hand higher on the way (larger dz, or positive z weights in the middle bases), "
                "or approach from another side."
            )
        if self.kind is AbortKind.WATCHDOG:
            return (
                f"the arm could not follow the motion (it was {self.position_error_m * 100:.0f} "
                f"cm and {self.yaw_error_rad:.2f} rad off): it was blocked or asked to turn "
                "its wrist too far. Keep the yaw weights small, turn less (dyaw), or stop "
                "higher (larger dz)."
            )
        return (
            "the corrected motion sent while the arm moved left the safety envelope, so the "
            "arm stopped; keep corrections small and slow."
        )


def tracking_error(pose: FloatArray, reference: FloatArray) -> tuple[float, float]:
    """|pose - reference| in position (m) and yaw (rad, either way round) of two (5,) poses."""
    yaw_ref = float(reference[YAW])
    offset = pose[:3] - reference[:3]
    return (
        math.sqrt(float(offset @ offset)),  # np.linalg.norm's sum and root, without its checks
        abs(unwrap_near(float(pose[YAW]), yaw_ref) - yaw_ref),
    )


def within_tracking_bounds(error_m: float, yaw_error_rad: float) -> bool:
    """Whether a tracking error is one the watchdog lets run."""
    return error_m <= TRACKING_POSITION_BOUND_M and yaw_error_rad <= TRACKING_YAW_BOUND_RAD


def held_start(
    first: FloatArray, commanded: FloatArray, held: FloatArray, envelope: SafetyEnvelope
) -> FloatArray | None:
    """``held`` (the measured pose with the commanded closure) when a trajectory whose first
    sample is ``first`` starts there rather than at ``commanded``, and the arm is held off
    ``commanded`` within the watchdog's bounds: the backend then settles its reference onto the
    arm before moving (the held-arm rule). Else None. "Starts at" means within the envelope's
    start offsets."""

    def near(pose: FloatArray, reference: FloatArray) -> bool:
        error_m, yaw_error = tracking_error(pose, reference)
        return (
            error_m <= envelope.max_start_offset_m
            and yaw_error <= envelope.max_start_yaw_offset_rad
        )

    if near(first, commanded) or not near(first, held):
        return None
    return held if within_tracking_bounds(*tracking_error(held, commanded)) else None


def tracking_abort(
    measured: FloatArray, reference: FloatArray, time_s: float
) -> AbortReport | None:
    """A ``WATCHDOG`` abort when ``measured`` is off this tick's ``reference`` by more than the
    tracking bounds, else None."""
    error_m, yaw_error = tracking_error(measured, reference)
    if within_tracking_bounds(error_m, yaw_error):
        return None
    return AbortReport(
        AbortKind.WATCHDOG,
        time_s,
        f"tracking lost at t = {time_s:.3f} s: measured TCP {error_m:.4f} m and "
        f"{yaw_error:.3f} rad off the reference (bounds {TRACKING_POSITION_BOUND_M} m, "
        f"{TRACKING_YAW_BOUND_RAD} rad)",
        position_error_m=error_m,
        yaw_error_rad=yaw_error,
    )


def collision_abort(
    bodies: tuple[str, str], measured: FloatArray, reference: FloatArray, time_s: float
) -> AbortReport:
    """A ``COLLISION`` abort: ``bodies[0]``, a part of the arm, touched ``bodies[1]``."""
    error_m, yaw_error = tracking_error(measured, reference)
    return AbortReport(
        AbortKind.COLLISION,
        time_s,
        f"collision at t = {time_s:.3f} s: {bodies[0]} touched {bodies[1]} (only the fingers "
        "may touch the table, only the hand and fingers may touch objects)",
        position_error_m=error_m,
        yaw_error_rad=yaw_error,
        bodies=bodies,
    )


@dataclass(frozen=True)
class ExecutionResult:
    """What happened while a trajectory ran.

    ``measured_poses`` has one row per control tick, in the column order of
    ``CartesianTrajectory.positions``. ``abort`` says why the run stopped early (None when it
    ran to its end); ``aborted_reason`` is its message, kept for text-only callers.
    """

    commanded: CartesianTrajectory
    measured_poses: FloatArray = field(repr=False)
    contacts: tuple[ContactEvent, ...]
    aborted_reason: str | None = None
    abort: AbortReport | None = None

    def __post_init__(self) -> None:
        if self.abort is not None and self.aborted_reason is None:
            object.__setattr__(self, "aborted_reason", self.abort.message)

    @property
    def completed(self) -> bool:
        return self.aborted_reason is None


FrameListener = Callable[[NDArray[np.uint8]], None]
"""Receives one RGB image (H, W, 3) of the camera it was registered for (video, live views)."""

StepCallback = Callable[[int, EndEffectorState], CartesianTrajectory | None]
"""Called after control tick k with the measured state; a returned trajectory replaces the rest
of the reference (moving goals, LMP-Adapt). Its sample 0 is the pose at tick k (it must start
where the reference is), and the sample one control period later applies at tick k + 1."""


SnapshotT = TypeVar("SnapshotT")
"""A robot's own saved-state type: opaque to callers, only the robot that made it restores it."""


@runtime_checkable
class Robot(Protocol[SnapshotT]):
    """An arm with a gripper and cameras that tracks Cartesian trajectories.

    Generic in its snapshot type, so ``SimRobot`` is a ``Robot[SimSnapshot]``.
    """

    @property
    def control_rate_hz(self) -> float: ...

    @property
    def description(self) -> RobotDescription: ...

    def observe(self) -> Observation: ...

    def end_effector_state(self) -> EndEffectorState:
        """The end effector alone, without rendering any camera."""
        ...

    def execute(
        self, trajectory: CartesianTrajectory, *, on_step: StepCallback | None = None
    ) -> ExecutionResult:
        """Track ``trajectory`` at ``control_rate_hz`` once it passes the safety envelope.

        It starts at the commanded pose, or at the measured one when contact holds the arm off
        its reference within the watchdog's bounds (the reference settles onto the arm first).
        The tracking watchdog and forbidden contacts abort it smoothly into ``abort`` (see the
        module docstring for the bounds every backend uses).

        Args:
            trajectory: the reference, sampled in time, in the base frame (m, rad).
            on_step: called at every control tick with the tick's state; it may replace the
                rest of the reference (LMP-Adapt).

        Returns:
            The measured poses, contacts, and whether and why the motion stopped early.

        Raises:
            EnvelopeViolationError: the trajectory leaves the robot's safety envelope; the
                robot has not moved.
        """
        ...

    def snapshot(self) -> SnapshotT: ...

    def restore(self, snapshot: SnapshotT) -> None: ...

    def add_frame_listener(self, listener: FrameListener, *, camera: str, every_s: float) -> None:
        """Call ``listener`` with ``camera``'s RGB image every ``every_s`` of robot time."""
        ...

    def remove_frame_listener(self, listener: FrameListener) -> None: ...


@runtime_checkable
class CapturingRobot(Protocol):
    """A robot whose look can be split: ``capture_observation`` copies what its cameras see now,
    quickly, on the control thread, as a call that can be pickled; made in another process, it
    renders that copy into an ``Observation`` there. LMP-Adapt's real-time looks use it, so the
    control loop never waits for a render or for perception (both hold Python's global lock,
    which a thread would share); a robot without it is looked at inline."""

    def capture_observation(
        self, cameras: tuple[str, ...] | None = None
    ) -> Callable[[], Observation]:
        """The state ``cameras`` (all by default) see now, as a picklable call that renders it.

        Raises:
            UnknownNameError: a camera is not on this robot.
        """
        ...
