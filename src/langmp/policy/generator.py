"""The generator pi_G: from a subtask to DMP weights W and goal offsets (dz, dyaw).

``Generator`` is the protocol every generator fills, ``GenerationRequest`` (one subtask) and
``SequenceRequest`` (the decomposer-free ablation: the whole task) what it is asked, and
``MotionPlan`` what it returns. The model generator is ``vlm_generator.py``, the schema its model
fills ``generator_schema.py`` and its prompts ``generator_prompt.py``; the rule-based planner
lives in ``rule_based``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Final, Protocol

import numpy as np
from numpy.typing import NDArray

from langmp.arrays import FloatArray
from langmp.camera import CameraModel
from langmp.constants import YAW
from langmp.dmp import ORIENTATION_DOFS, DMPParameters, Orientation
from langmp.errors import InvalidInputError
from langmp.perception.scene import SceneState
from langmp.policy.decomposer import ExhaustedSubtask
from langmp.policy.goal import GoalAnchor, OffsetFrame, YawBranch
from langmp.policy.subtask import Subtask

GOAL_ROTATION_MAX_RAD: Final = math.pi
"""Largest |goal_rotation_rad|: every orientation is a rotation by at most pi."""


@dataclass(frozen=True)
class OrientationPlan:
    """The orientation of a plan in the quaternion action space (``Orientation.QUATERNION``).

    ``weights_rad`` (3, n_basis) shape the rotation vector about base x, y and z (``rx, ry,
    rz``); ``goal_rotation_rad`` (3,) is the goal orientation: the tool pointing down at the goal
    object's yaw (the Euler goal with dyaw 0), rotated by this rotation vector (base frame). A
    rotation vector rather than a quaternion, because a model can write any three numbers and
    each is an angle about a named axis; its norm is at most pi.
    """

    weights_rad: FloatArray = field(repr=False)
    goal_rotation_rad: FloatArray

    def __post_init__(self) -> None:
        weights = np.asarray(self.weights_rad, dtype=np.float64)
        rotation = np.asarray(self.goal_rotation_rad, dtype=np.float64)
        if weights.ndim != 2 or weights.shape[0] != len(ORIENTATION_DOFS):
            raise InvalidInputError(
                f"orientation weights must have shape (3, n_basis) for {ORIENTATION_DOFS}, got "
                f"{weights.shape}"
            )
        if rotation.shape != (3,):
            raise InvalidInputError(
                f"goal_rotation_rad must be 3 numbers (rx, ry, rz), got shape {rotation.shape}"
            )
        for name, array in (("orientation weights", weights), ("goal_rotation_rad", rotation)):
            if not np.all(np.isfinite(array)):
                raise InvalidInputError(f"{name} contain NaN or inf: {array.tolist()}")
        norm = float(np.linalg.norm(rotation))
        if norm > GOAL_ROTATION_MAX_RAD + 1e-9:
            raise InvalidInputError(
                f"goal_rotation_rad {rotation.tolist()} turns {norm:.3f} rad; a rotation vector "
                f"turns at most pi ({math.pi:.4f}) rad: use the same rotation the short way round"
            )
        object.__setattr__(self, "weights_rad", weights)
        object.__setattr__(self, "goal_rotation_rad", rotation)


@dataclass(frozen=True)
class MotionPlan:
    """One DMP action before it is anchored: weights (5, n_basis) and the goal offsets.

    The goal is ``(p_x, p_y, p_z + dz_m, p_yaw + dyaw_rad)`` of ``goal_object``'s pose ``p``
    (the paper's form). In the extended form ``anchor`` replaces the goal object as ``p`` and
    (dx_m, dy_m), in ``offset_frame``'s axes, are added to p_x, p_y.
    """

    weights: FloatArray = field(repr=False)
    dz_m: float
    dyaw_rad: float
    duration_s: float
    goal_object: str
    reason: str = ""
    label: str = ""
    """What this DMP does, for logs and plots ("GRASP(banana)")."""
    anchor: GoalAnchor | None = None
    """None: the goal object's center, as in the paper."""
    dx_m: float = 0.0
    dy_m: float = 0.0
    offset_frame: OffsetFrame = OffsetFrame.BASE
    orientation: OrientationPlan | None = None
    """The quaternion action space's orientation; None: yaw (the paper's Euler angle). With it,
    the yaw weights and ``dyaw_rad`` are zero."""
    yaw_branch: YawBranch = YawBranch.NEAREST
    """Which equivalent goal yaw the wrist turns to (``langmp.policy.goal.offset_goal``)."""

    def __post_init__(self) -> None:
        # The goal is only known once anchored; DMPParameters checks the weights' shape and
        # values and the duration the same way for both (the bounds are checked at rollout).
        checked = DMPParameters(self.weights, np.zeros(4), self.duration_s)
        for name in ("dz_m", "dyaw_rad", "dx_m", "dy_m"):
            if not math.isfinite(getattr(self, name)):
                raise InvalidInputError(f"{name} must be finite, got {getattr(self, name)}")
        object.__setattr__(self, "weights", checked.weights)
        if self.orientation is not None:
            if np.any(checked.weights[YAW] != 0.0) or self.dyaw_rad != 0.0:
                raise InvalidInputError(
                    "a quaternion-orientation plan sets rx, ry, rz weights and goal_rotation_rad; "
                    "its yaw weights and dyaw_rad must be zero"
                )
            if self.orientation.weights_rad.shape[1] != checked.weights.shape[1]:
                raise InvalidInputError(
                    f"orientation weights have {self.orientation.weights_rad.shape[1]} bases, "
                    f"the other DoFs {checked.weights.shape[1]}"
                )

    @property
    def orientation_mode(self) -> Orientation:
        return Orientation.EULER if self.orientation is None else Orientation.QUATERNION

    @property
    def goal_anchor(self) -> GoalAnchor:
        return self.anchor if self.anchor is not None else GoalAnchor((self.goal_object,))


@dataclass(frozen=True)
class GenerationRequest:
    """Inputs of pi_G for one subtask: phi_i, the grounding prompt s_G, the image o and theta.

    ``feedback`` holds the judge's (or the safety check's) refinements r on the earlier attempts
    at this subtask in its slot, oldest first (never another subtask's); ``task`` is the user's
    instruction, kept for context. ``completed`` are the subtasks accepted (or unjudged, J/F),
    ``exhausted`` those Algorithm 1 moved past without acceptance, ``earlier`` those of earlier
    tasks in the same scene (a chain).
    """

    subtask: Subtask
    task: str
    scene: SceneState
    description: str
    grounding: str
    image: NDArray[np.uint8] | None = field(default=None, repr=False)
    feedback: tuple[str, ...] = ()
    completed: tuple[Subtask, ...] = ()
    camera: CameraModel | None = None
    """The camera that took ``image``, for an overlay drawn in the base frame."""
    exhausted: tuple[ExhaustedSubtask, ...] = ()
    earlier: tuple[Subtask, ...] = ()


@dataclass(frozen=True)
class SequenceRequest:
    """Inputs of the decomposer-free generator: the whole task instead of one subtask."""

    task: str
    scene: SceneState
    description: str
    grounding: str
    image: NDArray[np.uint8] | None = field(default=None, repr=False)
    feedback: tuple[str, ...] = ()
    camera: CameraModel | None = None


class Generator(Protocol):
    """pi_G. ``generate`` serves Algorithm 1; ``generate_sequence`` the D/F ablation."""

    @property
    def name(self) -> str: ...

    def generate(self, request: GenerationRequest) -> MotionPlan: ...

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]: ...


def plan_summary(plan: MotionPlan) -> str:
    """One line about a plan, for the call log ("goal mug dz +0.100 m, dyaw +0.00 rad, T 3.0 s")."""
    closes = np.flatnonzero(plan.weights[-1] > 0.5)
    opens = np.flatnonzero(plan.weights[-1] < -0.5)
    gripper = []
    if closes.size:
        gripper.append(f"close@b{closes[0]}")
    if opens.size:
        gripper.append(f"open@b{opens[0]}")
    anchor = plan.goal_object
    if plan.anchor is not None:
        anchor = (
            f"{plan.anchor.text} + (dx {plan.dx_m:+.3f}, dy {plan.dy_m:+.3f}) m "
            f"in the {plan.offset_frame} frame"
        )
    given = plan.yaw_branch is YawBranch.AS_GIVEN
    turn = f"dyaw {plan.dyaw_rad:+.2f} rad" + " as given" * given
    if plan.orientation is not None:
        rotation = ", ".join(f"{v:+.2f}" for v in plan.orientation.goal_rotation_rad)
        turn = f"goal rotation [{rotation}] rad"
    return f"goal {anchor} dz {plan.dz_m:+.3f} m, {turn}, T {plan.duration_s:.1f} s" + (
        f", gripper {' '.join(gripper)}" if gripper else ""
    )
