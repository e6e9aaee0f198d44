"""``SimRobot``: the MuJoCo tabletop behind the ``langmp.robot.Robot`` protocol.

It tracks a ``CartesianTrajectory`` at 500 Hz (resampled by cubic Hermite interpolation from
the trajectory's own rate), after checking it against the safety envelope; it observes through
its cameras; it snapshots and restores bit-for-bit. Ground-truth object state is available only
through methods named ``ground_truth_*``, which are for task checkers, never for the policy.
A replacement trajectory from ``on_step`` passes the same checks as the first one; if it is
refused, the reference comes smoothly to rest within the envelope instead of stopping dead at
speed (``SimRobot._stop``).
``close()`` (or ``with SimRobot(...) as robot``) releases the cameras' GL contexts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import mujoco
import numpy as np
from numpy.typing import NDArray

from langmp.angles import unwrap_near
from langmp.camera import RGBDFrame
from langmp.constants import GRIPPER, YAW
from langmp.errors import InvalidInputError
from langmp.ground_truth import GroundTruthContact, GroundTruthPose, TickListener
from langmp.robot import (
    EndEffectorState,
    ExecutionResult,
    FrameListener,
    Observation,
    RobotDescription,
    StepCallback,
    ToolGeometry,
)
from langmp.safety import (
    EnvelopeViolationError,
    SafetyEnvelope,
    check_trajectory,
    clamp_trajectory,
)
from langmp.sim.assets.panda import (
    FINGER_BELOW_TCP_M,
    FINGER_JOINTS,
    HOME_QPOS,
    MAX_GRIPPER_WIDTH_M,
    PANDA_TABLETOP_ENVELOPE,
    TCP_SITE,
)
from langmp.sim.camera import CameraRenderer
from langmp.sim.controller import CartesianController, ControllerState, yaw_from_rotation
from langmp.sim.reference import (
    min_jerk,
    min_jerk_duration,
    sample_at,
    stop_along_path,
    stop_trajectory,
)
from langmp.sim.scene_spec import SceneSpec
from langmp.sim.world import World, WorldConfig, WorldSnapshot
from langmp.trajectory import CartesianTrajectory

FloatArray = NDArray[np.float64]

STOP_ACCEL_FRACTIONS: Final = (0.5, 1.0)
"""Fractions of the envelope's acceleration limits tried, in order, to stop after an abort: half
leaves room for the tracking error, the full limit is the last stop still inside the envelope."""


@dataclass(frozen=True)
class SimSnapshot:
    """World physics plus controller and gripper state (opaque to callers)."""

    world: WorldSnapshot
    controller: ControllerState
    gripper_closure: float
    last_pose: FloatArray
    last_velocity: FloatArray


class SimRobot:
    """A simulated Panda on the tabletop; implements ``langmp.robot.Robot``."""

    def __init__(
        self,
        scene: SceneSpec,
        *,
        config: WorldConfig | None = None,
        envelope: SafetyEnvelope | None = None,
        control_rate_hz: float = 500.0,
    ) -> None:
        config = config or WorldConfig()
        substeps = round(1.0 / (control_rate_hz * config.timestep_s))
        if substeps < 1 or abs(substeps * config.timestep_s * control_rate_hz - 1) > 1e-9:
            raise InvalidInputError(
                f"control period 1/{control_rate_hz} s must be a multiple of the physics "
                f"timestep {config.timestep_s} s"
            )
        self.world = World(scene, config)
        self.envelope = envelope or PANDA_TABLETOP_ENVELOPE
        self._rate_hz = control_rate_hz
        self._substeps = substeps
        self._dt = 1.0 / control_rate_hz
        model = self.world.model
        self.controller = CartesianController(model, self._dt)
        self._tcp = model.site(TCP_SITE).id
        self._fingers = [model.joint(j).qposadr[0] for j in FINGER_JOINTS]
        self._renderer = CameraRenderer(
            model, config.cameras, self.world.geom_object_ids, scene.labels
        )
        self._listeners: list[tuple[FrameListener, str, int]] = []
        self._tick_listeners: list[tuple[TickListener, int]] = []
        self._closed = False
        self._go_home()

    # --- Robot protocol -------------------------------------------------------------------

    @property
    def control_rate_hz(self) -> float:
        return self._rate_hz

    @property
    def description(self) -> RobotDescription:
        return RobotDescription(
            name="MuJoCo Franka Panda tabletop",
            envelope=self.envelope,
            tool=ToolGeometry(
                max_opening_m=MAX_GRIPPER_WIDTH_M, finger_below_tcp_m=FINGER_BELOW_TCP_M
            ),
            table_height_m=self.envelope.table_height_m,
        )

    def observe(self) -> Observation:
        frames = {name: self.render(name) for name in self._renderer.camera_names}
        return Observation(
            frames=frames,
            end_effector=self.end_effector_state(),
            joint_positions_rad=self.controller.arm_qpos(self.world.data),
            time_s=self.world.time_s,
        )

    def execute(
        self,
        trajectory: CartesianTrajectory,
        *,
        on_step: StepCallback | None = None,
        clamp: bool = False,
    ) -> ExecutionResult:
        """Track ``trajectory``; refuse (``EnvelopeViolationError``) if it leaves the envelope,
        or, with ``clamp=True``, run the clamped version instead (the result's ``commanded``).

        A replacement returned by ``on_step`` must start at the commanded pose and fit the
        envelope (clamped first with ``clamp=True``); otherwise the run is aborted: the reference
        decelerates to rest within the envelope, and ``aborted_reason`` says why.
        """
        trajectory = self._checked(trajectory, clamp)
        commanded = trajectory
        reference = self._resample(trajectory)
        measured: list[FloatArray] = []
        self.world.contacts.begin()
        self._last_target = self.commanded_pose()
        self._target_velocity = np.zeros(5)
        aborted: str | None = None
        k = 0
        while k < len(reference):
            self._control_tick(reference[k])
            state = self.end_effector_state()
            measured.append(state.pose)
            if on_step is not None:
                replacement = on_step(len(measured) - 1, state)
                if replacement is not None:
                    try:
                        replacement = self._checked(replacement, clamp)
                    except EnvelopeViolationError as error:
                        aborted = "replacement trajectory refused: " + error.report.summary()
                        measured.extend(self._stop(reference[k:]))
                        break
                    reference = self._resample(replacement)
                    k = 0
                    continue
            k += 1
        return ExecutionResult(
            commanded=commanded,
            measured_poses=np.array(measured).reshape(-1, 5),
            contacts=self.world.contacts.end(),
            aborted_reason=aborted,
        )

    def snapshot(self) -> SimSnapshot:
        return SimSnapshot(
            world=self.world.snapshot(),
            controller=self.controller.state,
            gripper_closure=self._closure,
            last_pose=self._last_pose.copy(),
            last_velocity=self._last_velocity.copy(),
        )

    def restore(self, snapshot: SimSnapshot) -> None:
        self.world.restore(snapshot.world)
        self.controller.set_state(snapshot.controller)
        self._closure = snapshot.gripper_closure
        self._last_pose = snapshot.last_pose.copy()
        self._last_velocity = snapshot.last_velocity.copy()

    # --- Convenience motions ----------------------------------------------------------------

    def move_to(
        self, pose: FloatArray, duration_s: float | None = None, *, clamp: bool = False
    ) -> ExecutionResult:
        """Minimum-jerk move from the commanded pose to ``pose`` (x, y, z, yaw, gripper)."""
        start = self.commanded_pose()
        goal = np.asarray(pose, float).copy()
        goal[YAW] = unwrap_near(float(goal[YAW]), float(start[YAW]))
        duration = duration_s or min_jerk_duration(start, goal)
        return self.execute(min_jerk(start, goal, duration), clamp=clamp)

    def hold(self, duration_s: float) -> None:
        """Keep the commanded pose and gripper for ``duration_s`` (settling, waiting)."""
        for _ in range(round(duration_s / self._dt)):
            self._hold_tick()
        self._target_velocity = np.zeros(5)

    def commanded_pose(self) -> FloatArray:
        """Where the controller is currently commanding the TCP (x, y, z, yaw, gripper)."""
        return np.array([*self.controller.commanded_pose(), self._closure])

    def end_effector_state(self) -> EndEffectorState:
        return EndEffectorState(
            pose=self._last_pose.copy(),
            velocity=self._last_velocity.copy(),
            gripper_width_m=float(sum(self.world.data.qpos[self._fingers])),
            gripper_command=self._closure,
        )

    def render(self, camera: str = "front") -> RGBDFrame:
        return self._renderer.render(self.world.data, camera)

    def close(self) -> None:
        """Release the cameras' GL contexts (idempotent); the robot cannot render afterwards."""
        if not self._closed:
            self._renderer.close()
            self._closed = True

    def __enter__(self) -> SimRobot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def camera_names(self) -> tuple[str, ...]:
        return self._renderer.camera_names

    def add_frame_listener(
        self, listener: FrameListener, *, camera: str = "front", every_s: float = 1 / 30
    ) -> None:
        """Call ``listener`` with ``camera``'s RGB image every ``every_s`` of simulated time."""
        if camera not in self.camera_names:
            raise InvalidInputError(
                f"camera {camera!r} is not on this robot; cameras: {', '.join(self.camera_names)}"
            )
        if not (np.isfinite(every_s) and every_s > 0):
            raise InvalidInputError(f"every_s must be > 0, got {every_s}")
        self._listeners.append((listener, camera, max(1, round(every_s / self._dt))))

    def remove_frame_listener(self, listener: FrameListener) -> None:
        # ``==``, not ``is``: a bound method is a new object each time it is looked up.
        self._listeners = [entry for entry in self._listeners if entry[0] != listener]

    def add_tick_listener(self, listener: TickListener, every_s: float) -> None:
        """Call ``listener(robot)`` every ``every_s`` of simulated time. For task checkers."""
        self._tick_listeners.append((listener, max(1, round(every_s / self._dt))))

    def remove_tick_listener(self, listener: TickListener) -> None:
        self._tick_listeners = [e for e in self._tick_listeners if e[0] != listener]

    def render_rgb(self, camera: str = "front") -> NDArray[np.uint8]:
        """The camera's RGB image alone (no depth or segmentation pass)."""
        return self._renderer.render(self.world.data, camera, depth=False, segmentation=False).rgb

    # --- Checker-only ground truth ----------------------------------------------------------

    def ground_truth_object_poses(self) -> dict[str, GroundTruthPose]:
        """True object poses by name. For task checkers only: the policy must use perception."""
        return self.world.object_poses()

    def ground_truth_contacts(self) -> tuple[GroundTruthContact, ...]:
        """Contacts active now, by entity name. For task checkers only."""
        names = self.world.entity_names
        contacts = []
        for (a, b), start_s, _ in self.world.contacts.state():
            first, second = sorted((names[a], names[b]))
            contacts.append(GroundTruthContact(first, second, start_s))
        return tuple(contacts)

    def ground_truth_time_s(self) -> float:
        return float(self.world.time_s)

    def ground_truth_joint_value(self, joint: str) -> float:
        """True value of an articulated object's joint (``"<object>/cap_hinge"``,
        ``"<object>/plug_slide"``). For task checkers only."""
        return self.world.joint_value(joint)

    def ground_truth_traces(self) -> dict[str, FloatArray]:
        """Where marker tips and the gripper pads touched the table. For task checkers only."""
        return self.world.traces()

    # --- Episodes ---------------------------------------------------------------------------

    def reset(self, scene: SceneSpec) -> None:
        """Start a new episode in ``scene`` without recompiling: the state a new
        ``SimRobot(scene)`` with the same config would have, bit for bit. ``scene`` may differ
        from the current one only in object poses (else ``InvalidInputError``). Listeners stay
        attached; cameras stay open."""
        self.world.reset(scene)
        self._go_home()

    def _go_home(self) -> None:
        """Arm at home, gripper open, controller at rest, then settle (construction and reset)."""
        model, data = self.world.model, self.world.data
        self._tick = 0
        arm = model.joint("panda_joint1").qposadr[0]
        data.qpos[arm : arm + 7] = HOME_QPOS
        data.ctrl[:7] = HOME_QPOS
        data.qpos[self._fingers] = 0.04
        mujoco.mj_forward(model, data)
        self.controller.reset(HOME_QPOS)
        self._closure = 0.0
        self._last_pose = self._measure(reference_yaw_rad=0.0)
        self._last_velocity = np.zeros(5)
        self._last_target = self.commanded_pose()
        self._target_velocity = np.zeros(5)
        """Finite difference of the last two targets: the reference's velocity within execute."""
        self.hold(self.world.config.settle_s)

    # --- internals --------------------------------------------------------------------------

    def _checked(self, trajectory: CartesianTrajectory, clamp: bool) -> CartesianTrajectory:
        """``trajectory`` if it passes the envelope from the commanded pose, else (``clamp``) its
        clamped version if that passes; otherwise ``EnvelopeViolationError``."""
        # Continuity is checked against the commanded pose: a jump in the reference would mean
        # unbounded speed, while measured and commanded differ when the arm is pressed on something.
        start = self.commanded_pose()
        report = check_trajectory(trajectory, self.envelope, start)
        if report.ok:
            return trajectory
        if not clamp:
            raise EnvelopeViolationError(report)
        clamped, _ = clamp_trajectory(trajectory, self.envelope)
        clamped_report = check_trajectory(clamped, self.envelope, start)
        if not clamped_report.ok:
            raise EnvelopeViolationError(clamped_report)
        return clamped

    def _stop(self, path: FloatArray) -> list[FloatArray]:
        """Decelerate the reference from its current velocity to rest inside the envelope: along
        its current direction, else along ``path`` (the rest of the reference, from the current
        target), each at half the envelope's acceleration limits, then at the full limits; if none
        fits, hold (no feed-forward) for as long. Returns the measured poses."""
        pose, velocity = self._last_target.copy(), self._target_velocity.copy()
        start = self.commanded_pose()
        e = self.envelope
        duration_s = 0.0
        for fraction in STOP_ACCEL_FRACTIONS:
            accel, yaw_accel = fraction * e.max_accel_m_s2, fraction * e.max_yaw_accel_rad_s2
            for stop in (
                stop_trajectory(pose, velocity, accel, yaw_accel, self._dt),
                stop_along_path(path, self._dt, velocity, accel, yaw_accel),
            ):
                if stop is None:
                    continue
                duration_s = max(duration_s, stop.duration_s)
                if check_trajectory(stop, e, start).ok:
                    return self._track(self._resample(stop))
        measured = []
        for _ in range(round(duration_s / self._dt)):
            self._hold_tick()
            measured.append(self._last_pose.copy())
        self._target_velocity = np.zeros(5)
        return measured

    def _track(self, reference: FloatArray) -> list[FloatArray]:
        measured = []
        for target in reference:
            self._control_tick(target)
            measured.append(self._last_pose.copy())
        return measured

    def _resample(self, trajectory: CartesianTrajectory) -> FloatArray:
        n = max(1, round(trajectory.duration_s / self._dt))
        times = trajectory.times_s[0] + self._dt * np.arange(1, n + 1)
        reference = sample_at(trajectory, times)
        # Whole turns only: the reference keeps its shape, starting near the commanded yaw.
        first = float(reference[0, YAW])
        turns = round((unwrap_near(first, self.controller.commanded_pose()[3]) - first) / np.pi / 2)
        reference[:, YAW] += 2 * np.pi * turns
        return reference

    def _hold_tick(self) -> None:
        for _ in range(self._substeps):
            self.world.step(lambda d: self.controller.hold(d, self._closure))
        self._after_tick()

    def _control_tick(self, target: FloatArray) -> None:
        self._closure = float(np.clip(target[GRIPPER], 0.0, 1.0))
        model, data = self.world.model, self.world.data
        mujoco.mj_step1(model, data)
        self.controller.command(data, target)
        mujoco.mj_step2(model, data)
        self.world.after_step()
        for _ in range(self._substeps - 1):
            self.world.step()
        self._target_velocity = (target - self._last_target) / self._dt
        self._last_target = np.array(target, dtype=np.float64)
        self._after_tick()

    def _after_tick(self) -> None:
        self._tick += 1
        pose = self._measure(reference_yaw_rad=float(self._last_pose[YAW]))
        self._last_velocity = (pose - self._last_pose) / self._dt
        self._last_pose = pose
        for listener, camera, every in self._listeners:
            if self._tick % every == 0:
                listener(self.render_rgb(camera))
        for tick_listener, every in self._tick_listeners:
            if self._tick % every == 0:
                tick_listener(self)

    def _measure(self, reference_yaw_rad: float) -> FloatArray:
        """The TCP pose now, its yaw unwrapped near ``reference_yaw_rad`` (the last measured)."""
        model, data = self.world.model, self.world.data
        mujoco.mj_kinematics(model, data)
        rotation = data.site_xmat[self._tcp].reshape(3, 3)
        yaw = unwrap_near(yaw_from_rotation(rotation), reference_yaw_rad)
        width = float(sum(data.qpos[self._fingers]))
        closure = 1.0 - width / MAX_GRIPPER_WIDTH_M
        return np.array([*data.site_xpos[self._tcp], yaw, closure])
