"""The rule-based planner's fits in the quaternion action space (``--orientation quaternion``).

The planner's paths are tool-down poses (x, y, z, yaw). In the quaternion action space the same
path's orientation becomes a unit quaternion per sample, and the orientation DMP's three DoFs,
the rotation vector ``r = log(q * conj(g))`` about base x, y and z relative to the goal ``g``,
are fitted to it by least squares on the same response matrices as every other DoF
(``langmp.dmp.fit_weights``). The plan's yaw weights and dyaw become zero, its goal orientation
the rotation from the tool pointing down at the anchor's yaw to the path's last orientation.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from langmp.arrays import FloatArray
from langmp.constants import YAW
from langmp.dmp import CartesianDMP, fit_weights
from langmp.errors import PlanningError
from langmp.orientation import (
    quaternion_conjugate,
    quaternion_log,
    quaternion_multiply,
    tool_quaternion,
)
from langmp.policy.generator import MotionPlan, OrientationPlan

ROTATION_FIT_REGULARIZATION = 1e-3
"""Ridge term of the rotation-vector fit (rad^2), as the positions' ``FIT_REGULARIZATION``."""


def rotation_path_rad(orientations: FloatArray) -> FloatArray:
    """The rotation vectors (n, 3) of sampled orientations (n, 4) relative to their last one:
    what the orientation DMP's DoFs trace along the path. ``PlanningError`` where a path turns
    more than half a turn from its goal (the logarithm would jump there)."""
    goal = orientations[-1]
    r = quaternion_log(quaternion_multiply(orientations, quaternion_conjugate(goal)))
    jumps = np.linalg.norm(np.diff(r, axis=0), axis=1)
    if np.any(jumps > 0.5 * np.pi):
        raise PlanningError(
            "the path turns the gripper more than half a turn away from its goal orientation; "
            "the rotation vector cannot follow it"
        )
    return np.asarray(r, dtype=np.float64)


def in_quaternion_space(
    plan: MotionPlan,
    path_poses: FloatArray,
    anchor_yaw_rad: float,
    dmp: CartesianDMP,
) -> tuple[MotionPlan, float]:
    """``plan`` (Euler, fitted to ``path_poses`` (n, >= 4) sampled uniformly over its shaping
    time) with its yaw replaced by the orientation DMP fitted to the same path; and the fit's
    worst residual angle (rad). ``anchor_yaw_rad`` is the goal yaw the executor anchors with
    dyaw 0 (``langmp.policy.goal.offset_goal``)."""
    orientations = tool_quaternion(np.asarray(path_poses, dtype=np.float64)[:, YAW])
    fit = fit_weights(
        rotation_path_rad(orientations),
        dmp.config,
        weight_bound=dmp.weight_bounds[YAW],
        regularization=ROTATION_FIT_REGULARIZATION,
    )
    goal_rotation = quaternion_log(
        quaternion_multiply(orientations[-1], quaternion_conjugate(tool_quaternion(anchor_yaw_rad)))
    )
    weights = plan.weights.copy()
    weights[YAW] = 0.0
    quaternion_plan = replace(
        plan,
        weights=weights,
        dyaw_rad=0.0,
        orientation=OrientationPlan(fit.weights, goal_rotation),
    )
    return quaternion_plan, float(fit.residual_max.max())
