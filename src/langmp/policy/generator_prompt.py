"""The generator's prompts, rendered from the template files in ``prompts/``.

The system prompt (``generator``, or ``generator_quaternion`` for the quaternion action space,
plus ``generator_goals`` for the extended goal form) and the user prompt of one subtask
(``generator_user``) or of a whole task (``generator_sequence``, the decomposer-free ablation).
From v2 on the user prompt shows the exhausted subtasks apart from the completed ones, with the
feedback on their last attempt, and labels each piece of feedback by its subtask and attempt; v1
renders as it always did, so that older recordings replay.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Final

from langmp.dmp import Orientation
from langmp.perception.scene import SceneState
from langmp.policy.decomposer import exhausted_lines, labeled_feedback
from langmp.policy.generator import GenerationRequest, SequenceRequest
from langmp.policy.generator_schema import DXY_RANGE_M
from langmp.policy.goal import (
    TARGET_ANCHOR,
    GoalForm,
    TablePoint,
    goal_anchor_of,
    table_anchor,
    table_place,
    table_place_names,
)
from langmp.policy.names import describe_names
from langmp.policy.subtask import Subtask
from langmp.policy.templates import GENERATOR_PROMPT_VERSION, load_prompt
from langmp.robot import RobotDescription


def render_system(
    grounding: str,
    n_basis: int,
    form: GoalForm,
    orientation: Orientation,
    robot: RobotDescription,
    version: str = GENERATOR_PROMPT_VERSION,
) -> str:
    """The system prompt: the action space's, with the grounding s_G, and the extended goal
    form's on top where asked for."""
    name = "generator" if orientation is Orientation.EULER else "generator_quaternion"
    system = load_prompt(name, version).render(grounding=grounding, n_basis=n_basis)
    if form is GoalForm.PAPER:
        return system
    return system + "\n\n" + render_goal_forms(robot, version)


def render_user(
    request: GenerationRequest,
    goal_object: str,
    form: GoalForm,
    orientation: Orientation,
    version: str = GENERATOR_PROMPT_VERSION,
    robot: RobotDescription | None = None,
) -> str:
    """The user prompt of one subtask, whose goal is anchored at ``goal_object`` (a table place
    at ``robot``'s table, default the simulated tabletop's)."""
    from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION

    subtask = request.subtask
    values: dict[str, object] = {
        "task": request.task,
        "subtask": subtask.text,
        "goal_formula": _goal_formula(form, goal_object, orientation),
        "goal_rule": _goal_rule(subtask, request.scene, robot or TABLETOP_DESCRIPTION),
        "description": request.description,
        "other_names": describe_names(request.scene),
    }
    if version == "v1":
        values |= {
            "completed": ", ".join(s.text for s in request.completed) or "none",
            "feedback": _feedback_text(request.feedback),
        }
    else:
        values |= {
            "completed": _completed_text(request),
            "exhausted": exhausted_lines(request.exhausted),
            "feedback": labeled_feedback(subtask.text, request.feedback) or "No feedback yet.",
        }
    return load_prompt("generator_user", version).render(**values)


def _completed_text(request: GenerationRequest) -> str:
    """This task's completed subtasks, then a chain's earlier tasks' (v2)."""
    done = ", ".join(s.text for s in request.completed) or "none"
    if not request.earlier:
        return done
    earlier = ", ".join(s.text for s in request.earlier)
    return f"{done} (before this task, for earlier tasks in this scene: {earlier})"


def render_sequence_user(
    request: SequenceRequest,
    form: GoalForm,
    orientation: Orientation,
    version: str = GENERATOR_PROMPT_VERSION,
) -> str:
    """The user prompt of a whole task (the decomposer-free ablation)."""
    return load_prompt("generator_sequence", version).render(
        task=request.task,
        goal_formula=_sequence_goal_formula(form, orientation),
        names=", ".join(request.scene.names),
        **_table_places(version),
        description=request.description,
        other_names=describe_names(request.scene),
        feedback=_feedback_text(request.feedback)
        if version == "v1"
        else labeled_feedback("the whole task", request.feedback) or "No feedback yet.",
    )


def _table_places(version: str) -> dict[str, str]:
    """The sequence prompt's table places (from v2 on; v1 has no such field)."""
    if "table_places" not in load_prompt("generator_sequence", version).fields:
        return {}
    return {"table_places": ", ".join(f'"{name}"' for name in table_place_names()[1:])}


def render_goal_forms(robot: RobotDescription, version: str = GENERATOR_PROMPT_VERSION) -> str:
    """The extended goal form's prompt, with ``robot``'s table points in the base frame."""
    points = []
    for point in TablePoint:
        x, y, _ = table_anchor(point, robot).point_m or (0.0, 0.0, 0.0)
        points.append(f'  - "{point.text}" at (x {x:.3f}, y {y:.3f}) m')
    return load_prompt("generator_goals", version).render(
        table_z=f"{robot.table_height_m:g}",
        table_points="\n".join(points),
        dxy_range=f"[{DXY_RANGE_M[0]:g}, {DXY_RANGE_M[1]:g}] m",
    )


QUATERNION_GOAL_NOTE: Final = (
    " Its orientation is the gripper pointing down at p_yaw, rotated by goal_rotation_rad."
)


def _goal_formula(
    form: GoalForm, goal_object: str, orientation: Orientation = Orientation.EULER
) -> str:
    if orientation is Orientation.QUATERNION:
        if form is GoalForm.PAPER:
            position = f"The goal is (p_x, p_y, p_z + dz_m) of the pose p of {goal_object}."
        else:
            position = (
                "The goal is (a_x + dx, a_y + dy, a_z + dz_m) of the pose a of the anchor you "
                f'choose; anchor "{TARGET_ANCHOR}" is {goal_object}.'
            )
        return position + QUATERNION_GOAL_NOTE.replace("p_yaw", "that pose's yaw")
    if form is GoalForm.PAPER:
        return (
            f"The goal is (p_x, p_y, p_z + dz_m, p_yaw + dyaw_rad) of the pose p of {goal_object}."
        )
    return (
        "The goal is (a_x + dx, a_y + dy, a_z + dz_m, a_yaw + dyaw_rad) of the pose a of the "
        f'anchor you choose; anchor "{TARGET_ANCHOR}" is {goal_object}.'
    )


def _sequence_goal_formula(form: GoalForm, orientation: Orientation = Orientation.EULER) -> str:
    if orientation is Orientation.QUATERNION:
        return (
            "its goal position is (p_x, p_y, p_z + dz_m) of its anchor's pose p as it is now, in "
            "this scene (with the extended form, plus dx, dy)." + QUATERNION_GOAL_NOTE
        )
    if form is GoalForm.PAPER:
        return (
            "its goal is (p_x, p_y, p_z + dz_m, p_yaw + dyaw_rad) of that object's pose p as it\n"
            "is now, in this scene."
        )
    return (
        "its goal is (a_x + dx, a_y + dy, a_z + dz_m, a_yaw + dyaw_rad) of the pose a of the "
        f'anchor it chooses, as it is now, in this scene; anchor "{TARGET_ANCHOR}" is its '
        "goal_object."
    )


def _goal_rule(subtask: Subtask, scene: SceneState, robot: RobotDescription) -> str:
    goal = subtask.goal_object or ""
    if table_place(goal, scene) is None:
        where = f"the second object, {subtask.target}" if subtask.target is not None else goal
    else:
        x, y, z = goal_anchor_of(goal, robot, scene).point_m or (0.0, 0.0, 0.0)
        where = (
            f"{goal}, the point of the table top at (x {x:.3f}, y {y:.3f}, z {z:g}) m with yaw 0 "
            "(p is that point, not an object's pose)"
        )
    if subtask.target is not None:
        return (
            f"This subtask has the form ACTION(a) TO (b), so the goal is anchored at {where}; "
            f"{subtask.object} is the object being moved."
        )
    return f"This subtask has the form ACTION(a), so the goal is anchored at {where}."


def _feedback_text(feedback: Sequence[str]) -> str:
    if not feedback:
        return "No feedback yet."
    return "\n".join(f"{i + 1}. {text}" for i, text in enumerate(feedback))
