"""The MuJoCo world: compile a scene spec, step physics, snapshot/restore, record contacts.

The model is assembled with ``mujoco.MjSpec``: table (top at z = 0, the robot base frame's
origin), the Panda at the origin, the scene's objects on free joints (fixed kinds welded), and
the cameras. Snapshots hold the full integration state (``mjSTATE_INTEGRATION``: time, qpos,
qvel, act, warm-start, controls and applied forces) plus the contact and trace bookkeeping, so
restoring and re-running the same commands is bit-identical.

Contacts are reported per *entity*: a scene object's name for any of its bodies, ``"table"``,
or a robot body name (all start with ``"panda_"``, e.g. ``"panda_hand"``,
``"panda_left_finger"``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Final

import mujoco
import numpy as np
from numpy.typing import NDArray

from langmp.arrays import FloatArray
from langmp.errors import InvalidInputError
from langmp.ground_truth import GroundTruthContact, GroundTruthPose
from langmp.robot import ContactEvent
from langmp.sim.assets.panda import LINK_PREFIX, add_panda
from langmp.sim.camera import FRONT_CAMERA, CameraSpec, add_camera
from langmp.sim.objects import (
    CAP_HINGE_SUFFIX,
    CAP_UNSCREW_RAD,
    THREAD_SUFFIX,
    TIP_SUFFIX,
    build_object,
    get_kind,
)
from langmp.sim.objects.desk import USERDATA_SIZE, WIRED_KINDS, DeskLights
from langmp.sim.scene_spec import ObjectSpec, SceneSpec

TABLE: Final = "table"
GRIPPER_TRACE: Final = "panda_gripper"
"""Trace key for the finger pads touching the table (drawing with the closed gripper)."""
PAD_INK_TOLERANCE_M: Final = 0.0015
"""A finger pad whose lowest point is within this of the table top marks it. The safety
envelope's TCP floor (``TCP_MIN_HEIGHT_M``) leaves the pads about 1 mm up, which is below what
the arm tracks (a real Panda's repeatability is 0.1 mm, but its Cartesian impedance sags by a
few mm under contact): a pad that low is pressed on the table, as a pen held to paper is."""
TABLE_HALF_SIZE_M: Final = (0.6, 0.75, 0.02)
TABLE_CENTER_XY_M: Final = (0.4, 0.0)
STATE_SPEC: Final = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True)
class WorldConfig:
    """Physics and sensing options; the defaults are the tabletop every test uses."""

    timestep_s: float = 0.002
    cameras: tuple[CameraSpec, ...] = (FRONT_CAMERA,)
    settle_s: float = 0.2
    shadows: bool = False
    multisample: bool = False


@dataclass(frozen=True)
class WorldSnapshot:
    """Everything needed to put the world back exactly as it was."""

    physics: NDArray[np.float64] = field(repr=False)
    active_contacts: tuple[tuple[tuple[int, int], float, float], ...]
    traces: tuple[tuple[str, NDArray[np.float64]], ...]


def check_on_table(scene: SceneSpec) -> None:
    """Refuse a scene with an object whose footprint centre is off the table top."""
    off = [
        f"{o.name!r} at {tuple(round(v, 3) for v in o.xy_m)}"
        for o in scene.objects
        if abs(o.xy_m[0] - TABLE_CENTER_XY_M[0]) > TABLE_HALF_SIZE_M[0]
        or abs(o.xy_m[1] - TABLE_CENTER_XY_M[1]) > TABLE_HALF_SIZE_M[1]
    ]
    if off:
        lo_x, hi_x = (
            TABLE_CENTER_XY_M[0] - TABLE_HALF_SIZE_M[0],
            TABLE_CENTER_XY_M[0] + TABLE_HALF_SIZE_M[0],
        )
        raise InvalidInputError(
            f"objects off the table top (x {lo_x:.2f}..{hi_x:.2f} m, "
            f"|y| <= {TABLE_HALF_SIZE_M[1]} m): " + ", ".join(off)
        )


def build_spec(scene: SceneSpec, config: WorldConfig) -> mujoco.MjSpec:
    """The whole tabletop as an MjSpec, ready to compile."""
    check_on_table(scene)
    spec = mujoco.MjSpec()
    spec.modelname = f"langmp_{scene.name}".replace(" ", "_").replace("-", "_")
    spec.compiler.degree = False
    spec.option.timestep = config.timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    spec.visual.quality.shadowsize = 4096 if config.shadows else 0
    spec.visual.quality.offsamples = 4 if config.multisample else 0
    width = max(c.width_px for c in config.cameras)
    height = max(c.height_px for c in config.cameras)
    spec.visual.global_.offwidth = max(640, width)
    spec.visual.global_.offheight = max(480, height)
    spec.visual.map.znear = 0.01
    spec.stat.extent = 2.0
    spec.stat.center = [0.4, 0.0, 0.2]
    spec.worldbody.add_light(pos=[0.4, 0.0, 2.0], dir=[0, 0, -1], diffuse=[0.7, 0.7, 0.7])
    spec.worldbody.add_light(pos=[1.5, 1.0, 1.5], dir=[-1, -0.7, -1], diffuse=[0.3, 0.3, 0.3])
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[3, 3, 0.1],
        pos=[0, 0, -0.75],
        rgba=[0.35, 0.35, 0.38, 1],
        contype=0,
        conaffinity=0,
    )
    # The table top is a plane for contact (robust for flat objects in every MuJoCo version)
    # on a box that gives it thickness in the images.
    table = spec.worldbody.add_body(name=TABLE, pos=[*TABLE_CENTER_XY_M, 0.0])
    table.add_geom(
        name=TABLE,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[TABLE_HALF_SIZE_M[0], TABLE_HALF_SIZE_M[1], 0.01],
        rgba=[0.62, 0.5, 0.38, 1],
        contype=1,
        conaffinity=3,
        friction=[0.8, 0.005, 0.0001],
    )
    table.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=list(TABLE_HALF_SIZE_M),
        pos=[0.0, 0.0, -TABLE_HALF_SIZE_M[2] - 0.0005],
        rgba=[0.55, 0.44, 0.33, 1],
        contype=0,
        conaffinity=0,
    )
    add_panda(spec)
    if any(o.kind in WIRED_KINDS for o in scene.objects):
        # the desk's light state (langmp.sim.objects.desk.DeskLights)
        spec.nuserdata = USERDATA_SIZE
    for obj in scene.objects:
        kind = get_kind(obj.kind)
        body = spec.worldbody.add_body(
            name=obj.name,
            pos=list(_resting_pos_m(obj, scene)),
            quat=list(_yaw_quat(obj.yaw_rad)),
        )
        if not kind.fixed:
            body.add_freejoint(name=f"{obj.name}/free")
        build_object(
            body,
            obj.name,
            kind,
            obj.resolved_size_m,
            obj.resolved_rgba,
            obj.resolved_mass_kg,
            spec=spec,
        )
    for camera in config.cameras:
        add_camera(spec, camera)
    return spec


def _resting_pos_m(obj: ObjectSpec, scene: SceneSpec) -> FloatArray:
    """Root body position of an object resting at its footprint centre: on the floor of a
    container whose footprint holds that centre (an apple that starts in the bowl), or else on
    the table."""
    return np.array([obj.xy_m[0], obj.xy_m[1], _floor_under_m(obj, scene)])


def _floor_under_m(obj: ObjectSpec, scene: SceneSpec) -> float:
    for other in scene.objects:
        floor_m = get_kind(other.kind).floor_m
        if other is obj or floor_m <= 0.0:
            continue
        radius_m = min(other.resolved_size_m[:2]) / 2
        if np.hypot(obj.xy_m[0] - other.xy_m[0], obj.xy_m[1] - other.xy_m[1]) < radius_m:
            return floor_m
    return 0.0


def _yaw_quat(yaw_rad: float) -> FloatArray:
    """Unit quaternion (w, x, y, z) of a turn by ``yaw_rad`` about z."""
    return np.array([np.cos(yaw_rad / 2), 0.0, 0.0, np.sin(yaw_rad / 2)])


def same_objects(a: SceneSpec, b: SceneSpec) -> bool:
    """Whether ``a`` and ``b`` compile to the same model: the same objects, poses aside."""
    return tuple(replace(o, xy_m=(0.0, 0.0), yaw_rad=0.0) for o in a.objects) == tuple(
        replace(o, xy_m=(0.0, 0.0), yaw_rad=0.0) for o in b.objects
    )


class ContactRecorder:
    """Turns per-step MuJoCo contacts into start-of-contact events between entities, with each
    contact's peak normal force.

    The entity pairs are worked out again only when the list of touching geoms changes; in
    between, a step costs a comparison of that list and, while any contact is measured, one
    gather of the normal forces (with elliptic cones, MuJoCo's ``mj_contactForce`` is the
    contact's rows of ``efc_force``)."""

    def __init__(self, model: mujoco.MjModel, body_entity: NDArray[np.int32], names: list[str]):
        self._model = model
        self._geom_entity = body_entity[model.geom_bodyid]
        self._names = names
        order = sorted(range(len(names)), key=lambda i: names[i])
        self._rank = np.empty(len(names), dtype=np.int64)
        self._rank[order] = np.arange(len(names))
        self._active: dict[tuple[int, int], tuple[float, float]] = {}
        self._where: dict[tuple[int, int], tuple[float, float, float]] = {}
        """Where each active contact began."""
        self._events: list[ContactEvent] = []
        self._force = np.zeros(6)
        self._elliptic = model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        self._last_geoms: bytes | None = None
        """The touching geom pairs of the last step, as bytes (None: to be worked out)."""
        self._measured: list[tuple[tuple[int, int], NDArray[np.int64]]] = []
        """Each contact whose peak force is measured (not background), with its contact rows."""
        self._pairs: tuple[tuple[tuple[int, int], float], ...] | None = None
        """``active_pairs`` until the active contacts change (None: to be worked out)."""

    def update(self, data: mujoco.MjData) -> None:
        ncon = data.ncon
        geoms = data.contact.geom[:ncon]
        listed = geoms.tobytes()
        if listed != self._last_geoms:
            self._last_geoms = listed
            self._regroup(data, geoms)
        if not self._measured:
            return
        normal = self._normal_forces(data, ncon)
        for key, rows in self._measured:
            start, peak = self._active[key]
            self._active[key] = (start, max(peak, float(normal[rows].max())))

    def _regroup(self, data: mujoco.MjData, geoms: NDArray[np.int32]) -> None:
        """Which entity pairs touch now: start the new ones, end the gone ones."""
        now: dict[tuple[int, int], NDArray[np.int64]] = {}
        if len(geoms):
            ents = self._geom_entity[geoms]
            ranks = self._rank[ents]
            swap = ranks[:, 0] > ranks[:, 1]
            lo = np.where(swap, ents[:, 1], ents[:, 0])
            hi = np.where(swap, ents[:, 0], ents[:, 1])
            codes = lo * len(self._names) + hi
            codes[lo == hi] = -1
            for code in np.unique(codes):
                if code < 0:
                    continue
                key = (int(code) // len(self._names), int(code) % len(self._names))
                rows = np.flatnonzero(codes == code)
                now[key] = rows
                if key not in self._active:
                    self._pairs = None
                    x, y, z = (float(v) for v in data.contact.pos[rows[0]])
                    self._where[key] = (x, y, z)
                    self._active[key] = (float(data.time), 0.0)
        for key in [k for k in self._active if k not in now]:
            self._pairs = None
            start, peak = self._active.pop(key)
            if peak >= 0:  # background contacts (peak -1) are not reported
                self._events.append(self._event(key, start, peak))
            self._where.pop(key, None)
        self._measured = [(key, rows) for key, rows in now.items() if self._active[key][1] >= 0]

    def _normal_forces(self, data: mujoco.MjData, ncon: int) -> FloatArray:
        """|normal force| (N) of each contact; 0 for a contact without constraint rows."""
        if self._elliptic:
            address = data.contact.efc_address[:ncon]
            if not data.nefc:
                return np.zeros(ncon)
            return np.where(address >= 0, np.abs(data.efc_force[np.maximum(address, 0)]), 0.0)
        normal = np.zeros(ncon)
        for k in range(ncon):
            mujoco.mj_contactForce(self._model, data, k, self._force)
            normal[k] = abs(self._force[0])
        return normal

    def _event(self, key: tuple[int, int], start: float, peak: float) -> ContactEvent:
        return ContactEvent(
            time_s=start,
            body_a=self._names[key[0]],
            body_b=self._names[key[1]],
            max_force_n=peak,
            position_m=self._where.get(key),
        )

    def begin(self) -> None:
        """Start a recording window: contacts already active are background (not reported)."""
        self._events.clear()
        self._active = {k: (s, -1.0) for k, (s, _) in self._active.items()}
        self._measured = []

    def end(self) -> tuple[ContactEvent, ...]:
        """Events that started since ``begin``, including contacts still active, by start time."""
        events = self._events + [
            self._event(k, s, p) for k, (s, p) in self._active.items() if p >= 0
        ]
        self._events = []
        return tuple(sorted(events, key=lambda e: (e.time_s, e.body_a, e.body_b)))

    def state(self) -> tuple[tuple[tuple[int, int], float, float], ...]:
        return tuple((k, s, p) for k, (s, p) in sorted(self._active.items()))

    def active_pairs(self) -> tuple[tuple[tuple[int, int], float], ...]:
        """(entity pair, start time) of each active contact, by pair: the same tuple object
        until a contact starts or ends, so callers may keep what they derive from it."""
        if self._pairs is None:
            self._pairs = tuple((k, s) for k, (s, _) in sorted(self._active.items()))
        return self._pairs

    def reset(self) -> None:
        """Forget everything, as if just constructed."""
        self._active = {}
        self._where = {}
        self._events = []
        self._last_geoms = None
        self._measured = []
        self._pairs = None

    def set_state(self, state: tuple[tuple[tuple[int, int], float, float], ...]) -> None:
        self._active = {k: (s, p) for k, s, p in state}
        self._where = {}
        self._events = []
        self._last_geoms = None
        self._measured = []
        self._pairs = None


def _pad_ink(
    geom_xpos: FloatArray,
    geom_xmat: FloatArray,
    pads: NDArray[np.int64],
    half_m: FloatArray,
    reach_m: float,
) -> FloatArray | None:
    """Where the pads mark the table top (z = 0): the mean of the lowest points of the pad boxes
    within ``PAD_INK_TOLERANCE_M`` of it (the closed fingertips make one mark), or None.

    ``reach_m`` bounds how far below its center a pad's box reaches (its half-diagonal): pads
    whose centers are higher than that above the tolerance cannot ink, which is most ticks."""
    if not len(pads) or geom_xpos[pads, 2].min() > PAD_INK_TOLERANCE_M + reach_m:
        return None
    rot = geom_xmat[pads].reshape(-1, 3, 3)
    low = geom_xpos[pads] - np.einsum("nij,nj->ni", rot, np.sign(rot[:, 2, :]) * half_m)
    inking = low[low[:, 2] <= PAD_INK_TOLERANCE_M]
    if not len(inking):
        return None
    return np.array([*inking[:, :2].mean(axis=0), 0.0])


class World:
    """A compiled tabletop scene and its physics state."""

    def __init__(self, scene: SceneSpec, config: WorldConfig | None = None) -> None:
        self.scene = scene
        self.config = config or WorldConfig()
        self.model = build_spec(scene, self.config).compile()
        self.data = mujoco.MjData(self.model)
        names: list[str] = ["world", TABLE]
        body_entity = np.zeros(self.model.nbody, dtype=np.int32)
        object_index = {o.name: i for i, o in enumerate(scene.objects)}
        body_object = np.full(self.model.nbody, -1, dtype=np.int32)
        for b in range(1, self.model.nbody):
            body_name = self.model.body(b).name
            root = self.model.body(int(self.model.body_rootid[b])).name
            if root in object_index:
                entity, body_object[b] = root, object_index[root]
            elif body_name.startswith(LINK_PREFIX):
                entity = body_name
            else:
                entity = TABLE if body_name == TABLE else body_name
            if entity not in names:
                names.append(entity)
            body_entity[b] = names.index(entity)
        self.entity_names = tuple(names)
        self.geom_entity = body_entity[self.model.geom_bodyid]
        """Each geom's index into ``entity_names``."""
        self.geom_object_ids = body_object[self.model.geom_bodyid].astype(np.int32)
        self.contacts = ContactRecorder(self.model, body_entity, names)
        self._named: tuple[GroundTruthContact, ...] = ()
        self._named_for: object = None
        """The recorder's ``active_pairs`` that ``_named`` was made from."""
        self._root_bodies = {o.name: self.model.body(o.name).id for o in scene.objects}
        self._table_geom = self.model.geom(TABLE).id
        self._trace_geoms: dict[int, str] = {}
        for g in range(self.model.ngeom):
            name = self.model.geom(g).name
            if name.endswith(TIP_SUFFIX):
                self._trace_geoms[g] = name[: -len(TIP_SUFFIX)]
        self._pads = np.array(
            [
                g
                for g in range(self.model.ngeom)
                if self.model.geom(g).name.startswith(LINK_PREFIX)
                and self.model.geom(g).name.endswith("_pad")
            ],
            dtype=np.int64,
        )
        """Finger pad geoms: their ink is found from their poses, not from contacts."""
        self._pad_half_m = self.model.geom_size[self._pads]
        self._geom_xpos, self._geom_xmat = self.data.geom_xpos, self.data.geom_xmat
        """Views into ``data``'s buffers, which live as long as it does: read every step."""
        self._pad_reach_m = float(np.linalg.norm(self._pad_half_m, axis=1).max(initial=0.0))
        self._is_trace_geom = np.zeros(self.model.ngeom, dtype=bool)
        self._is_trace_geom[list(self._trace_geoms)] = True
        self._traces: dict[str, list[FloatArray]] = {}
        self._threads = [
            (e, int(self.model.joint(name[: -len(THREAD_SUFFIX)] + CAP_HINGE_SUFFIX).qposadr[0]))
            for e in range(self.model.neq)
            if (name := self.model.eq(e).name).endswith(THREAD_SUFFIX)
        ]
        """(equality, hinge qpos address) of each screwed cap: released once turned free."""
        self.lights = DeskLights(self.model, {o.name: o.kind for o in scene.objects})
        self._state = np.zeros(mujoco.mj_stateSize(self.model, STATE_SPEC))
        mujoco.mj_forward(self.model, self.data)

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def step(self, control: Callable[[mujoco.MjData], None] | None = None) -> None:
        """One physics step; ``control`` writes the actuators from fresh position-dependent data."""
        mujoco.mj_step1(self.model, self.data)
        if control is not None:
            control(self.data)
        mujoco.mj_step2(self.model, self.data)
        self.after_step()

    def after_step(self) -> None:
        """Bookkeeping after a physics step (for callers that run mj_step1/2 themselves)."""
        self.contacts.update(self.data)
        for eq, hinge in self._threads:
            if self.data.eq_active[eq] and self.data.qpos[hinge] >= CAP_UNSCREW_RAD:
                self.data.eq_active[eq] = 0
        self.lights.step(self.model, self.data)
        self._record_traces()

    def _record_traces(self) -> None:
        pad_ink = _pad_ink(
            self._geom_xpos, self._geom_xmat, self._pads, self._pad_half_m, self._pad_reach_m
        )
        if pad_ink is not None:
            self._add_ink(GRIPPER_TRACE, pad_ink)
        ncon = self.data.ncon
        if not ncon or not self._trace_geoms:
            return
        geoms = self.data.contact.geom[:ncon]
        on_table = geoms == self._table_geom
        other = np.where(on_table[:, 0], geoms[:, 1], np.where(on_table[:, 1], geoms[:, 0], -1))
        hits = np.flatnonzero((other >= 0) & self._is_trace_geom[np.maximum(other, 0)])
        for k in hits:
            self._add_ink(self._trace_geoms[int(other[k])], np.array(self.data.contact.pos[k]))

    def _add_ink(self, key: str, point: FloatArray) -> None:
        trace = self._traces.setdefault(key, [])
        if not trace or np.linalg.norm(trace[-1][:2] - point[:2]) > 1e-3:
            trace.append(point)

    def traces(self) -> dict[str, FloatArray]:
        """Points (N, 3) where each marker tip touched the table (and, under ``GRIPPER_TRACE``,
        where a finger pad came within ``PAD_INK_TOLERANCE_M`` of it)."""
        return {k: np.array(v).reshape(-1, 3) for k, v in self._traces.items()}

    def clear_traces(self) -> None:
        self._traces.clear()

    def active_contacts(self) -> tuple[GroundTruthContact, ...]:
        """Contacts active now, by entity name (each pair's names sorted), by pair."""
        pairs = self.contacts.active_pairs()
        if pairs is not self._named_for:
            names = self.entity_names
            named = []
            for (a, b), start_s in pairs:
                first, second = sorted((names[a], names[b]))
                named.append(GroundTruthContact(first, second, start_s))
            self._named = tuple(named)
            self._named_for = pairs
        return self._named

    def object_poses(self) -> dict[str, GroundTruthPose]:
        """Ground-truth object poses; for task checkers only, never for the policy."""
        return {
            name: GroundTruthPose(self.data.xpos[b].copy(), self.data.xquat[b].copy())
            for name, b in self._root_bodies.items()
        }

    def joint_value(self, joint: str) -> float:
        """Position of a named 1-DoF joint (cap hinge, plug slide), for checkers."""
        return float(self.data.qpos[self.model.joint(joint).qposadr[0]])

    def light_on(self, light: str) -> bool:
        """Whether the desk's LED or bulb named ``light`` is lit, for checkers."""
        return self.lights.is_on(self.data, light)

    def set_parts(self, joints_m: dict[str, float], led_on: bool | None = None) -> None:
        """Start the desk's parts elsewhere than at rest: each named slide at its value (m) and
        the LED on or off (None: as it is), standing still (a CALVIN scene's start state)."""
        for joint, value in joints_m.items():
            self.data.qpos[self.model.joint(joint).qposadr[0]] = value
            self.data.qvel[self.model.joint(joint).dofadr[0]] = 0.0
        if led_on is not None:
            self.lights.set_led(self.model, self.data, led_on)
        mujoco.mj_forward(self.model, self.data)
        self.lights.paint(self.model, self.data)

    def snapshot(self) -> WorldSnapshot:
        mujoco.mj_getState(self.model, self.data, self._state, STATE_SPEC)
        return WorldSnapshot(
            physics=self._state.copy(),
            active_contacts=self.contacts.state(),
            traces=tuple((k, np.array(v)) for k, v in self._traces.items()),
        )

    def restore(self, snapshot: WorldSnapshot) -> None:
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_setState(self.model, self.data, snapshot.physics, STATE_SPEC)
        mujoco.mj_forward(self.model, self.data)  # derived quantities for poses and rendering
        # mj_forward overwrote the solver warm-start (part of the state) in some MuJoCo versions.
        mujoco.mj_setState(self.model, self.data, snapshot.physics, STATE_SPEC)
        self.contacts.set_state(snapshot.active_contacts)
        self._traces = {k: list(v) for k, v in snapshot.traces}
        self.lights.paint(self.model, self.data)

    def reset(self, scene: SceneSpec) -> None:
        """Put the world back to its freshly compiled state with ``scene``'s poses, without
        recompiling (Gymnasium's reset). ``scene`` must have the same objects as the compiled one
        (``same_objects``); build a new ``World`` otherwise."""
        if not same_objects(self.scene, scene):
            raise InvalidInputError(
                f"cannot reset a world of {[o.name for o in self.scene.objects]} to scene "
                f"{scene.name!r} of {[o.name for o in scene.objects]}: only poses may change; "
                "build a new World for other objects"
            )
        check_on_table(scene)
        for obj in scene.objects:
            # what the compiler writes: the root body's pose, a free joint's qpos0 and spring pose
            pos, quat = _resting_pos_m(obj, scene), _yaw_quat(obj.yaw_rad)
            body = self._root_bodies[obj.name]
            self.model.body_pos[body], self.model.body_quat[body] = pos, quat
            if not get_kind(obj.kind).fixed:
                adr = self.model.joint(f"{obj.name}/free").qposadr[0]
                self.model.qpos0[adr : adr + 7] = np.concatenate((pos, quat))
                self.model.qpos_spring[adr : adr + 7] = self.model.qpos0[adr : adr + 7]
        mujoco.mj_setConst(self.model, self.data)  # e.g. the solver's inverse weights at qpos0
        mujoco.mj_resetData(self.model, self.data)
        self.scene = scene
        self.contacts.reset()
        self._traces.clear()
        mujoco.mj_forward(self.model, self.data)
        self.lights.paint(self.model, self.data)
