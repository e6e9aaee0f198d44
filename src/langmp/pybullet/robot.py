"""``PyBulletRobot``: the Franka Panda of ``pybullet_data`` behind ``langmp.robot.Robot``.

PyBullet runs headless (``DIRECT``) at 240 Hz; the controller runs at the same rate. Each tick
turns the reference pose (x, y, z, yaw, gripper) into joint targets by IK on a kinematic copy of
the arm, tracked by the joints' position motors (``langmp.pybullet.joint_control``). Every
trajectory is checked against the envelope from the commanded pose (or, for an arm held off it
by contact, the measured one) before anything moves; while it runs, the tracking watchdog and
forbidden contacts (``langmp.pybullet.contacts``) stop it smoothly, as on ``SimRobot`` (the
contract is in ``langmp.robot``). ``snapshot`` is ``saveState`` plus the controller's state
(motor targets, which ``restoreState`` does not hold). Ground truth is read only through
``ground_truth_*`` methods, for checkers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Final

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from langmp.angles import unwrap_near
from langmp.arrays import FloatArray
from langmp.camera import RGBDFrame
from langmp.constants import GRIPPER, YAW
from langmp.errors import InvalidInputError, UnknownNameError
from langmp.ground_truth import GroundTruthContact, GroundTruthPose, TickListener
from langmp.pybullet.camera import PyBulletCamera
from langmp.pybullet.contacts import ArmContacts, ContactLog, ContactState, Pair
from langmp.pybullet.joint_control import inverse_kinematics, load_ik_arm, send_motor_commands
from langmp.pybullet.panda import (
    ARM_JOINTS,
    BASE_LINK,
    FINGER_JOINTS,
    FINGER_TRAVEL_M,
    HOME_JOINTS_RAD,
    PYBULLET_PANDA_ENVELOPE,
    PYBULLET_PANDA_TOOL,
    TCP_LINK,
)
from langmp.pybullet.scene import PHYSICS_RATE_HZ, frame_pose, load_world
from langmp.robot import (
    AbortKind,
    AbortReport,
    EndEffectorState,
    ExecutionResult,
    FrameListener,
    Observation,
    RobotDescription,
    StepCallback,
    collision_abort,
    held_start,
    tracking_abort,
)
from langmp.safety import EnvelopeViolationError, SafetyEnvelope, admit_trajectory
from langmp.sim.camera import FRONT_CAMERA, CameraSpec
from langmp.sim.controller import yaw_from_rotation
from langmp.sim.listeners import Listeners
from langmp.sim.reference import (
    REST_AFTER_ABORT_S,
    REST_SPEED_M_S,
    control_times_s,
    envelope_stop,
    min_jerk_to,
    on_yaw_branch,
    sample_at,
)
from langmp.sim.scene_spec import SceneSpec
from langmp.sim.world import TABLE, TABLE_CENTER_XY_M, TABLE_HALF_SIZE_M
from langmp.trajectory import CartesianTrajectory

FINGER_FRICTION: Final = 1.5


@dataclass(frozen=True)
class PyBulletSnapshot:
    """PyBullet's in-memory state id plus the controller's state (opaque to callers)."""

    state_id: int
    steps: int
    joint_command: FloatArray = field(repr=False)
    joint_velocity_command: FloatArray = field(repr=False)
    closure: float
    last_pose: FloatArray = field(repr=False)
    last_velocity: FloatArray = field(repr=False)
    last_target: FloatArray = field(repr=False)
    contacts: ContactState
    forbidden: frozenset[Pair]


class PyBulletRobot:
    """A PyBullet Panda on the tabletop; implements ``langmp.robot.Robot`` and
    ``langmp.ground_truth.GroundTruthRobot``."""

    def __init__(
        self,
        scene: SceneSpec,
        *,
        cameras: tuple[CameraSpec, ...] = (FRONT_CAMERA,),
        envelope: SafetyEnvelope | None = None,
        control_rate_hz: float = PHYSICS_RATE_HZ,
        settle_s: float = 0.2,
    ) -> None:
        substeps = round(PHYSICS_RATE_HZ / control_rate_hz)
        if substeps < 1 or abs(substeps * control_rate_hz - PHYSICS_RATE_HZ) > 1e-9:
            raise InvalidInputError(
                f"control rate {control_rate_hz} Hz must divide the physics rate "
                f"{PHYSICS_RATE_HZ} Hz (e.g. 240, 120 or 60)"
            )
        self.scene = scene
        self.envelope = envelope or PYBULLET_PANDA_ENVELOPE
        self._rate_hz = control_rate_hz
        self._substeps = substeps
        self._dt = 1.0 / control_rate_hz
        loaded = load_world(scene)
        self._client, self._table, self._arm = loaded.client, loaded.table, loaded.arm
        self._objects = loaded.objects
        c = self._client
        entities = {self._table: TABLE}
        entities.update({b.body_id: name for name, b in self._objects.items()})
        links = {-1: BASE_LINK} | {
            j: pb.getJointInfo(self._arm, j, physicsClientId=c)[12].decode()
            for j in range(pb.getNumJoints(self._arm, physicsClientId=c))
        }
        self._arm_contacts = ArmContacts.of(self._arm, self._table, links, entities)
        self._forbidden: frozenset[Pair] = frozenset()
        """The forbidden contacts (arm part, other) of the last control tick."""
        self._way_out: frozenset[Pair] = frozenset()
        """Forbidden contacts already there when this motion began, while they last: the motion
        that backs away from a collision must not abort on it (the tracking bound still holds)."""
        self._cameras = {
            spec.name: PyBulletCamera(
                c, spec, {b.body_id: i for i, b in enumerate(self._objects.values())}
            )
            for spec in cameras
        }
        self._ik_client, self._ik_arm = load_ik_arm()
        home = [*HOME_JOINTS_RAD, FINGER_TRAVEL_M, FINGER_TRAVEL_M]
        for arm, client in ((self._arm, c), (self._ik_arm, self._ik_client)):
            for j, q in zip(self._movable, home, strict=True):
                pb.resetJointState(arm, j, q, physicsClientId=client)
        for j in FINGER_JOINTS:
            pb.changeDynamics(self._arm, j, lateralFriction=FINGER_FRICTION, physicsClientId=c)
        self._contacts = ContactLog()
        self._listeners = Listeners(self._dt)
        self._steps = 0
        self._tick = 0
        self._q_command = np.array(HOME_JOINTS_RAD, dtype=np.float64)
        self._qd_command = np.zeros(7)
        self._closure = 0.0
        self._last_pose = self._measure(reference_yaw_rad=0.0)
        self._last_velocity = np.zeros(5)
        self._last_target = self._last_pose.copy()
        self._last_target[GRIPPER] = 0.0
        self._target_velocity = np.zeros(5)
        self._closed = False
        self.hold(settle_s)

    @property
    def _movable(self) -> tuple[int, ...]:
        return (*ARM_JOINTS, *FINGER_JOINTS)

    # --- Robot protocol -------------------------------------------------------------------

    @property
    def control_rate_hz(self) -> float:
        return self._rate_hz

    @property
    def description(self) -> RobotDescription:
        return RobotDescription(
            name="PyBullet Franka Panda tabletop (pybullet_data franka_panda)",
            envelope=self.envelope,
            tool=PYBULLET_PANDA_TOOL,
            table_height_m=self.envelope.table_height_m,
            table_center_xy_m=TABLE_CENTER_XY_M,
            table_size_xy_m=(2 * TABLE_HALF_SIZE_M[0], 2 * TABLE_HALF_SIZE_M[1]),
        )

    @property
    def camera_names(self) -> tuple[str, ...]:
        return tuple(self._cameras)

    def observe(self) -> Observation:
        return Observation(
            frames={name: self.render(name) for name in self._cameras},
            end_effector=self.end_effector_state(),
            joint_positions_rad=self._joint_positions()[:7],
            time_s=self.ground_truth_time_s(),
        )

    def end_effector_state(self) -> EndEffectorState:
        return EndEffectorState(
            pose=self._last_pose.copy(),
            velocity=self._last_velocity.copy(),
            gripper_width_m=self._gripper_width_m(),
            gripper_command=self._closure,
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

        As ``SimRobot.execute``: it may start at the measured pose while contact holds the arm
        off its reference within the watchdog's bounds (the reference settles onto the arm
        first); the tracking watchdog and forbidden contacts (a link touching anything, the hand
        or its flange touching the table) stop it smoothly and it rests where the arm is; a
        replacement from ``on_step`` passes the same check, and a refused one stops it.
        ``abort`` says why.
        """
        held = self._held_start(trajectory)
        trajectory = self._checked(trajectory, clamp, start=held)
        if held is not None:
            self._settle_onto_arm(held)
        commanded = trajectory
        reference = self._resample(trajectory)
        measured: list[FloatArray] = []
        self._contacts.begin()
        self._way_out = self._forbidden
        self._target_velocity = np.zeros(5)
        abort: AbortReport | None = None
        k = 0
        while k < len(reference):
            self._control_tick(reference[k])
            state = self.end_effector_state()
            measured.append(state.pose)
            abort = self._watchdog(reference[k])
            if abort is None and on_step is not None:
                replacement = on_step(len(measured) - 1, state)
                if replacement is not None:
                    try:
                        replacement = self._checked(replacement, clamp)
                    except EnvelopeViolationError as error:
                        abort = AbortReport(
                            AbortKind.REPLACEMENT_REFUSED,
                            self.ground_truth_time_s(),
                            "replacement trajectory refused: " + error.report.summary(),
                        )
                    else:
                        reference = self._resample(replacement)
                        k = 0
                        continue
            if abort is not None:
                tracking = abort.kind is AbortKind.REPLACEMENT_REFUSED
                stopped, lost = self._stop(reference[k:], watch=tracking)
                measured.extend(stopped)
                if not tracking or lost:
                    measured.extend(self._rest_where_the_arm_is())
                break
            k += 1
        return ExecutionResult(
            commanded=commanded,
            measured_poses=np.array(measured).reshape(-1, 5),
            contacts=self._contacts.end(),
            abort=abort,
        )

    def snapshot(self) -> PyBulletSnapshot:
        return PyBulletSnapshot(
            state_id=pb.saveState(physicsClientId=self._client),
            steps=self._steps,
            joint_command=self._q_command.copy(),
            joint_velocity_command=self._qd_command.copy(),
            closure=self._closure,
            last_pose=self._last_pose.copy(),
            last_velocity=self._last_velocity.copy(),
            last_target=self._last_target.copy(),
            contacts=self._contacts.state(),
            forbidden=self._forbidden,
        )

    def restore(self, snapshot: PyBulletSnapshot) -> None:
        pb.restoreState(stateId=snapshot.state_id, physicsClientId=self._client)
        self._steps = snapshot.steps
        self._q_command = snapshot.joint_command.copy()
        self._qd_command = snapshot.joint_velocity_command.copy()
        self._closure = snapshot.closure
        self._last_pose = snapshot.last_pose.copy()
        self._last_velocity = snapshot.last_velocity.copy()
        self._last_target = snapshot.last_target.copy()
        self._target_velocity = np.zeros(5)
        self._contacts.set_state(snapshot.contacts)
        self._forbidden = snapshot.forbidden
        send_motor_commands(
            self._client, self._arm, self._q_command, self._qd_command, self._closure
        )

    def add_frame_listener(
        self, listener: FrameListener, *, camera: str = "front", every_s: float = 1 / 30
    ) -> None:
        """Call ``listener`` with ``camera``'s RGB image every ``every_s`` of simulated time."""
        self._camera(camera)
        self._listeners.add_frame(listener, camera, every_s)

    def remove_frame_listener(self, listener: FrameListener) -> None:
        self._listeners.remove_frame(listener)

    # --- Convenience motions and rendering --------------------------------------------------

    def move_to(
        self, pose: FloatArray, duration_s: float | None = None, *, clamp: bool = False
    ) -> ExecutionResult:
        """Minimum-jerk move from the commanded pose to ``pose`` (x, y, z, yaw, gripper)."""
        return self.execute(min_jerk_to(self.commanded_pose(), pose, duration_s), clamp=clamp)

    def hold(self, duration_s: float) -> None:
        """Keep the commanded joints and gripper for ``duration_s`` (settling, waiting)."""
        self._qd_command = np.zeros(7)
        for _ in range(round(duration_s / self._dt)):
            self._step_physics()
            self._after_tick()
        self._target_velocity = np.zeros(5)

    def commanded_pose(self) -> FloatArray:
        """The reference pose last commanded (x, y, z, yaw, gripper)."""
        pose = self._last_target.copy()
        pose[GRIPPER] = self._closure
        return pose

    def render(self, camera: str = "front") -> RGBDFrame:
        return self._camera(camera).render(self.ground_truth_time_s(), self.scene.labels)

    def render_rgb(self, camera: str = "front") -> NDArray[np.uint8]:
        """The camera's RGB image alone (no depth or segmentation)."""
        frame = self._camera(camera).render(
            self.ground_truth_time_s(), self.scene.labels, depth=False, segmentation=False
        )
        return frame.rgb

    def close(self) -> None:
        """Disconnect from PyBullet (idempotent); the robot cannot be used afterwards."""
        if not self._closed:
            pb.disconnect(physicsClientId=self._client)
            pb.disconnect(physicsClientId=self._ik_client)
            self._closed = True

    def __enter__(self) -> PyBulletRobot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- Checker-only ground truth ----------------------------------------------------------

    def ground_truth_object_poses(self) -> dict[str, GroundTruthPose]:
        """True poses of each object's frame (footprint centre). For task checkers only."""
        return {name: frame_pose(self._client, built) for name, built in self._objects.items()}

    def ground_truth_contacts(self) -> tuple[GroundTruthContact, ...]:
        """Contacts active now, by entity name. For task checkers only."""
        return tuple(GroundTruthContact(a, b, start) for (a, b), start, _ in self._contacts.state())

    def ground_truth_time_s(self) -> float:
        return self._steps / PHYSICS_RATE_HZ

    def add_tick_listener(self, listener: TickListener, every_s: float) -> None:
        """Call ``listener(robot)`` every ``every_s`` of simulated time. For task checkers."""
        self._listeners.add_tick(listener, every_s)

    def remove_tick_listener(self, listener: TickListener) -> None:
        self._listeners.remove_tick(listener)

    # --- internals --------------------------------------------------------------------------

    def _camera(self, name: str) -> PyBulletCamera:
        try:
            return self._cameras[name]
        except KeyError:
            raise UnknownNameError(
                f"camera {name!r} is not on this robot; cameras: {', '.join(self._cameras)}"
            ) from None

    def _checked(
        self, trajectory: CartesianTrajectory, clamp: bool, start: FloatArray | None = None
    ) -> CartesianTrajectory:
        """``trajectory`` (on the wrist's yaw branch) if it passes the envelope from ``start``
        (default: the commanded pose), else (``clamp``) its clamped version if that passes;
        otherwise ``EnvelopeViolationError``. A trajectory with full orientations (the
        quaternion option) is refused: this backend tracks the tool pointing down, turned by
        yaw."""
        if trajectory.oriented:
            raise InvalidInputError(
                "the PyBullet Panda tracks yaw only (the tool pointing down); run "
                "--orientation quaternion on the MuJoCo robot"
            )
        start = self.commanded_pose() if start is None else start
        trajectory = on_yaw_branch(trajectory, float(start[YAW]))
        return admit_trajectory(trajectory, self.envelope, start, clamp=clamp)

    def _held_start(self, trajectory: CartesianTrajectory) -> FloatArray | None:
        """The measured pose when ``trajectory`` starts there while contact holds the arm off
        its reference (``langmp.robot.held_start``), else None."""
        held = np.array([*self._last_pose[:4], self._closure])
        return held_start(trajectory.positions[0], self.commanded_pose(), held, self.envelope)

    def _settle_onto_arm(self, pose: FloatArray) -> None:
        """Make the measured configuration (at ``pose``) the commanded one, without moving."""
        self._q_command = self._joint_positions()[:7]
        self._qd_command = np.zeros(7)
        self._last_target = np.array(pose, dtype=np.float64)
        self._target_velocity = np.zeros(5)

    def _watchdog(self, target: FloatArray) -> AbortReport | None:
        """An abort when the measured pose is off ``target`` (this tick's reference) by more
        than the tracking bounds, or a part of the arm touched what it must not this tick."""
        now = self.ground_truth_time_s()
        abort = tracking_abort(self._last_pose, target, now)
        self._way_out &= self._forbidden
        new = sorted(self._forbidden - self._way_out)
        if abort is None and new:
            return collision_abort(new[0], self._last_pose, target, now)
        return abort

    def _stop(self, path: FloatArray, *, watch: bool) -> tuple[list[FloatArray], bool]:
        """Bring the reference to rest inside the envelope (``envelope_stop``, ``path`` the rest
        of the reference); hold if no stop fits. With ``watch`` (the arm was tracking), the
        watchdog runs on every tick and ends the stop when it fires. Returns the measured poses
        and whether it fired."""
        stop, duration_s = envelope_stop(
            self._last_target,
            self._target_velocity,
            path,
            self.envelope,
            self.commanded_pose(),
            self._dt,
        )
        measured = []
        if stop is not None:
            for target in self._resample(stop):
                self._control_tick(target)
                measured.append(self._last_pose.copy())
                if watch and self._watchdog(target) is not None:
                    return measured, True
            return measured, False
        self._qd_command = np.zeros(7)
        for _ in range(round(duration_s / self._dt)):
            self._step_physics()
            self._after_tick()
            measured.append(self._last_pose.copy())
        self._target_velocity = np.zeros(5)
        return measured, False

    def _rest_where_the_arm_is(self) -> list[FloatArray]:
        """After a watchdog abort the reference is one the arm could not follow: command the
        measured joints, and hold until the arm is at rest (at most ``REST_AFTER_ABORT_S``);
        the reference is then the measured pose. Returns the measured poses."""
        measured = []
        for _ in range(round(REST_AFTER_ABORT_S / self._dt)):
            self._q_command = self._joint_positions()[:7]
            self._qd_command = np.zeros(7)
            self._step_physics()
            self._after_tick()
            measured.append(self._last_pose.copy())
            if np.linalg.norm(self._last_velocity[:3]) < REST_SPEED_M_S:
                break
        self._settle_onto_arm(np.array([*self._last_pose[:4], self._closure]))
        return measured

    def _resample(self, trajectory: CartesianTrajectory) -> FloatArray:
        times = control_times_s(trajectory, self._dt)
        # Whole turns only: the reference keeps its shape, starting near the commanded yaw.
        return sample_at(on_yaw_branch(trajectory, float(self._last_target[YAW])), times)

    def _control_tick(self, target: FloatArray) -> None:
        self._closure = float(np.clip(target[GRIPPER], 0.0, 1.0))
        q = inverse_kinematics(self._ik_client, self._ik_arm, self._q_command, target)
        self._qd_command = (q - self._q_command) / self._dt
        self._q_command = q
        self._step_physics()
        self._target_velocity = (target - self._last_target) / self._dt
        self._last_target = np.array(target, dtype=np.float64)
        self._after_tick()

    def _step_physics(self) -> None:
        send_motor_commands(
            self._client, self._arm, self._q_command, self._qd_command, self._closure
        )
        forbidden: set[Pair] = set()
        for _ in range(self._substeps):
            pb.stepSimulation(physicsClientId=self._client)
            self._steps += 1
            points = pb.getContactPoints(physicsClientId=self._client)
            self._contacts.update(
                self._arm_contacts.contact_forces(points), self.ground_truth_time_s()
            )
            forbidden.update(self._arm_contacts.forbidden_contacts(points))
        self._forbidden = frozenset(forbidden)

    def _after_tick(self) -> None:
        self._tick += 1
        pose = self._measure(reference_yaw_rad=float(self._last_pose[YAW]))
        self._last_velocity = (pose - self._last_pose) / self._dt
        self._last_pose = pose
        self._listeners.notify(self._tick, self.render_rgb, self)

    def _joint_positions(self) -> FloatArray:
        states = pb.getJointStates(self._arm, self._movable, physicsClientId=self._client)
        return np.array([s[0] for s in states])

    def _finger_positions(self) -> list[float]:
        states = pb.getJointStates(self._arm, FINGER_JOINTS, physicsClientId=self._client)
        return [float(s[0]) for s in states]

    def _gripper_width_m(self) -> float:
        return float(sum(self._finger_positions()))

    def _measure(self, reference_yaw_rad: float) -> FloatArray:
        """The TCP pose now, its yaw unwrapped near ``reference_yaw_rad`` (the last measured)."""
        state = pb.getLinkState(
            self._arm, TCP_LINK, computeForwardKinematics=True, physicsClientId=self._client
        )
        rotation = np.array(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        yaw = unwrap_near(yaw_from_rotation(rotation), reference_yaw_rad)
        closure = 1.0 - self._gripper_width_m() / (2 * FINGER_TRAVEL_M)
        return np.array([*state[4], yaw, closure])
