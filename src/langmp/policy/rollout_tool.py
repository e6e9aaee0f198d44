"""The generator's ``rollout`` tool (beyond the paper): try a DMP before answering with it.

The model passes the same ``DMPAction`` object it would answer with. The tool anchors the goal
and samples the DMP exactly as the agent will (``langmp.policy.anchored.rollout_plan``), checks it
against the robot's safety envelope (``safety.check_trajectory``), and answers in text: the end
effector's path at a few times, its closest approach to each perceived object, and the verdict.
Nothing moves. ``--generator-tools rollout`` offers it to a model generator.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from enum import StrEnum

import numpy as np
from pydantic import ValidationError

from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, YAW
from langmp.dmp import CartesianDMP
from langmp.errors import InvalidInputError
from langmp.models import Tool, ToolSpec
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.anchored import rollout_plan
from langmp.policy.generator import GenerationRequest
from langmp.policy.generator_schema import plan_from_values, schema_for_dmp
from langmp.safety import SafetyEnvelope, check_trajectory

PATH_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)
"""Where the path is reported, as fractions of T; the end of the settling tail comes last."""
ROLLOUT_RATE_HZ = 100.0
"""The agent's rollout rate (``AgentConfig.rollout_rate_hz``), so the verdict is the agent's."""


class GeneratorTool(StrEnum):
    """Tools a model generator may be offered (``--generator-tools``)."""

    ROLLOUT = "rollout"


ToolFactory = Callable[[GenerationRequest], tuple[Tool, ...]]
"""The tools for one generation request (they see its scene and start pose)."""


def parse_generator_tools(text: str) -> tuple[GeneratorTool, ...]:
    """``--generator-tools``: names joined by commas ("" or "none": no tools)."""
    names = [n.strip().lower() for n in text.split(",") if n.strip()]
    if names in ([], ["none"]):
        return ()
    known = ", ".join(t.value for t in GeneratorTool)
    tools = []
    for name in names:
        try:
            tools.append(GeneratorTool(name))
        except ValueError:
            raise InvalidInputError(
                f"--generator-tools: unknown tool {name!r}; tools: {known} (or none)"
            ) from None
    return tuple(dict.fromkeys(tools))


def generator_tools(
    tools: tuple[GeneratorTool, ...],
    dmp: CartesianDMP,
    envelope: SafetyEnvelope,
    rate_hz: float = ROLLOUT_RATE_HZ,
) -> ToolFactory | None:
    """The factory ``VLMGenerator`` asks for each request's tools; None without tools."""
    if not tools:
        return None

    def make(request: GenerationRequest) -> tuple[Tool, ...]:
        return (rollout_tool(request, dmp, envelope, rate_hz),)

    return make


def rollout_tool(
    request: GenerationRequest,
    dmp: CartesianDMP,
    envelope: SafetyEnvelope,
    rate_hz: float = ROLLOUT_RATE_HZ,
) -> Tool:
    """``rollout`` for one subtask: its goal object, the scene and the pose it starts from."""
    # The agent's own anchoring and sampling: one import, so the tool cannot drift from it.

    schema = schema_for_dmp(dmp)
    goal_object = request.subtask.goal_object
    if goal_object is None:
        raise InvalidInputError(f"subtask {request.subtask.text!r} has no goal object to roll out")
    scene = request.scene
    start = scene.end_effector.pose

    def run(arguments: dict[str, object]) -> str:
        try:
            values = schema.model_validate(arguments)
        except ValidationError as error:
            problems = "; ".join(
                f"{'.'.join(str(p) for p in e['loc']) or '<root>'}: {e['msg']}"
                for e in error.errors()[:10]
            )
            raise InvalidInputError(f"the parameters do not fit DMPAction: {problems}") from None
        plan = plan_from_values(values, goal_object, request.subtask.text)
        anchored = rollout_plan(plan, scene, start, dmp, rate_hz)
        report = check_trajectory(anchored.trajectory, envelope, start)
        positions = anchored.trajectory.positions
        return describe_rollout(
            anchored.trajectory.times_s,
            positions,
            plan.duration_s,
            anchored.parameters.goal,
            closest_approaches(positions[:, :3], anchored.trajectory.times_s, scene),
            report.summary() if report.ok else report.summary() + "\n" + report.feedback(),
        )

    return Tool(
        ToolSpec(
            name=GeneratorTool.ROLLOUT.value,
            description=(
                "Roll out a DMP without moving the robot. Pass the same DMPAction object you "
                "would answer with (reasoning, the weights, dz_m, dyaw_rad, duration_s); the goal "
                f"is anchored at {goal_object}. Returns the end effector's path at "
                "t = 0, 0.25 T, 0.5 T, 0.75 T, T and the end of the settling tail, its closest "
                "approach to each object's box, and the safety envelope's verdict."
            ),
            parameters=json.loads(json.dumps(schema.model_json_schema())),
        ),
        run,
    )


def closest_approaches(
    points_m: FloatArray, times_s: FloatArray, scene: SceneState
) -> list[tuple[str, float, float]]:
    """(object name, distance m, time s) of the path's closest approach to each object's box;
    the held object is left out (the hand carries it)."""
    found = []
    for obj in scene.objects:
        if obj.name == scene.held_object:
            continue
        distances = box_distance_m(points_m, obj)
        k = int(np.argmin(distances))
        found.append((obj.name, float(distances[k]), float(times_s[k])))
    return found


def box_distance_m(points_m: FloatArray, obj: SceneObject) -> FloatArray:
    """Distance (N,) from points (N, 3) to an object's perceived box (a cylinder when round);
    0 inside."""
    offset = np.asarray(points_m, dtype=np.float64) - obj.position_m
    length, width, height = (float(v) for v in obj.extent_m)
    above = np.maximum(np.abs(offset[:, 2]) - height / 2, 0.0)
    if obj.yaw_rad is None:
        across = np.maximum(np.hypot(offset[:, 0], offset[:, 1]) - length / 2, 0.0)
        return np.asarray(np.hypot(across, above))
    c, s = np.cos(obj.yaw_rad), np.sin(obj.yaw_rad)
    along = np.maximum(np.abs(c * offset[:, 0] + s * offset[:, 1]) - length / 2, 0.0)
    side = np.maximum(np.abs(-s * offset[:, 0] + c * offset[:, 1]) - width / 2, 0.0)
    return np.asarray(np.sqrt(along**2 + side**2 + above**2))


def describe_rollout(
    times_s: FloatArray,
    positions: FloatArray,
    duration_s: float,
    goal: FloatArray,
    approaches: list[tuple[str, float, float]],
    verdict: str,
) -> str:
    """The tool's answer: goal, path samples, closest approaches, envelope verdict."""
    lines = [
        f"Rollout (not executed). Goal: x {goal[0]:.3f}, y {goal[1]:.3f}, z {goal[2]:.3f} m, "
        f"yaw {goal[YAW]:.3f} rad.",
        "End effector path (t s: x, y, z m; yaw rad; closure):",
    ]
    wanted = [f * duration_s for f in PATH_FRACTIONS] + [float(times_s[-1])]
    for t in wanted:
        k = int(np.argmin(np.abs(times_s - t)))
        p = positions[k]
        lines.append(
            f"  t {times_s[k]:.2f} ({times_s[k] / duration_s:.2f} T): {p[0]:.3f}, {p[1]:.3f}, "
            f"{p[2]:.3f}; {p[YAW]:.3f}; {p[GRIPPER]:.2f}"
        )
    lines.append("Closest approach of the end effector point to each object's box:")
    lines += [
        f"  {name}: {distance:.3f} m at t {time:.2f} s" for name, distance, time in approaches
    ]
    lines.append(f"Safety envelope: {verdict}")
    return "\n".join(lines)
