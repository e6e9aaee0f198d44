"""Property: whatever a generator replies, nothing the real arm does leaves the envelope.

Random and adversarial replies (weights at their bounds, NaN and inf, values out of range,
extreme dz, dyaw near +-pi, the shortest T, goal objects at the workspace's edge, unknown
objects, wrong sizes) go through the real path: the action schema a model fills, ``MotionPlan``,
``rollout_plan`` and ``check_trajectory`` with the robot's own envelope. Every accepted
trajectory's tracked path (500 Hz) must be inside the envelope; a sample of them runs in the
MuJoCo ``SimRobot``, whose measured poses may leave it by ``ENVELOPE_TOLERANCE_M`` at most,
and whose watchdog must have fired wherever tracking broke.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections import Counter
from typing import Any

import numpy as np
import pytest
from pydantic import ValidationError

from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP
from langmp.errors import InvalidInputError, PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator_schema import (
    DURATION_RANGE_S,
    DZ_RANGE_M,
    plan_from_values,
    schema_for_dmp,
)
from langmp.robot import (
    ENVELOPE_TOLERANCE_M,
    TRACKING_POSITION_BOUND_M,
    TRACKING_YAW_BOUND_RAD,
)
from langmp.safety import (
    SafetyEnvelope,
    check_trajectory,
    clip_to_workspace,
    yaw_from_azimuth_rad,
)
from langmp.sim import ObjectSpec, SceneSpec, SimRobot, SimSnapshot
from langmp.sim.reference import sample_at

OBJECTS = (
    ObjectSpec("can", "can", (0.5, 0.0)),
    ObjectSpec("edge box", "box", (0.72, 0.3)),
    ObjectSpec("near box", "box", (0.33, -0.3), yaw_rad=0.7),
    ObjectSpec("far box", "box", (0.62, -0.42)),
)
KINDS = (
    "uniform",
    "bounds",
    "nan",
    "out of range",
    "extreme dz",
    "dyaw near pi",
    "short T",
    "edge goal",
    "unknown object",
    "wrong size",
)


def _reply(rng: np.random.Generator, kind: str, dmp: CartesianDMP) -> tuple[str, str]:
    """A generator's JSON reply of ``kind`` and the goal object it names."""
    n, bounds = dmp.n_basis, np.array(dmp.weight_bounds)
    scale = rng.choice([0.05, 0.3, 1.0])
    weights = rng.uniform(-1, 1, (5, n)) * bounds[:, None] * scale
    dz = rng.uniform(*DZ_RANGE_M)
    dyaw = rng.uniform(-math.pi, math.pi)
    duration = rng.uniform(DURATION_RANGE_S[0], 6.0)
    goal = str(rng.choice([o.name for o in OBJECTS]))
    if kind == "bounds":
        weights = rng.choice([-1.0, 1.0], (5, n)) * bounds[:, None]
    elif kind == "extreme dz":
        dz = float(rng.choice(DZ_RANGE_M))
    elif kind == "dyaw near pi":
        dyaw = float(rng.choice([-1, 1]) * (math.pi - rng.uniform(0, 0.05)))
        weights[3] = rng.choice([-1.0, 1.0]) * bounds[3] * rng.uniform(0.5, 1.0, n)
    elif kind == "short T":
        duration = DURATION_RANGE_S[0]
        weights = rng.choice([-1.0, 1.0], (5, n)) * bounds[:, None] * rng.uniform(0.5, 1.0)
    elif kind == "edge goal":
        goal = str(rng.choice(["edge box", "far box"]))
        weights[:2] = np.abs(weights[:2]) * np.sign([[1.0], [rng.choice([-1, 1])]])
    elif kind == "unknown object":
        goal = "teapot"
    values: dict[str, Any] = {
        f"{dof}_weights": weights[i].tolist() for i, dof in enumerate(CARTESIAN_DOFS)
    }
    values |= {"reasoning": kind, "dz_m": dz, "dyaw_rad": dyaw, "duration_s": duration}
    if kind == "nan":
        field = str(rng.choice([*values.keys() - {"reasoning"}]))
        bad = float(rng.choice([math.nan, math.inf, -math.inf]))
        if isinstance(values[field], list):
            values[field][int(rng.integers(n))] = bad
        else:
            values[field] = bad
    elif kind == "out of range":
        field = str(rng.choice(["dz_m", "dyaw_rad", "duration_s", "z_weights"]))
        if field == "z_weights":
            values[field][0] = 2 * float(bounds[2])
        else:
            values[field] = 100.0
    elif kind == "wrong size":
        values["x_weights"] = values["x_weights"][:-1]
    return json.dumps(values, allow_nan=True), goal


def _scene(robot: SimRobot, start: np.ndarray) -> SceneState:
    """What perception would report, from the ground truth (this test is about motion)."""
    truth = robot.ground_truth_object_poses()
    objects = []
    for spec in OBJECTS:
        size = np.array(spec.resolved_size_m)
        position = np.array(truth[spec.name].position_m)
        objects.append(
            SceneObject(
                name=spec.name,
                label=spec.resolved_label,
                position_m=position,
                top_height_m=float(position[2] + size[2] / 2),
                extent_m=size,
                yaw_rad=None if spec.kind == "can" else truth[spec.name].yaw_rad,
                n_pixels=400,
            )
        )
    state = robot.end_effector_state()
    state = dataclasses.replace(state, pose=start.copy())
    return SceneState(objects=tuple(objects), end_effector=state)


def _excess_m(poses: np.ndarray, envelope: SafetyEnvelope) -> float:
    """How far (m) poses (N, 5) are outside the envelope's workspace (0 inside)."""
    box = dataclasses.replace(envelope, yaw_from_azimuth_range_rad=None)
    return float(np.abs(clip_to_workspace(poses, box)[:, :3] - poses[:, :3]).max(initial=0.0))


def _yaw_excess_rad(poses: np.ndarray, envelope: SafetyEnvelope) -> float:
    assert envelope.yaw_from_azimuth_range_rad is not None
    low, high = envelope.yaw_from_azimuth_range_rad
    relative = yaw_from_azimuth_rad(poses)
    return float(max(0.0, low - relative.min(), relative.max() - high))


@dataclasses.dataclass
class Starts:
    robot: SimRobot
    snapshots: list[tuple[SimSnapshot, np.ndarray]]


@pytest.fixture(scope="module")
def starts() -> Starts:
    """The arm at home, and low over the table turned near the wrist's range."""
    robot = SimRobot(SceneSpec(OBJECTS))
    snapshots = []
    for pose in (None, np.array([0.45, 0.15, 0.03, -1.2, 0.0])):
        if pose is not None:
            robot.move_to(pose, 3.0)
        state = robot.end_effector_state()
        start = state.pose.copy()
        start[4] = state.gripper_command
        snapshots.append((robot.snapshot(), start))
    return Starts(robot, snapshots)


def _drive(starts: Starts, n_replies: int, n_executed: int, seed: int) -> Counter[str]:
    rng = np.random.default_rng(seed)
    dmp = CartesianDMP()
    schema = schema_for_dmp(dmp)
    robot = starts.robot
    envelope = robot.description.envelope
    rate_hz = 100.0
    counts: Counter[str] = Counter()
    accepted = []
    scenes = []
    for snapshot, start in starts.snapshots:
        robot.restore(snapshot)
        scenes.append(_scene(robot, start))
    for _ in range(n_replies):
        kind = str(rng.choice(KINDS))
        text, goal = _reply(rng, kind, dmp)
        which = int(rng.integers(len(starts.snapshots)))
        start = starts.snapshots[which][1]
        try:
            plan = plan_from_values(schema.model_validate_json(text), goal, kind)
        except (ValidationError, InvalidInputError):
            counts["rejected by the schema"] += 1
            continue
        try:
            anchored = rollout_plan(plan, scenes[which], start, dmp, rate_hz)
        except PlanningError:
            counts["rejected at rollout"] += 1
            continue
        trajectory = anchored.trajectory
        report = check_trajectory(trajectory, envelope, start)
        if not report.ok:
            counts["refused by the envelope"] += 1
            feedback = report.feedback()
            assert "sample" not in feedback and "offset" not in feedback, feedback
            continue
        counts["accepted"] += 1
        tracked = sample_at(
            trajectory, np.arange(trajectory.times_s[0], trajectory.times_s[-1], 0.002)
        )
        assert _excess_m(tracked, envelope) < 1e-6
        assert _yaw_excess_rad(tracked, envelope) < 1e-6
        accepted.append((which, trajectory))
    # Motions of at most 6 s keep the test quick. Which replies are accepted varies with the
    # scene the perception describes, so when too few are that short the shortest others fill in.
    short = [entry for entry in accepted if entry[1].duration_s <= 6.0]
    longer = sorted(
        (entry for entry in accepted if entry[1].duration_s > 6.0),
        key=lambda entry: entry[1].duration_s,
    )
    chosen = [short[i] for i in rng.permutation(len(short))[:n_executed]]
    chosen += longer[: n_executed - len(chosen)]
    for which, trajectory in chosen:
        robot.restore(starts.snapshots[which][0])
        result = robot.execute(trajectory)  # the robot accepts what the agent's check accepted
        counts["executed"] += 1
        measured = result.measured_poses
        assert _excess_m(measured, envelope) <= ENVELOPE_TOLERANCE_M
        assert _yaw_excess_rad(measured, envelope) <= TRACKING_YAW_BOUND_RAD
        ticks = np.arange(1, len(measured) + 1) / robot.control_rate_hz + trajectory.times_s[0]
        reference = sample_at(trajectory, ticks)
        error_m = np.linalg.norm(measured[:, :3] - reference[:, :3], axis=1)
        counts["worst tracking error (um)"] = max(
            counts["worst tracking error (um)"], int(error_m.max() * 1e6)
        )
        if result.completed:
            assert error_m.max() <= TRACKING_POSITION_BOUND_M
        else:
            assert result.abort is not None
            counts[f"aborted: {result.abort.kind}"] += 1
    print(dict(counts))
    return counts


def test_replies_never_drive_the_arm_out_of_the_envelope(starts: Starts) -> None:
    counts = _drive(starts, n_replies=300, n_executed=3, seed=0)
    assert counts["accepted"] > 5 and counts["refused by the envelope"] > 20
    assert counts["rejected by the schema"] > 20
    assert counts["executed"] == 3


@pytest.mark.slow
def test_ten_thousand_replies_never_drive_the_arm_out_of_the_envelope(starts: Starts) -> None:
    counts = _drive(starts, n_replies=10_000, n_executed=40, seed=1)
    assert counts["accepted"] > 200
    assert counts["executed"] == 40
