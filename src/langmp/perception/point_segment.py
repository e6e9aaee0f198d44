"""Masks from points: what a pointing VLM gives (one pixel per object) turned into pixel masks.

``DepthRegionSegmenter`` needs no model. From each pointed pixel it grows the connected region
of surface above the table, bounded by a box the size of the largest object at that depth:

1. a pixel is surface when it has depth and lies more than ``min_height_m`` above the table plane
   (robot z = ``table_height_m``);
2. two 4-neighbors are one surface when their depths differ little and their colors match (see
   ``SurfaceLimits``): a large depth step is an occlusion edge, a change of chromaticity (RGB over
   its sum, which shading leaves alone) is where two touching objects meet; a pixel without depth
   links its neighbors by color alone, so depth dropouts do not break a thin rim;
3. the seed's component, clipped to the box, is the mask. A seed off the surface by a few pixels
   (points land on edges) moves to the nearest surface pixel within ``seed_search_px``; one with
   none gives an empty mask;
4. when several seeds share a component (touching objects alike in depth and color), its pixels
   go to the seed nearest in the table plane.

Known limits: an object resting inside or on another (apple in a bowl) is split by that nearest
rule rather than by its outline; a VLM that points twice at one object splits it in two.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from langmp.arrays import BoolArray, FloatArray
from langmp.camera import RGBDFrame, backproject_pixels
from langmp.errors import InvalidInputError

NORMALIZED_SCALE: Final = 1000.0
"""Points are normalized to 0..1000 of the image height (y) and width (x), as Gemini
Robotics-ER reports them; the conversion is resolution-free, so resizing the image sent to the
model changes nothing."""


def normalized_yx_to_pixels(points_yx: FloatArray, width_px: int, height_px: int) -> FloatArray:
    """(K, 2) points (y, x) in 0..1000 to continuous pixel coordinates (K, 2) as (u, v).

    Pixel (u, v) = (0.5, 0.5) is the center of the top-left pixel, as in ``langmp.camera``.
    """
    yx = np.asarray(points_yx, dtype=np.float64).reshape(-1, 2)
    return np.column_stack(
        (yx[:, 1] / NORMALIZED_SCALE * width_px, yx[:, 0] / NORMALIZED_SCALE * height_px)
    )


def pixels_to_normalized_yx(uv_px: FloatArray, width_px: int, height_px: int) -> FloatArray:
    """The inverse of ``normalized_yx_to_pixels``: (u, v) pixels to (y, x) in 0..1000."""
    uv = np.asarray(uv_px, dtype=np.float64).reshape(-1, 2)
    return np.column_stack(
        (uv[:, 1] / height_px * NORMALIZED_SCALE, uv[:, 0] / width_px * NORMALIZED_SCALE)
    )


def pixel_index(uv_px: FloatArray, width_px: int, height_px: int) -> NDArray[np.int64]:
    """(K, 2) integer (row, col) of the pixels holding continuous coordinates (u, v)."""
    uv = np.asarray(uv_px, dtype=np.float64).reshape(-1, 2)
    cols = np.clip(np.floor(uv[:, 0]), 0, width_px - 1).astype(np.int64)
    rows = np.clip(np.floor(uv[:, 1]), 0, height_px - 1).astype(np.int64)
    return np.column_stack((rows, cols))


DARK_SUM: Final = 24.0


@runtime_checkable
class PointSegmenter(Protocol):
    """Turns pointed pixels into masks: one (H, W) mask per point, empty when none is found."""

    def segment(self, frame: RGBDFrame, points_uv_px: FloatArray) -> list[BoolArray]: ...


def _neighbor_pairs(shape: tuple[int, int]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Flat indices (a, b) of every horizontal and vertical 4-neighbor pair of an (H, W) grid."""
    index = np.arange(shape[0] * shape[1]).reshape(shape)
    a = np.concatenate((index[:, :-1].reshape(-1), index[:-1, :].reshape(-1)))
    b = np.concatenate((index[:, 1:].reshape(-1), index[1:, :].reshape(-1)))
    return a, b


def chromaticity(rgb: NDArray[np.uint8]) -> tuple[FloatArray, BoolArray]:
    """RGB over its sum (H, W, 3), the color without its brightness, so shading leaves it alone;
    and which pixels are too dark (sum below ``DARK_SUM``) for their chromaticity to mean much.
    """
    color = rgb.astype(np.float64)
    total = color.sum(axis=-1, keepdims=True)
    return color / np.maximum(total, 1.0), total[..., 0] < DARK_SUM


def surface_components(
    depth_m: FloatArray,
    solid: BoolArray,
    bridge: BoolArray,
    rgb: NDArray[np.uint8] | None,
    limits: SurfaceLimits,
) -> NDArray[np.int32]:
    """Component id (H, W) of each pixel in the graph of 4-neighbors that may be one surface.

    ``solid`` pixels (depth, above the table) link by ``limits`` (see ``SurfaceLimits``);
    ``bridge`` pixels (no depth) link to ``solid`` or ``bridge`` neighbors by color alone, so a
    rim broken by depth dropouts stays whole. Without ``color_jump`` or RGB, depth alone decides.
    """
    shape = depth_m.shape
    a, b = _neighbor_pairs(shape)
    solid_flat, bridge_flat = solid.reshape(-1), bridge.reshape(-1)
    step = np.abs(depth_m.reshape(-1)[a] - depth_m.reshape(-1)[b])
    both_solid = solid_flat[a] & solid_flat[b]
    linked = both_solid & (step <= limits.depth_jump_m)
    if limits.color_jump is not None and rgb is not None:
        chroma, dark = chromaticity(rgb)
        color, dark_flat = chroma.reshape(-1, 3), dark.reshape(-1)
        either_dark = dark_flat[a] | dark_flat[b]
        same_color = ~either_dark & (
            np.max(np.abs(color[a] - color[b]), axis=1) <= limits.color_jump
        )
        node = solid_flat | bridge_flat
        linked = (
            (linked & (same_color | either_dark))
            | (both_solid & same_color & (step <= limits.same_color_jump_m))
            | (node[a] & node[b] & ~both_solid & same_color)
        )
    n = shape[0] * shape[1]
    graph = coo_matrix(
        (np.ones(int(np.count_nonzero(linked)), dtype=np.int8), (a[linked], b[linked])),
        shape=(n, n),
    )
    _, labels = connected_components(graph, directed=False)
    return labels.reshape(shape).astype(np.int32)


@dataclass(frozen=True)
class SurfaceLimits:
    """When two neighboring pixels are one surface; depths in meters, chromaticity in 0..1.

    They are when their depths differ by at most ``depth_jump_m`` and their colors match; or,
    with matching colors, by at most ``same_color_jump_m`` (a surface turning away from the
    camera near its outline steps far in depth from pixel to pixel). Colors match when no channel
    of their chromaticity differs by more than ``color_jump``; a pixel too dark to have a color
    matches on depth alone. ``color_jump`` None ignores color.
    """

    depth_jump_m: float = 0.015
    same_color_jump_m: float = 0.05
    color_jump: float | None = 0.08

    def __post_init__(self) -> None:
        for name in ("depth_jump_m", "same_color_jump_m"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InvalidInputError(f"{name} must be finite and > 0, got {value}")
        if self.color_jump is not None and not self.color_jump > 0:
            raise InvalidInputError(f"color_jump must be > 0 or None, got {self.color_jump}")


@dataclass(frozen=True)
class DepthRegionSegmenter:
    """Depth region growing from each point, bounded by a box (see the module docstring)."""

    max_object_size_m: float = 0.3
    """Largest object size; each mask lies within this distance of its seed (a box of that
    half-side in meters at the seed's depth), so a seed on an object's edge still covers it."""
    limits: SurfaceLimits = SurfaceLimits()
    min_height_m: float = 0.004
    table_height_m: float | None = 0.0
    """Robot-frame height of the table top; None to separate objects by depth jumps alone."""
    seed_search_px: int = 4

    def __post_init__(self) -> None:
        if not (np.isfinite(self.max_object_size_m) and self.max_object_size_m > 0):
            raise InvalidInputError(
                f"max_object_size_m must be finite and > 0, got {self.max_object_size_m}"
            )
        if not (np.isfinite(self.min_height_m) and self.min_height_m >= 0):
            raise InvalidInputError(
                f"min_height_m must be finite and >= 0, got {self.min_height_m}"
            )
        if self.seed_search_px < 0:
            raise InvalidInputError(f"seed_search_px must be >= 0, got {self.seed_search_px}")

    def segment(self, frame: RGBDFrame, points_uv_px: FloatArray) -> list[BoolArray]:
        height_px, width_px = frame.depth_m.shape
        uv = np.asarray(points_uv_px, dtype=np.float64).reshape(-1, 2)
        if uv.shape[0] == 0:
            return []
        depth = np.asarray(frame.depth_m, dtype=np.float64)
        valid = np.isfinite(depth) & (depth > 0)
        depth = np.where(valid, depth, 0.0)
        rows, cols = np.indices(depth.shape)
        pixels = np.column_stack((cols.reshape(-1) + 0.5, rows.reshape(-1) + 0.5))
        points = backproject_pixels(pixels, depth.reshape(-1), frame.camera)
        xy = points[:, :2].reshape(height_px, width_px, 2)
        solid = valid.copy()
        if self.table_height_m is not None:
            solid &= points[:, 2].reshape(depth.shape) > self.table_height_m + self.min_height_m
        components = surface_components(depth, solid, ~valid, frame.rgb, self.limits)
        seeds = [self._seed(solid, rc) for rc in pixel_index(uv, width_px, height_px)]
        masks: list[BoolArray] = []
        for index, seed in enumerate(seeds):
            mask = np.zeros((height_px, width_px), dtype=bool)
            if seed is None:
                masks.append(mask)
                continue
            r0, r1, c0, c1 = self._box(frame, seed)
            component = int(components[seed])
            window = (components[r0:r1, c0:c1] == component) & solid[r0:r1, c0:c1]
            rivals = [
                other
                for j, other in enumerate(seeds)
                if j != index and other is not None and int(components[other]) == component
            ]
            if rivals:
                win_xy = xy[r0:r1, c0:c1]
                own_d2 = np.sum((win_xy - xy[seed]) ** 2, axis=-1)
                for other in rivals:
                    window &= own_d2 <= np.sum((win_xy - xy[other]) ** 2, axis=-1)
            mask[r0:r1, c0:c1] = window
            masks.append(mask)
        return masks

    def _seed(self, candidate: BoolArray, row_col: NDArray[np.int64]) -> tuple[int, int] | None:
        """The pointed pixel, or the nearest candidate pixel within ``seed_search_px``."""
        row, col = int(row_col[0]), int(row_col[1])
        if candidate[row, col]:
            return row, col
        r = self.seed_search_px
        r0, c0 = max(row - r, 0), max(col - r, 0)
        window = candidate[r0 : row + r + 1, c0 : col + r + 1]
        found = np.argwhere(window)
        if found.size == 0:
            return None
        d2 = (found[:, 0] + r0 - row) ** 2 + (found[:, 1] + c0 - col) ** 2
        best = found[int(np.argmin(d2))]
        return int(best[0] + r0), int(best[1] + c0)

    def _box(self, frame: RGBDFrame, seed: tuple[int, int]) -> tuple[int, int, int, int]:
        """Rows and columns [r0, r1) x [c0, c1) of the bounding box around ``seed``."""
        depth = float(frame.depth_m[seed])
        k = frame.camera.intrinsics
        half_u = int(np.ceil(k.fx_px * self.max_object_size_m / depth))
        half_v = int(np.ceil(k.fy_px * self.max_object_size_m / depth))
        row, col = seed
        return (
            max(row - half_v, 0),
            min(row + half_v + 1, k.height_px),
            max(col - half_u, 0),
            min(col + half_u + 1, k.width_px),
        )
