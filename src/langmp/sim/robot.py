"""``SimRobot``: the MuJoCo tabletop behind the ``langmp.robot.Robot`` protocol.

It tracks a ``CartesianTrajectory`` at 500 Hz (resampled by cubic Hermite interpolation from
the trajectory's own rate), after checking it against the safety envelope; it observes through
its cameras; it snapshots and restores bit-for-bit. Ground-truth object state is available only
through methods named ``ground_truth_*``, which are for task checkers, never for the policy.
A replacement trajectory from ``on_step`` passes the same checks as the first one; if it is
refused, or the tracking watchdog fires (``langmp.robot.TRACKING_POSITION_BOUND_M``, a link
touching something), the reference comes smoothly to rest within the envelope instead of
stopping dead at speed (``SimRobot._stop``), and the result's ``abort`` says why.
``close()`` (or ``with SimRobot(...) as robot``) releases the cameras' GL contexts.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from langmp.angles import unwrap_near
from langmp.arrays import FloatArray
from langmp.camera import RGBDFrame
from langmp.constants import GRIPPER, YAW
from langmp.errors import InvalidInputError
from langmp.ground_truth import TickListener
from langmp.orientation import angle_between_rad, angular_velocity_rad_s
from langmp.robot import (
    TRACKING_YAW_BOUND_RAD,
    AbortKind,
    AbortReport,
    EndEffectorState,
    ExecutionResult,
    FrameListener,
    Observation,
    RobotDescription,
    StepCallback,
    ToolGeometry,
    collision_abort,
    held_start,
    tracking_abort,
)
from langmp.safety import (
    EnvelopeViolationError,
    SafetyEnvelope,
    admit_trajectory,
)
from langmp.sim.arm_contacts import ArmContactClasses
from langmp.sim.assets.panda import (
    ARM_JOINTS,
    FINGER_BELOW_TCP_M,
    FINGER_JOINTS,
    HOME_QPOS,
    MAX_GRIPPER_WIDTH_M,
    PANDA_TABLETOP_ENVELOPE,
    TCP_SITE,
)
from langmp.sim.camera import CameraRenderer
from langmp.sim.capture import CapturedState
from langmp.sim.controller import (
    CartesianController,
    ControllerState,
    wrist_yaw_rad,
    yaw_from_rotation,
)
from langmp.sim.listeners import Listeners
from langmp.sim.reference import (
    REST_AFTER_ABORT_S,
    REST_SPEED_M_S,
    abort_stop,
    control_times_s,
    min_jerk_to,
    on_yaw_branch,
    sample_oriented_at,
)
from langmp.sim.robot_ground_truth import WorldGroundTruth
from langmp.sim.scene_spec import SceneSpec
from langmp.sim.world import (
    TABLE_CENTER_XY_M,
    TABLE_HALF_SIZE_M,
    World,
    WorldConfig,
    WorldSnapshot,
)
from langmp.trajectory import CartesianTrajectory


@dataclass(frozen=True)
class SimSnapshot:
    """World physics plus controller and gripper state (opaque to callers)."""

    world: WorldSnapshot
    controller: ControllerState
    gripper_closure: float
    last_pose: FloatArray
    last_velocity: FloatArray
    orientation: FloatArray | None = None
    """The last oriented target's orientation (the quaternion option), None after a five-DoF."""


class SimRobot(WorldGroundTruth):
    """A simulated Panda on the tabletop; implements ``langmp.robot.Robot`` (and, through its
    base, ``langmp.ground_truth.GroundTruthRobot``)."""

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
        self._q7 = int(model.joint(ARM_JOINTS[6]).qposadr[0])
        data = self.world.data
        self._tcp_position = data.site_xpos[self._tcp]
        """A view into the world's MjData (its buffers live as long as it does): read per tick."""
        self._tcp_rotation = data.site_xmat[self._tcp].reshape(3, 3)
        self._qpos = data.qpos
        self._renderer = CameraRenderer(
            model, config.cameras, self.world.geom_object_ids, scene.labels
        )
        self._listeners = Listeners(self._dt)
        self._arm_contacts = ArmContactClasses.of(model)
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
            table_center_xy_m=TABLE_CENTER_XY_M,
            table_size_xy_m=(2 * TABLE_HALF_SIZE_M[0], 2 * TABLE_HALF_SIZE_M[1]),
        )

    def observe(self) -> Observation:
        frames = {name: self.render(name) for name in self._renderer.camera_names}
        return Observation(
            frames=frames,
            end_effector=self.end_effector_state(),
            joint_positions_rad=self.controller.arm_qpos(self.world.data),
            time_s=self.world.time_s,
        )

    def capture_observation(self, cameras: tuple[str, ...] | None = None) -> CapturedState:
        """``langmp.robot.CapturingRobot``: the state ``cameras`` (all by default) see now, as
        picklable data (``langmp.sim.capture``); calling it renders them, in this process or,
        off the control loop, in another one."""
        names = self.camera_names if cameras is None else cameras
        for name in names:
            self._renderer.camera(name)  # an unknown name fails here, not in the other process
        return CapturedState.of(
            self.world, names, self.end_effector_state(),
            self.controller.arm_qpos(self.world.data),
        )  # fmt: skip

    def execute(
        self,
        trajectory: CartesianTrajectory,
        *,
        on_step: StepCallback | None = None,
        clamp: bool = False,
    ) -> ExecutionResult:
        """Track ``trajectory``; refuse (``EnvelopeViolationError``) if it leaves the envelope,
        or, with ``clamp=True``, run the clamped version instead (the result's ``commanded``).

        It may start at the commanded or, when contact holds the arm off its reference within
        the watchdog's bounds, at the measured pose: the reference is then settled onto the arm
        first (see ``langmp.robot``). While it runs, the tracking watchdog stops the arm when it
        leaves the reference by more than ``TRACKING_POSITION_BOUND_M`` or
        ``TRACKING_YAW_BOUND_RAD``, or when a link (or the hand, on the table) touches something.
        A replacement returned by ``on_step`` must start at the commanded pose and fit the
        envelope (clamped first with ``clamp=True``). Either abort decelerates the reference to
        rest within the envelope, and the result's ``abort`` says why.
        """
        held = self._held_start(trajectory)
        trajectory = self._checked(trajectory, clamp, start=held)
        if held is not None:
            self.controller.reset(self.controller.arm_qpos(self.world.data))
        commanded = trajectory
        reference = self._resample(trajectory)
        measured: list[FloatArray] = []
        self.world.contacts.begin()
        self._last_target = self.commanded_pose()
        self._target_velocity = np.zeros(5)
        abort: AbortReport | None = None
        k = 0
        while k < len(reference):
            self._control_tick(reference[k])
            measured.append(self._last_pose.copy())
            abort = self._watchdog(reference[k])
            if abort is None and on_step is not None:
                replacement = on_step(len(measured) - 1, self.end_effector_state())
                if replacement is not None:
                    try:
                        replacement = self._checked(replacement, clamp)
                    except EnvelopeViolationError as error:
                        abort = AbortReport(
                            AbortKind.REPLACEMENT_REFUSED,
                            self.world.time_s,
                            "replacement trajectory refused: " + error.report.summary(),
                        )
                    else:
                        reference = self._resample(replacement)
                        k = 0
                        continue
            if abort is not None:
                measured.extend(self._stop(reference[k:]))
                if abort.kind is not AbortKind.REPLACEMENT_REFUSED:
                    measured.extend(self._rest_where_the_arm_is())
                break
            k += 1
        return ExecutionResult(
            commanded=commanded,
            measured_poses=np.array(measured).reshape(-1, 5),
            contacts=self.world.contacts.end(),
            abort=abort,
        )

    def snapshot(self) -> SimSnapshot:
        return SimSnapshot(
            world=self.world.snapshot(),
            controller=self.controller.state,
            gripper_closure=self._closure,
            last_pose=self._last_pose.copy(),
            last_velocity=self._last_velocity.copy(),
            orientation=None if self._orientation is None else self._orientation.copy(),
        )

    def restore(self, snapshot: SimSnapshot) -> None:
        self.world.restore(snapshot.world)
        self.controller.set_state(snapshot.controller)
        self._closure = snapshot.gripper_closure
        self._last_pose = snapshot.last_pose.copy()
        self._last_velocity = snapshot.last_velocity.copy()
        self._orientation = None if snapshot.orientation is None else snapshot.orientation.copy()

    # --- Convenience motions ----------------------------------------------------------------

    def move_to(
        self, pose: FloatArray, duration_s: float | None = None, *, clamp: bool = False
    ) -> ExecutionResult:
        """Minimum-jerk move from the commanded pose to ``pose`` (x, y, z, yaw, gripper)."""
        return self.execute(min_jerk_to(self.commanded_pose(), pose, duration_s), clamp=clamp)

    def hold(self, duration_s: float) -> None:
        """Keep the commanded pose and gripper for ``duration_s`` (settling, waiting)."""
        for _ in range(round(duration_s / self._dt)):
            self._hold_tick()
        self._target_velocity = np.zeros(5)

    def commanded_pose(self) -> FloatArray:
        """Where the controller is currently commanding the TCP (x, y, z, yaw, gripper).

        Its yaw is on the wrist's own branch (``wrist_yaw_rad``), so the envelope's
        ``yaw_from_azimuth_range_rad`` sees the turn joint 7 will really make.
        """
        pose = self.controller.commanded_pose()
        q7 = float(self.controller.state.q_ik[6])
        pose[YAW] = unwrap_near(float(pose[YAW]), wrist_yaw_rad(pose[:2], q7))
        return np.array([*pose, self._closure])

    def commanded_orientation(self) -> FloatArray:
        """The TCP orientation (w, x, y, z) the controller is commanding (the quaternion option's
        start; pointing down at the commanded yaw while only five-DoF trajectories ran)."""
        return self.controller.commanded_orientation()

    def end_effector_state(self) -> EndEffectorState:
        return EndEffectorState(
            pose=self._last_pose.copy(),
            velocity=self._last_velocity.copy(),
            gripper_width_m=float(sum(self.world.data.qpos[self._fingers])),
            gripper_command=self._closure,
            orientation_wxyz=self._measured_orientation(),
        )

    def _measured_orientation(self) -> FloatArray:
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, self.world.data.site_xmat[self._tcp])
        return quat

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
        self._listeners.add_frame(listener, camera, every_s)

    def remove_frame_listener(self, listener: FrameListener) -> None:
        self._listeners.remove_frame(listener)

    def add_tick_listener(self, listener: TickListener, every_s: float) -> None:
        """Call ``listener(robot)`` every ``every_s`` of simulated time. For task checkers."""
        self._listeners.add_tick(listener, every_s)

    def remove_tick_listener(self, listener: TickListener) -> None:
        self._listeners.remove_tick(listener)

    def render_rgb(self, camera: str = "front") -> NDArray[np.uint8]:
        """The camera's RGB image alone (no depth or segmentation pass)."""
        return self._renderer.render(self.world.data, camera, depth=False, segmentation=False).rgb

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
        self._last_pose = self._measure()
        self._last_velocity = np.zeros(5)
        self._last_target = self.commanded_pose()
        self._target_velocity = np.zeros(5)
        """Finite difference of the last two targets: the reference's velocity within execute."""
        self._orientation = None
        self._angular_velocity = np.zeros(3)
        """Of the last two oriented targets (rad/s, base frame): what a stop brings to rest."""
        self.hold(self.world.config.settle_s)

    # --- internals --------------------------------------------------------------------------

    def _checked(
        self, trajectory: CartesianTrajectory, clamp: bool, start: FloatArray | None = None
    ) -> CartesianTrajectory:
        """``trajectory`` if it passes the envelope from ``start`` (default: the commanded pose),
        else (``clamp``) its clamped version if that passes; otherwise ``EnvelopeViolationError``.
        """
        # Continuity is checked against the reference: a jump in it would mean unbounded speed,
        # while measured and commanded differ when the arm is pressed on something.
        held = start is not None
        start = self.commanded_pose() if start is None else start
        trajectory = on_yaw_branch(trajectory, float(start[YAW]))
        # Once the tool may be tilted (an oriented target ran), every trajectory's first
        # orientation is checked too: a five-DoF one starts pointing down.
        orientation = None
        if trajectory.oriented or self._orientation is not None:
            orientation = (
                self._measured_orientation() if held else self.controller.commanded_orientation()
            )
        return admit_trajectory(
            trajectory, self.envelope, start, clamp=clamp, start_orientation=orientation
        )

    def _held_start(self, trajectory: CartesianTrajectory) -> FloatArray | None:
        """The measured pose when ``trajectory`` starts there while contact holds the arm off
        its reference (``langmp.robot.held_start``), else None."""
        held = np.array([*self._last_pose[:4], self._closure])
        return held_start(trajectory.positions[0], self.commanded_pose(), held, self.envelope)

    def _watchdog(self, target: FloatArray) -> AbortReport | None:
        """An abort when the measured pose is off ``target`` (this tick's reference) by more
        than the tracking bounds, or a part of the arm touches what it must not."""
        now = self.world.time_s
        abort = tracking_abort(self._last_pose, target, now)
        if abort is not None:
            return abort
        if len(target) > 5:
            turn = float(angle_between_rad(self._measured_orientation(), target[5:9]))
            if turn > TRACKING_YAW_BOUND_RAD:
                return AbortReport(
                    AbortKind.WATCHDOG,
                    now,
                    f"tracking lost at t = {now:.3f} s: measured tool orientation {turn:.3f} rad "
                    f"off the reference (bound {TRACKING_YAW_BOUND_RAD} rad)",
                    yaw_error_rad=turn,
                )
        bodies = self._arm_contacts.forbidden_pair(self.world.data)
        if bodies is None:
            return None
        return collision_abort(bodies, self._last_pose, target, now)

    def _rest_where_the_arm_is(self) -> list[FloatArray]:
        """After a watchdog abort the reference is one the arm could not follow: make the
        commanded configuration the measured one, and hold until the arm is at rest (at most
        ``REST_AFTER_ABORT_S``). Returns the measured poses."""
        measured = []
        for _ in range(round(REST_AFTER_ABORT_S / self._dt)):
            self.controller.reset(self.controller.arm_qpos(self.world.data))
            self._hold_tick()
            measured.append(self._last_pose.copy())
            if np.linalg.norm(self._last_velocity[:3]) < REST_SPEED_M_S:
                break
        self.controller.reset(self.controller.arm_qpos(self.world.data))
        self._target_velocity = np.zeros(5)
        return measured

    def _stop(self, path: FloatArray) -> list[FloatArray]:
        """Decelerate the reference from its current velocity to rest inside the envelope
        (``langmp.sim.reference.abort_stop``, ``path`` the rest of the reference from the
        current target); if no stop fits, hold (no feed-forward) for as long. Returns the
        measured poses."""
        stop, duration_s = abort_stop(
            self._last_target,
            self._target_velocity,
            path,
            self.envelope,
            self.commanded_pose(),
            self._dt,
            self._orientation,
            self._angular_velocity,
        )
        if stop is not None:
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
        times = control_times_s(trajectory, self._dt)
        # Whole turns only: the reference keeps its shape, starting near the commanded yaw.
        return sample_oriented_at(
            on_yaw_branch(trajectory, float(self.commanded_pose()[YAW])), times
        )

    def _hold_tick(self) -> None:
        for _ in range(self._substeps):
            self.world.step(lambda d: self.controller.hold(d, self._closure))
        self._after_tick()

    def _control_tick(self, target: FloatArray) -> None:
        self._closure = min(max(float(target[GRIPPER]), 0.0), 1.0)
        world = self.world
        model, data = world.model, world.data
        mujoco.mj_step1(model, data)
        self.controller.command(data, target)
        mujoco.mj_step2(model, data)
        world.after_step()
        for _ in range(self._substeps - 1):
            world.step()
        pose = target[:5]
        self._target_velocity = (pose - self._last_target) / self._dt
        self._last_target = np.array(pose, dtype=np.float64)
        if len(target) > 5:
            orientation = np.array(target[5:9], dtype=np.float64)
            self._angular_velocity = (
                angular_velocity_rad_s(
                    np.stack((self._orientation, orientation)), np.array([0, self._dt])
                )[0]
                if self._orientation is not None
                else np.zeros(3)
            )
            self._orientation = orientation
        else:
            self._orientation = None
            self._angular_velocity = np.zeros(3)
        self._after_tick()

    def _after_tick(self) -> None:
        self._tick += 1
        pose = self._measure()
        self._last_velocity = (pose - self._last_pose) / self._dt
        self._last_pose = pose
        self._listeners.notify(self._tick, self.render_rgb, self)

    def _measure(self) -> FloatArray:
        """The TCP pose now, its yaw on the wrist's branch (``wrist_yaw_rad``)."""
        mujoco.mj_kinematics(self.world.model, self.world.data)
        position, qpos = self._tcp_position, self._qpos
        yaw = unwrap_near(
            yaw_from_rotation(self._tcp_rotation), wrist_yaw_rad(position, float(qpos[self._q7]))
        )
        width = float(qpos[self._fingers[0]] + qpos[self._fingers[1]])
        closure = min(max(1.0 - width / MAX_GRIPPER_WIDTH_M, 0.0), 1.0)
        return np.array([position[0], position[1], position[2], yaw, closure])
