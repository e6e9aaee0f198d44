"""Scene objects in PyBullet, built from the same ``SceneSpec`` as the MuJoCo tabletop.

Each kind becomes a compound of PyBullet primitives sized from ``ObjectSpec.resolved_size_m``
(the object library's sizes): box-like kinds are boxes, bottles, cans, markers and plates are
cylinders, fruits are spheres on a small flat disc (so they rest without rolling, as in the
MuJoCo library), the banana is an arc of capsules, cups and bowls are a disc and a ring of wall
boxes so their cavity is open. Other kinds are refused with the list of supported ones.
The table is a static box whose top is z = 0 (the base frame's origin), as in ``langmp.sim``;
``load_world`` builds it, the Panda and the objects in a new headless client.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
import pybullet as pb
import pybullet_data

from langmp.errors import UnknownNameError
from langmp.ground_truth import GroundTruthPose
from langmp.pybullet.panda import URDF
from langmp.sim.objects import Size
from langmp.sim.scene_spec import ObjectSpec, SceneSpec
from langmp.sim.world import TABLE_CENTER_XY_M, TABLE_HALF_SIZE_M

Quat = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]
PHYSICS_RATE_HZ: Final = 240.0
IDENTITY: Final[Quat] = (0.0, 0.0, 0.0, 1.0)
OBJECT_FRICTION: Final = 1.0
TABLE_RGBA: Final = (0.62, 0.5, 0.38, 1.0)


@dataclass(frozen=True)
class Part:
    """One primitive of an object, in the object's frame (footprint centre on the table, z up).

    ``dims_m``: half extents (box), (radius,) (sphere), (radius, length) (cylinder, capsule,
    along the part's z). ``quat_xyzw`` is PyBullet's quaternion order.
    """

    shape: int
    dims_m: tuple[float, ...]
    pos_m: Vec3
    quat_xyzw: Quat = IDENTITY


def _box(s: Size) -> list[Part]:
    return [Part(pb.GEOM_BOX, (s[0] / 2, s[1] / 2, s[2] / 2), (0.0, 0.0, s[2] / 2))]


def _cylinder(s: Size) -> list[Part]:
    return [Part(pb.GEOM_CYLINDER, (s[0] / 2, s[2]), (0.0, 0.0, s[2] / 2))]


def _sphere(s: Size) -> list[Part]:
    return [Part(pb.GEOM_SPHERE, (s[0] / 2,), (0.0, 0.0, s[0] / 2))]


def _fruit(s: Size) -> list[Part]:
    radius = min(s) / 2
    return [
        Part(pb.GEOM_CYLINDER, (0.3 * s[0], 0.004), (0.0, 0.0, 0.002)),
        Part(pb.GEOM_SPHERE, (radius,), (0.0, 0.0, s[2] - radius)),
    ]


def _banana(s: Size) -> list[Part]:
    """Four capsules on an arc, as the MuJoCo banana."""
    radius = s[2] / 2
    angles = np.linspace(-0.6, 0.6, 5)
    arc_r = (s[0] / 2 - radius) / np.sin(0.6)
    points = [
        (arc_r * np.sin(a), arc_r * (np.cos(a) - np.cos(0.6)) - s[1] / 2 + radius) for a in angles
    ]
    parts = []
    for a, b in itertools.pairwise(points):
        heading = float(np.arctan2(b[1] - a[1], b[0] - a[0]))
        quat = pb.getQuaternionFromEuler((0.0, np.pi / 2, heading))
        length = float(np.hypot(b[0] - a[0], b[1] - a[1]))
        mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, radius)
        parts.append(Part(pb.GEOM_CAPSULE, (radius, length), mid, tuple(quat)))
    return parts


def _ring(
    inner_radius_m: float, wall_m: float, height_m: float, tilt_rad: float, n: int
) -> list[Part]:
    """A wall of ``n`` boxes around a circle; ``tilt_rad`` leans them outward (bowls)."""
    half_chord = inner_radius_m * np.tan(np.pi / n) + wall_m / 2
    r_mid = inner_radius_m + wall_m / 2 + np.sin(tilt_rad) * height_m / 2
    parts = []
    for k in range(n):
        phi = 2 * np.pi * k / n
        pos = (r_mid * np.cos(phi), r_mid * np.sin(phi), np.cos(tilt_rad) * height_m / 2)
        quat = pb.getQuaternionFromEuler((0.0, tilt_rad, phi))
        dims = (wall_m / 2, half_chord, height_m / 2)
        parts.append(Part(pb.GEOM_BOX, dims, pos, tuple(quat)))
    return parts


def _cup(s: Size) -> list[Part]:
    wall = 0.005
    return [
        Part(pb.GEOM_CYLINDER, (s[0] / 2, 0.01), (0.0, 0.0, 0.005)),
        *_ring(s[0] / 2 - wall, wall, s[2], 0.0, 14),
    ]


def _bowl(s: Size) -> list[Part]:
    bottom_r = 0.28 * s[0]
    run = s[0] / 2 - bottom_r - 0.006
    tilt = float(np.arctan2(run, s[2]))
    return [
        Part(pb.GEOM_CYLINDER, (bottom_r + 0.01, 0.01), (0.0, 0.0, 0.005)),
        *_ring(bottom_r, 0.006, float(np.hypot(run, s[2])), tilt, 16),
    ]


SHAPES: Final[dict[str, Callable[[Size], list[Part]]]] = {
    "box": _box,
    "cube": _box,
    "sponge": _box,
    "towel": _box,
    "bread": _box,
    "tissue": _box,
    "chip bag": _box,
    "can": _cylinder,
    "bottle": _cylinder,
    "capped bottle": _cylinder,
    "marker": _cylinder,
    "plate": _cylinder,
    "ball": _sphere,
    "apple": _fruit,
    "orange": _fruit,
    "pear": _fruit,
    "banana": _banana,
    "cup": _cup,
    "bowl": _bowl,
}
"""The object library's kinds this backend builds, each as a function of its size."""


def object_parts(obj: ObjectSpec) -> list[Part]:
    """The primitives of ``obj``, or ``UnknownNameError`` naming the kinds this backend builds."""
    try:
        shape = SHAPES[obj.kind]
    except KeyError:
        raise UnknownNameError(
            f"object {obj.name!r}: kind {obj.kind!r} is not built by the PyBullet backend; "
            f"supported kinds: {', '.join(sorted(SHAPES))}"
        ) from None
    return shape(obj.resolved_size_m)


def _shape_arrays(parts: list[Part]) -> dict[str, Any]:
    return {
        "shapeTypes": [p.shape for p in parts],
        "radii": [p.dims_m[0] if p.shape != pb.GEOM_BOX else 0.0 for p in parts],
        "halfExtents": [p.dims_m if p.shape == pb.GEOM_BOX else (0.0, 0.0, 0.0) for p in parts],
        "lengths": [p.dims_m[1] if len(p.dims_m) == 2 else 0.0 for p in parts],
    }


@dataclass(frozen=True)
class BuiltObject:
    """A body in the PyBullet world and the offset of its centre of mass from the object frame."""

    body_id: int
    com_offset_m: Vec3


def build_object(client: int, obj: ObjectSpec) -> BuiltObject:
    """Create ``obj`` resting on the table at its footprint pose; returns its body."""
    parts = object_parts(obj)
    com = tuple(float(c) for c in np.mean([p.pos_m for p in parts], axis=0))
    shifted = [tuple(np.subtract(p.pos_m, com)) for p in parts]
    arrays = _shape_arrays(parts)
    orientations = [p.quat_xyzw for p in parts]
    collision = pb.createCollisionShapeArray(
        **arrays,
        collisionFramePositions=shifted,
        collisionFrameOrientations=orientations,
        physicsClientId=client,
    )
    visual = pb.createVisualShapeArray(
        **arrays,
        visualFramePositions=shifted,
        visualFrameOrientations=orientations,
        physicsClientId=client,
    )
    quat = pb.getQuaternionFromEuler((0.0, 0.0, obj.yaw_rad))
    rotation = np.array(pb.getMatrixFromQuaternion(quat)).reshape(3, 3)
    position = np.array([obj.xy_m[0], obj.xy_m[1], 0.0]) + rotation @ np.array(com)
    body = pb.createMultiBody(
        baseMass=obj.resolved_mass_kg,
        baseCollisionShapeIndex=collision,
        baseVisualShapeIndex=visual,
        basePosition=position.tolist(),
        baseOrientation=quat,
        physicsClientId=client,
    )
    pb.changeVisualShape(body, -1, rgbaColor=obj.resolved_rgba, physicsClientId=client)
    pb.changeDynamics(
        body,
        -1,
        lateralFriction=OBJECT_FRICTION,
        spinningFriction=0.001,
        rollingFriction=0.0005,
        physicsClientId=client,
    )
    return BuiltObject(body, com)  # type: ignore[arg-type]


def frame_pose(client: int, built: BuiltObject) -> GroundTruthPose:
    """The true pose of ``built``'s object frame (its footprint centre), from its body's."""
    com, quat = pb.getBasePositionAndOrientation(built.body_id, physicsClientId=client)
    rotation = np.array(pb.getMatrixFromQuaternion(quat)).reshape(3, 3)
    position = np.asarray(com) - rotation @ np.asarray(built.com_offset_m)
    x, y, z, w = quat
    return GroundTruthPose(position, np.array([w, x, y, z]))


def build_table(client: int) -> int:
    """The static table box, its top at z = 0."""
    half = TABLE_HALF_SIZE_M
    collision = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
    visual = pb.createVisualShape(
        pb.GEOM_BOX, halfExtents=half, rgbaColor=TABLE_RGBA, physicsClientId=client
    )
    body = pb.createMultiBody(
        baseMass=0.0,
        baseCollisionShapeIndex=collision,
        baseVisualShapeIndex=visual,
        basePosition=(TABLE_CENTER_XY_M[0], TABLE_CENTER_XY_M[1], -half[2]),
        physicsClientId=client,
    )
    pb.changeDynamics(body, -1, lateralFriction=0.8, physicsClientId=client)
    return int(body)


@dataclass(frozen=True)
class LoadedWorld:
    """A PyBullet client with the table, the Panda (its base at the origin) and the objects."""

    client: int
    table: int
    arm: int
    objects: dict[str, BuiltObject]
    """The scene's objects by name, in the scene's order."""


def load_world(scene: SceneSpec) -> LoadedWorld:
    """Connect a headless (``DIRECT``) client stepping at ``PHYSICS_RATE_HZ`` under gravity and
    build the table, the URDF Panda and ``scene``'s objects in it."""
    c = pb.connect(pb.DIRECT)
    pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
    pb.setTimeStep(1.0 / PHYSICS_RATE_HZ, physicsClientId=c)
    pb.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
    table = build_table(c)
    arm = pb.loadURDF(
        URDF,
        (0.0, 0.0, 0.0),
        useFixedBase=True,
        flags=pb.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=c,
    )
    objects = {o.name: build_object(c, o) for o in scene.objects}
    return LoadedWorld(c, table, arm, objects)
