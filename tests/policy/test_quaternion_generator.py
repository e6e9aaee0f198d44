"""The quaternion option at the model boundary: the generator's schema and prompts ask for
rx, ry, rz weights and a goal rotation (tested against a scripted wire-protocol server), and
bad orientations go back to the model or are refused with clear errors."""

from __future__ import annotations

import json
from collections.abc import Iterator

import numpy as np
import pytest
from pydantic import ValidationError
from scenes import banana_scene
from vlm_servers import Step, VLMServer, texts_sent

from langmp.dmp import CartesianDMP, Orientation
from langmp.dmp.facts import orientation_facts
from langmp.errors import InvalidInputError
from langmp.models import RetryPolicy, load_model
from langmp.policy.generator import GenerationRequest, MotionPlan, OrientationPlan
from langmp.policy.generator_schema import schema_for_dmp
from langmp.policy.grounding import render_grounding
from langmp.policy.subtask import parse_subtask
from langmp.policy.vlm_generator import VLMGenerator

FAST = RetryPolicy(max_attempts=2, request_timeout_s=3.0, total_timeout_s=8.0)
DMP = CartesianDMP()
N = DMP.n_basis


@pytest.fixture
def server() -> Iterator[VLMServer]:
    with VLMServer() as running:
        yield running


def _action(goal_rotation: list[float]) -> Step:
    data: dict[str, object] = {"reasoning": "tilt the hand toward the banana"}
    for name in ("x", "y", "z", "rx", "ry", "gripper"):
        data[f"{name}_weights"] = [0.0] * N
    data["rz_weights"] = [0.0, 0.2, *([0.0] * (N - 2))]
    data.update(dz_m=0.02, goal_rotation_rad=goal_rotation, duration_s=3.0)
    return Step(json.dumps(data))


def test_the_model_fills_the_quaternion_schema_and_a_too_long_rotation_goes_back(
    server: VLMServer,
) -> None:
    server.script(_action([3.0, 3.0, 0.0]), _action([0.2, 0.0, 0.4]))
    grounding = render_grounding(DMP, orientation=Orientation.QUATERNION)
    request = GenerationRequest(
        parse_subtask("GRASP(banana)"), "pick up the banana", banana_scene(), "", grounding
    )
    with load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST) as model:
        plan = VLMGenerator(model, DMP, orientation=Orientation.QUATERNION).generate(request)
    assert plan.orientation is not None
    np.testing.assert_allclose(plan.orientation.goal_rotation_rad, [0.2, 0.0, 0.4])
    assert plan.orientation.weights_rad[2, 1] == pytest.approx(0.2)
    assert np.all(plan.weights[3] == 0.0) and plan.dyaw_rad == 0.0
    first, second = server.received
    schema_sent = json.dumps(first.body["response_format"])
    assert "goal_rotation_rad" in schema_sent and "rx_weights" in schema_sent
    assert "yaw_weights" not in schema_sent and "dyaw_rad" not in schema_sent
    system = "\n".join(texts_sent(first))
    assert "x, y, z, rx, ry, rz and the gripper" in system
    assert "quaternion orientation (it replaces yaw)" in system
    assert "gripper pointing down at that pose's yaw, rotated by goal_rotation_rad" in system
    correction = "\n".join(texts_sent(second))
    assert "turns 4.243 rad" in correction and "at most pi" in correction


def test_the_quaternion_schema_refuses_bad_numbers_and_the_euler_schema_is_unchanged() -> None:
    schema = schema_for_dmp(DMP, orientation=Orientation.QUATERNION)
    fields = set(schema.model_fields)
    assert {"rx_weights", "ry_weights", "rz_weights", "goal_rotation_rad"} <= fields
    assert "yaw_weights" not in fields and "dyaw_rad" not in fields
    euler = set(schema_for_dmp(DMP).model_fields)
    assert "yaw_weights" in euler and "dyaw_rad" in euler and "goal_rotation_rad" not in euler
    base = {f: [0.0] * N for f in fields if f.endswith("_weights")}
    base.update(reasoning="", dz_m=0.0, duration_s=2.0)
    for bad in ([0.0, 0.0], [float("nan"), 0.0, 0.0], [0.0, 0.0, 4.0]):
        with pytest.raises(ValidationError, match="goal_rotation_rad"):
            schema.model_validate({**base, "goal_rotation_rad": bad})
    with pytest.raises(InvalidInputError, match="contain NaN or inf"):
        OrientationPlan(np.full((3, N), np.inf), np.zeros(3))
    with pytest.raises(InvalidInputError, match="yaw weights and dyaw_rad must be zero"):
        MotionPlan(
            np.zeros((5, N)), 0.0, 0.3, 2.0, "banana",
            orientation=OrientationPlan(np.zeros((3, N)), np.zeros(3)),
        )  # fmt: skip


def test_the_orientation_grounding_quotes_the_measured_facts_and_the_envelope() -> None:
    euler = render_grounding(DMP)
    quaternion = render_grounding(DMP, orientation=Orientation.QUATERNION)
    assert quaternion.startswith(euler) and "replaces yaw" not in euler
    section = quaternion[len(euler) :]
    facts = orientation_facts(DMP.config, DMP.weight_bounds[3])
    for index, gain in enumerate(facts.peak_angle_per_rad):
        assert f"| {index} | {gain:.3f} |" in section
    assert f"within {facts.worst_case_final_rad:.4f} rad" in section
    assert "tilt at most 0.5 rad" in section
