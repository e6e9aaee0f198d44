"""The typed scene spec: which objects stand where on the table, and seeded randomization.

A ``SceneSpec`` is plain data (frozen dataclasses). ``langmp.sim.world`` compiles it to a MuJoCo
model with MjSpec; ``randomize_poses`` re-samples its poses from a seed with no two footprints
overlapping, every object inside a region that the arm reaches with a top-down grasp and that the
fixed camera sees.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from langmp.arrays import FloatArray
from langmp.errors import InvalidInputError
from langmp.sim.objects import RGBA, Size, get_kind


def _finite(value: object) -> bool:
    return (
        isinstance(value, int | float) and not isinstance(value, bool) and bool(np.isfinite(value))
    )


@dataclass(frozen=True)
class ObjectSpec:
    """One object on the table.

    ``name`` is unique in the scene and names the MuJoCo body ("can", "can 2"); ``kind`` is a key of
    ``langmp.sim.objects.LIBRARY``; ``label`` is what a detector would call it (defaults to the
    kind). ``xy_m`` is the footprint centre in the robot base frame, the object resting on the
    table; ``yaw_rad`` turns it about z. ``size_m``, ``rgba`` and ``mass_kg`` default to the kind's.
    """

    name: str
    kind: str
    xy_m: tuple[float, float] = (0.5, 0.0)
    yaw_rad: float = 0.0
    label: str | None = None
    size_m: Size | None = None
    rgba: RGBA | None = None
    mass_kg: float | None = None

    def __post_init__(self) -> None:
        get_kind(self.kind)  # fail early with the list of kinds
        if not isinstance(self.name, str) or not self.name.strip():
            raise InvalidInputError(
                f"an object's name must be a non-empty string, got {self.name!r}"
            )
        if len(self.xy_m) != 2 or not all(_finite(v) for v in self.xy_m):
            raise InvalidInputError(
                f"xy_m of {self.name!r} must be 2 finite metres, got {self.xy_m}"
            )
        if not _finite(self.yaw_rad):
            raise InvalidInputError(f"yaw_rad of {self.name!r} must be finite, got {self.yaw_rad}")
        if self.size_m is not None and (
            len(self.size_m) != 3 or not all(_finite(v) and v > 0 for v in self.size_m)
        ):
            raise InvalidInputError(
                f"size_m of {self.name!r} must be 3 positive metres, got {self.size_m}"
            )
        if self.mass_kg is not None and not (_finite(self.mass_kg) and self.mass_kg > 0):
            raise InvalidInputError(
                f"mass_kg of {self.name!r} must be a positive number of kilograms, "
                f"got {self.mass_kg}"
            )

    @property
    def resolved_label(self) -> str:
        return self.label or self.kind

    @property
    def resolved_size_m(self) -> Size:
        return self.size_m or get_kind(self.kind).size_m

    @property
    def resolved_rgba(self) -> RGBA:
        return self.rgba or get_kind(self.kind).rgba

    @property
    def resolved_mass_kg(self) -> float:
        return self.mass_kg if self.mass_kg is not None else get_kind(self.kind).mass_kg


@dataclass(frozen=True)
class PlacementRegion:
    """Where random objects may stand: a box in x, y clipped to an annulus around the robot base."""

    x_range_m: tuple[float, float] = (0.33, 0.72)
    y_range_m: tuple[float, float] = (-0.3, 0.3)
    min_reach_m: float = 0.33
    max_reach_m: float = 0.75

    def contains(self, xy: FloatArray, half_extent_m: float = 0.0) -> bool:
        x, y = float(xy[0]), float(xy[1])
        r = float(np.hypot(x, y))
        return bool(
            self.x_range_m[0] + half_extent_m <= x <= self.x_range_m[1] - half_extent_m
            and self.y_range_m[0] + half_extent_m <= y <= self.y_range_m[1] - half_extent_m
            and self.min_reach_m <= r <= self.max_reach_m
        )


@dataclass(frozen=True)
class SceneSpec:
    """Every object on the table, in a stable order (segmentation ids follow this order)."""

    objects: tuple[ObjectSpec, ...]
    name: str = "custom"

    def __post_init__(self) -> None:
        names = [o.name for o in self.objects]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise InvalidInputError(f"object names must be unique; repeated: {duplicates}")

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(o.resolved_label for o in self.objects)


def footprint_corners(
    xy: FloatArray, size: Size, yaw_rad: float, margin_m: float = 0.0
) -> FloatArray:
    """Corners (4, 2) of an object's footprint rectangle grown by ``margin_m`` on each side."""
    hx, hy = size[0] / 2 + margin_m, size[1] / 2 + margin_m
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return local @ np.array([[c, s], [-s, c]]) + np.asarray(xy)


def rectangles_overlap(a: FloatArray, b: FloatArray) -> bool:
    """Separating-axis test for two convex quadrilaterals given by corners (4, 2)."""
    for poly in (a, b):
        for k in range(4):
            edge = poly[(k + 1) % 4] - poly[k]
            axis = np.array([-edge[1], edge[0]])
            pa, pb = a @ axis, b @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def overlapping_pairs(scene: SceneSpec, margin_m: float = 0.0) -> list[tuple[str, str]]:
    """Names of object pairs whose footprints (grown by ``margin_m``) overlap."""
    corners = [
        footprint_corners(np.array(o.xy_m), o.resolved_size_m, o.yaw_rad, margin_m / 2)
        for o in scene.objects
    ]
    pairs = []
    for i in range(len(corners)):
        for j in range(i + 1, len(corners)):
            if rectangles_overlap(corners[i], corners[j]):
                pairs.append((scene.objects[i].name, scene.objects[j].name))
    return pairs


def randomize_poses(
    scene: SceneSpec,
    seed: int,
    region: PlacementRegion | None = None,
    min_gap_m: float = 0.03,
    keep: Sequence[str] = (),
    restarts: int = 100,
    tries_per_object: int = 300,
) -> SceneSpec:
    """Re-sample every object's position and yaw from ``seed``, keeping those named in ``keep``.

    Objects are placed largest first by rejection sampling (restarting when one jams); each
    footprint stays ``min_gap_m`` away from every other and inside ``region``.
    """
    region = region or PlacementRegion()
    rng = np.random.default_rng(seed)
    fixed = {o.name: o for o in scene.objects if o.name in keep}
    order = sorted(
        (o for o in scene.objects if o.name not in keep),
        key=lambda o: -o.resolved_size_m[0] * o.resolved_size_m[1],
    )
    for _ in range(restarts):
        placed = _place(order, dict(fixed), rng, region, min_gap_m, tries_per_object)
        if placed is not None:
            return replace(scene, objects=tuple(placed[o.name] for o in scene.objects))
    raise InvalidInputError(
        f"could not place {[o.name for o in order]} without overlap in {restarts} restarts; "
        "use fewer or smaller objects, a smaller min_gap_m or a larger region"
    )


def _place(
    order: list[ObjectSpec],
    placed: dict[str, ObjectSpec],
    rng: np.random.Generator,
    region: PlacementRegion,
    min_gap_m: float,
    tries: int,
) -> dict[str, ObjectSpec] | None:
    corners = [
        footprint_corners(np.array(o.xy_m), o.resolved_size_m, o.yaw_rad, min_gap_m / 2)
        for o in placed.values()
    ]
    for obj in order:
        size = obj.resolved_size_m
        for _ in range(tries):
            xy = np.array([rng.uniform(*region.x_range_m), rng.uniform(*region.y_range_m)])
            yaw = float(rng.uniform(-np.pi, np.pi))
            if not all(region.contains(c) for c in footprint_corners(xy, size, yaw)):
                continue
            mine = footprint_corners(xy, size, yaw, min_gap_m / 2)
            if any(rectangles_overlap(mine, other) for other in corners):
                continue
            placed[obj.name] = replace(obj, xy_m=(float(xy[0]), float(xy[1])), yaw_rad=yaw)
            corners.append(mine)
            break
        else:
            return None
    return placed


def placement_problems(
    scene: SceneSpec, region: PlacementRegion | None = None, min_gap_m: float = 0.0
) -> list[str]:
    """Why the scene's poses cannot be used as written: objects off the region the arm reaches
    and the camera sees, or footprints that overlap. Empty when they can."""
    region = region or PlacementRegion()
    problems = [
        f"{o.name!r} at xy {tuple(round(v, 3) for v in o.xy_m)} m is outside the reachable "
        f"table region (x {region.x_range_m} m, y {region.y_range_m} m, "
        f"{region.min_reach_m}-{region.max_reach_m} m from the base)"
        for o in scene.objects
        if not region.contains(np.asarray(o.xy_m))
    ]
    problems += [
        f"{a!r} and {b!r} overlap" for a, b in overlapping_pairs(scene, margin_m=min_gap_m)
    ]
    return problems
