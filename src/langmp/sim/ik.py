"""One differential-IK step for a site pose plus a posture, as ``mink`` builds and solves it.

``mink.build_ik`` and ``qpsolvers.solve_problem`` assemble the same small QP every control tick
through task objects, a ``Problem`` and a solution record; at 500 Hz that bookkeeping cost twice
the physics. ``SiteIK`` assembles the identical QP (a ``FrameTask`` on a site, a ``PostureTask``
and the configuration limits) into buffers it keeps, with the same floating-point operations,
and hands it to DAQP directly, so its velocity equals mink's bit for bit
(``tests/sim/test_ik.py`` holds it to that; ``bench/sim_speed.py`` reports the speed-up). It
keeps mink's ``Configuration`` for the kinematics. Only models of hinge and slide joints, where
``q (-) q'`` is ``q - q'``.
"""

from __future__ import annotations

from ctypes import c_int
from typing import Any, Final

import daqp
import mink
import mujoco
import numpy as np
from numpy.typing import NDArray

from langmp.arrays import FloatArray

_native: Any
try:
    from mink.lie import _lie_ops_c as _native  # mink's compiled SE(3) operations, when built
except ImportError:  # pragma: no cover - mink without its C extension: its own Python path
    _native = None

NO_LOWER_BOUND: Final = -1e30
"""What ``qpsolvers`` gives DAQP for a one-sided inequality."""


def consecutive(indices: NDArray[np.integer]) -> slice | NDArray[np.integer]:
    """``indices`` as a slice when they are consecutive: a view, not a gather, every tick."""
    first = int(indices[0]) if len(indices) else 0
    if np.array_equal(indices, np.arange(first, first + len(indices))):
        return slice(first, first + len(indices))
    return indices


def _require_hinges(model: mujoco.MjModel, what: str) -> None:
    if model.nq != model.nv:
        raise ValueError(f"{what} needs a model of hinge and slide joints only")


class HingeConfigurationLimit(mink.Limit):
    """``mink.ConfigurationLimit``'s inequalities ``G dq <= h``: the same (G, h), with G built
    once, instead of two tangent-space differences and a stack every control tick."""

    def __init__(self, model: mujoco.MjModel, gain: float = 0.95) -> None:
        reference = mink.ConfigurationLimit(model, gain)
        _require_hinges(model, "HingeConfigurationLimit")
        if reference.projection_matrix is None:
            raise ValueError("HingeConfigurationLimit needs limited joints")
        self._index = consecutive(reference.indices)
        self._gain = reference.gain
        self.matrix = np.vstack([reference.projection_matrix, -reference.projection_matrix])
        """G: each limited joint's upper bound, then its lower bound."""
        index = reference.indices
        self._bounds = np.stack([reference.upper[index], reference.lower[index]])
        # gain (q - lower) == -gain (lower - q) exactly: IEEE rounding is sign-symmetric.
        self._signed_gain = np.stack(
            [np.full(len(index), self._gain), np.full(len(index), -self._gain)]
        )

    def upper_bounds(self, q: FloatArray) -> FloatArray:
        """h at configuration ``q``: ``gain (upper - q)``, then ``gain (q - lower)``."""
        return (self._signed_gain * (self._bounds - q[self._index])).reshape(-1)

    def compute_qp_inequalities(
        self, configuration: mink.Configuration, dt: float
    ) -> mink.Constraint:
        del dt
        return mink.Constraint(G=self.matrix, h=self.upper_bounds(configuration.data.qpos))


def _native_frame_error_and_jacobian(
    target_wxyz_xyz: FloatArray, frame_wxyz_xyz: FloatArray, jacobian: FloatArray
) -> tuple[FloatArray, FloatArray]:
    error = _native.se3_rminus(target_wxyz_xyz, frame_wxyz_xyz)
    target_to_frame = _native.se3_inverse_multiply(target_wxyz_xyz, frame_wxyz_xyz)
    return error, -_native.se3_jlog(target_to_frame) @ jacobian


def _python_frame_error_and_jacobian(
    target_wxyz_xyz: FloatArray, frame_wxyz_xyz: FloatArray, jacobian: FloatArray
) -> tuple[FloatArray, FloatArray]:
    target = mink.SE3(wxyz_xyz=target_wxyz_xyz)
    frame = mink.SE3(wxyz_xyz=frame_wxyz_xyz)
    return target.minus(frame), -(target.inverse() @ frame).jlog() @ jacobian


def _native_site_pose(xmat: FloatArray, xpos: FloatArray) -> tuple[FloatArray, FloatArray]:
    return _native.xmat_xpos_to_wxyz_xyz(xmat, xpos), _native.se3_rotation_adjoint_from_xmat(xmat)


def _python_site_pose(xmat: FloatArray, xpos: FloatArray) -> tuple[FloatArray, FloatArray]:
    rotation = mink.SO3.from_matrix(xmat.reshape(3, 3))
    pose = mink.SE3.from_rotation_and_translation(rotation=rotation, translation=xpos)
    return pose.wxyz_xyz, mink.SE3.from_rotation(rotation.inverse()).adjoint()


_frame_error_and_jacobian = (
    _python_frame_error_and_jacobian if _native is None else _native_frame_error_and_jacobian
)
"""``mink.FrameTask``'s body-twist error towards the target, and its Jacobian from the site's
body Jacobian."""
_site_pose = _python_site_pose if _native is None else _native_site_pose
"""The site's pose (w, x, y, z, x, y, z), and the adjoint of its inverse rotation that turns
MuJoCo's Jacobian into the site's body Jacobian (``Configuration.get_frame_jacobian``)."""


class SiteIK:
    """The QP of ``mink.build_ik(configuration, [FrameTask(site), PostureTask], dt, damping,
    limits=[limit])``, solved by DAQP.

    Args:
        configuration: the kinematic model and its current configuration (the caller updates
            it, as with mink).
        site: the id of the site whose pose is the frame task's.
        posture_rad: the posture task's target configuration.
        limit: the configuration limit.
        position_cost, orientation_cost, posture_cost: the tasks' costs, as mink's.
        damping: Levenberg-Marquardt damping on every degree of freedom.
    """

    def __init__(
        self,
        configuration: mink.Configuration,
        site: int,
        posture_rad: FloatArray,
        limit: HingeConfigurationLimit,
        *,
        position_cost: float,
        orientation_cost: float,
        posture_cost: float,
        damping: float,
    ) -> None:
        model = configuration.model
        _require_hinges(model, "SiteIK")
        nv = model.nv
        self._configuration = configuration
        self._site = site
        data = configuration.data
        self._site_xmat, self._site_xpos = data.site_xmat[site], data.site_xpos[site]
        """Views into the configuration's MjData, whose buffers ``update`` writes in place."""
        self._q = data.qpos
        self._posture = np.array(posture_rad, dtype=np.float64)
        self._limit = limit
        frame_cost = np.array([position_cost] * 3 + [orientation_cost] * 3, dtype=np.float64)
        self._frame_cost = None if np.all(frame_cost == 1.0) else frame_cost
        """None for unit costs, where mink's ``cost * x`` is ``x`` exactly."""
        self._posture_cost = np.full(nv, float(posture_cost))
        self._damping = float(damping)
        self._jacobian = np.empty((6, nv))
        self._weighted = np.empty((6 + nv, nv))
        """The tasks' stacked weighted Jacobians; the posture rows are constant."""
        self._weighted[6:] = self._posture_cost[:, None] * np.eye(nv)
        self._weighted_error = np.empty(6 + nv)
        self._diagonal = np.arange(nv) * (nv + 1)
        rows = len(limit.matrix)
        self._lower = np.full(rows, NO_LOWER_BOUND)
        self._sense = np.zeros(rows, dtype=c_int)

    def velocity(self, target_wxyz_xyz: FloatArray, dt_s: float) -> FloatArray:
        """The joint velocity (rad/s) of one IK step towards the site pose ``target_wxyz_xyz``.

        Raises ``mink.NoSolutionFound`` when DAQP finds no solution."""
        configuration = self._configuration
        frame, rotation_adjoint = _site_pose(self._site_xmat, self._site_xpos)
        mujoco.mj_jacSite(
            configuration.model,
            configuration.data,
            self._jacobian[:3],
            self._jacobian[3:],
            self._site,
        )
        error, jacobian = _frame_error_and_jacobian(
            target_wxyz_xyz, frame, rotation_adjoint @ self._jacobian
        )
        weighted, weighted_error = self._weighted, self._weighted_error
        q = self._q
        if self._frame_cost is None:
            weighted_error[:6] = -error
            weighted[:6] = jacobian
        else:
            weighted_error[:6] = self._frame_cost * -error
            weighted[:6] = self._frame_cost[:, None] * jacobian
        # The posture error q (-) q* is q - q* here, and -(q - q*) is q* - q exactly.
        weighted_error[6:] = self._posture_cost * (self._posture - q)
        hessian = weighted.T @ weighted
        linear = -(weighted_error @ weighted)
        hessian.reshape(-1)[self._diagonal] += self._damping  # the tasks' own LM terms are 0
        x, _, exitflag, _ = daqp.solve(
            hessian,
            linear,
            self._limit.matrix,
            self._limit.upper_bounds(q),
            self._lower,
            self._sense,
            primal_start=None,
        )
        if exitflag <= 0:
            raise mink.NoSolutionFound("daqp")
        return np.asarray(x) / dt_s
