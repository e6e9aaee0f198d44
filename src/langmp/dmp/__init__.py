"""Dynamic Movement Primitives: the action space the language model sets.

A DMP here is a small frozen configuration (``DMPConfig``, ``CartesianDMP``) plus pure functions
of arrays: ``rollout`` (one or a batch, exact integration), ``step`` (closed loop),
``fit_weights`` (imitation), ``basis_effects`` (what a weight does, for prompts), and
``cartesian_rollout`` for the paper's five-DoF end-effector DMP, ``oriented_rollout`` for its
quaternion alternative.
"""

from langmp.dmp.basis import BasisKind, basis_centers, forcing_matrix, gated_phase
from langmp.dmp.cartesian import (
    DEFAULT_WEIGHT_BOUNDS,
    CartesianDMP,
    DMPParameters,
    cartesian_rollout,
    saturated_gripper_weights,
)
from langmp.dmp.config import DMPConfig
from langmp.dmp.facts import (
    SUPERPOSITION_PHASES,
    BasisEffect,
    StepEffect,
    SuperpositionTable,
    basis_effects,
    constant_weight_gain,
    step_effects,
    superposition_table,
    worst_case_final_error,
)
from langmp.dmp.fit import FitResult, fit_weights
from langmp.dmp.oriented import (
    ORIENTATION_DOFS,
    Orientation,
    OrientationParameters,
    oriented_rollout,
    unit_quaternion,
)
from langmp.dmp.quaternion import orientation_rollout
from langmp.dmp.rollout import Rollout, SampleGrid, check_weights, rollout, sample_grid
from langmp.dmp.stepper import DMPState, step

__all__ = [
    "DEFAULT_WEIGHT_BOUNDS",
    "ORIENTATION_DOFS",
    "SUPERPOSITION_PHASES",
    "BasisEffect",
    "BasisKind",
    "CartesianDMP",
    "DMPConfig",
    "DMPParameters",
    "DMPState",
    "FitResult",
    "Orientation",
    "OrientationParameters",
    "Rollout",
    "SampleGrid",
    "StepEffect",
    "SuperpositionTable",
    "basis_centers",
    "basis_effects",
    "cartesian_rollout",
    "check_weights",
    "constant_weight_gain",
    "fit_weights",
    "forcing_matrix",
    "gated_phase",
    "orientation_rollout",
    "oriented_rollout",
    "rollout",
    "sample_grid",
    "saturated_gripper_weights",
    "step",
    "step_effects",
    "superposition_table",
    "unit_quaternion",
    "worst_case_final_error",
]
