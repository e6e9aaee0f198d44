"""LMP-Adapt's reactive lift as pure geometry: the planar gap against points sampled on the
footprints, the lift each pose needs, and a lift that starts smoothly at the current tick,
clears the obstacle, comes back down before the goal and stays within its acceleration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from langmp.agent.adapt.reactive import (
    LIFT_ACCEL_M_S2,
    MARGIN_M,
    NEEDS_NO_LIFT_M,
    Carried,
    Footprint,
    ReactiveLift,
    lift_needed_m,
    lifted,
    plan_lift,
    planar_gap_m,
    unplanned_objects,
)
from langmp.perception.scene import SceneObject, SceneState
from langmp.robot import EndEffectorState, ToolGeometry
from langmp.trajectory import CartesianTrajectory


def _object(name: str, xy: tuple[float, float], size: tuple[float, float, float]) -> SceneObject:
    return SceneObject(
        name,
        name,
        position_m=np.array([xy[0], xy[1], size[2] / 2]),
        top_height_m=size[2],
        extent_m=np.array(size),
        yaw_rad=None,
        n_pixels=500,
    )


def _scene(*objects: SceneObject, held: str | None = None) -> SceneState:
    closure = 1.0 if held else 0.0
    hand = EndEffectorState(np.array([0.4, -0.2, 0.15, 0.0, closure]), np.zeros(5), 0.04, closure)
    return SceneState(objects, hand, held_object=held)


def _straight(z_m: float, n: int = 400, duration_s: float = 4.0) -> CartesianTrajectory:
    """From (0.45, -0.25) to (0.45, 0.25) at height ``z_m``, minimum jerk in y."""
    t = np.linspace(0.0, duration_s, n)
    s = t / duration_s
    blend = 10 * s**3 - 15 * s**4 + 6 * s**5
    blend_d = (30 * s**2 - 60 * s**3 + 30 * s**4) / duration_s
    blend_dd = (60 * s - 180 * s**2 + 120 * s**3) / duration_s**2
    positions = np.zeros((n, 5))
    positions[:, 0], positions[:, 1], positions[:, 2] = 0.45, -0.25 + 0.5 * blend, z_m
    velocities, accelerations = np.zeros((n, 5)), np.zeros((n, 5))
    velocities[:, 1], accelerations[:, 1] = 0.5 * blend_d, 0.5 * blend_dd
    return CartesianTrajectory(t, positions, velocities, accelerations)


BOTTLE = _object("bottle", (0.45, 0.0), (0.065, 0.065, 0.2))
TOOL = ToolGeometry()


def test_the_planar_gap_is_the_distance_between_footprint_and_disk() -> None:
    rng = np.random.default_rng(5)
    carried = Carried(
        (
            Footprint(np.zeros(2), np.array([0.025, 0.1])),
            Footprint(np.array([0.01, 0.02]), np.array([0.08, 0.02]), 0.7),
        ),
        0.02,
    )
    poses = np.zeros((60, 5))
    poses[:, :2] = BOTTLE.position_m[:2] + rng.uniform(-0.25, 0.25, (60, 2))
    poses[:, 3] = rng.uniform(-math.pi, math.pi, 60)
    gaps = planar_gap_m(poses, carried, BOTTLE)
    u = np.linspace(-1.0, 1.0, 81)
    grid = np.stack(np.meshgrid(u, u), axis=-1).reshape(-1, 2)
    for pose, gap in zip(poses, gaps, strict=True):
        points = []
        for rect in carried.footprints:
            c, s = math.cos(pose[3]), math.sin(pose[3])
            ox, oy = rect.offset_m
            middle = pose[:2] + np.array([c * ox - s * oy, s * ox + c * oy])
            h = pose[3] + rect.yaw_offset_rad
            axes = np.array([[math.cos(h), math.sin(h)], [-math.sin(h), math.cos(h)]])
            points.append(middle + (grid * rect.half_size_m) @ axes)
        distance = np.linalg.norm(np.vstack(points) - BOTTLE.position_m[:2], axis=1).min()
        expected = distance - np.hypot(0.065, 0.065) / 2
        if expected > 0:  # outside: the sampled footprint is within a grid step of the true gap
            assert gap == pytest.approx(expected, abs=0.004)
        else:
            assert gap < 0.004


def test_a_carry_through_an_obstacle_needs_the_lift_that_clears_its_top() -> None:
    carried = Carried.of(_scene(BOTTLE), TOOL)
    rest = _straight(0.12)
    need = lift_needed_m(rest.positions, carried, (BOTTLE,))
    over = planar_gap_m(rest.positions, carried, BOTTLE) < MARGIN_M
    expected = BOTTLE.top_height_m + MARGIN_M + TOOL.finger_below_tcp_m - 0.12
    np.testing.assert_allclose(need[over], expected)
    assert np.all(need[~over] == 0.0) and over.any() and not over[0] and not over[-1]
    high = _straight(0.4)
    assert lift_needed_m(high.positions, carried, (BOTTLE,)).max() == 0.0


def test_the_lift_starts_smoothly_clears_the_obstacle_and_lands_before_the_goal() -> None:
    carried = Carried.of(_scene(BOTTLE), TOOL)
    rest = _straight(0.12)
    need = lift_needed_m(rest.positions, carried, (BOTTLE,))
    lift = plan_lift(rest, need)
    assert lift is not None
    out = lifted(rest, lift)
    dz, dv, da = lift.at(rest.times_s)
    assert dz[0] == dv[0] == da[0] == 0.0  # the reference is continuous at this tick
    assert np.all(out.positions[:, 2] - rest.positions[:, 2] >= need - 1e-12)
    assert lift_needed_m(out.positions, carried, (BOTTLE,)).max() <= 1e-9
    assert abs(dz[-1]) < 1e-12 and out.positions[-1, 2] == rest.positions[-1, 2]
    assert np.abs(da).max() <= LIFT_ACCEL_M_S2 * (1 + 1e-9)
    np.testing.assert_allclose(np.gradient(dz, rest.times_s), dv, atol=2e-3)


def test_no_lift_for_a_path_that_clears_it_or_an_obstacle_at_the_goal() -> None:
    carried = Carried.of(_scene(BOTTLE), TOOL)
    high = _straight(0.4)
    assert plan_lift(high, lift_needed_m(high.positions, carried, (BOTTLE,))) is None
    at_goal = _object("bottle", (0.45, 0.25), (0.065, 0.065, 0.2))
    rest = _straight(0.12)
    assert plan_lift(rest, lift_needed_m(rest.positions, carried, (at_goal,))) is None


def test_a_held_object_widens_and_deepens_what_must_clear() -> None:
    banana = _object("banana", (0.4, -0.2), (0.17, 0.04, 0.035))
    empty = Carried.of(_scene(banana, BOTTLE), TOOL)
    holding = Carried.of(_scene(banana, BOTTLE, held="banana"), TOOL)
    assert holding.below_tool_m > empty.below_tool_m == TOOL.finger_below_tcp_m
    rest = _straight(0.12)
    assert (
        lift_needed_m(rest.positions, holding, (BOTTLE,)).max()
        > lift_needed_m(rest.positions, empty, (BOTTLE,)).max()
    )


def test_only_objects_the_plan_did_not_know_are_obstacles_to_react_to() -> None:
    plate = _object("plate", (0.45, 0.25), (0.2, 0.2, 0.015))
    cup = _object("cup", (0.3, 0.1), (0.08, 0.08, 0.1))
    planned = _scene(plate, cup)
    moved_cup = _object("cup", (0.3, 0.1 + 0.06), (0.08, 0.08, 0.1))
    nudged_plate = _object("plate", (0.45, 0.26), (0.2, 0.2, 0.015))
    seen = _scene(nudged_plate, moved_cup, BOTTLE)
    assert {o.name for o in unplanned_objects(planned, seen, ())} == {"cup", "bottle"}
    assert {o.name for o in unplanned_objects(planned, seen, ("bottle",))} == {"cup"}


def test_the_lift_is_handed_back_once_the_new_plan_clears_the_obstacle() -> None:
    carried = Carried.of(_scene(BOTTLE), TOOL)
    reactive = ReactiveLift(carried)
    low = _straight(0.12)
    assert reactive.threats((BOTTLE,), low.positions) == (BOTTLE,)
    reactive.add((BOTTLE,), now_s=1.0)
    assert reactive.threats((BOTTLE,), low.positions) == ()  # already lifted over
    out, lift = reactive.apply(low)
    assert lift is not None and reactive.need_m(out).max() <= NEEDS_NO_LIFT_M
    assert reactive.hand_back(0.5, _straight(0.4)) == ()  # asked before it was seen
    assert reactive.hand_back(1.5, low) == ()  # the new plan still goes through it
    assert reactive.hand_back(1.5, _straight(0.4)) == ("bottle",)
    assert reactive.apply(low) == (low, None)
