"""DMP hyper-parameters: a small frozen object; every computation is a pure function of it."""

from __future__ import annotations

import math
from dataclasses import dataclass

from langmp.errors import InvalidInputError


@dataclass(frozen=True)
class DMPConfig:
    """Shape of the DMP shared by every DoF.

    The transformation system is the paper's ``T^2 xi'' = alpha (beta (g - xi) - T xi') + f``.
    ``beta`` defaults to ``alpha / 4``, which makes the spring critically damped (no overshoot).
    ``gamma`` sets the decay of the phase ``z = exp(-gamma tt^3)``. The ``n_basis`` Gaussian
    centers lie uniformly on [0, 1] (inclusive); ``basis_width`` is sigma in units of normalized
    time (``h = 1 / sigma^2``) and defaults to the center spacing.

    The trajectory is produced until ``(1 + settle_fraction) * T``: the forcing stops at ``T``
    (see ``basis.gated_phase``) and the spring needs that extra time to close the last gap to the
    goal. ``langmp.dmp.facts.worst_case_final_error`` reports the remaining error.
    """

    n_basis: int = 11
    alpha: float = 25.0
    beta: float | None = None
    gamma: float = 3.0
    basis_width: float | None = None
    settle_fraction: float = 0.5

    def __post_init__(self) -> None:
        if self.n_basis < 2:
            raise InvalidInputError(f"n_basis must be >= 2, got {self.n_basis}")
        for name in ("alpha", "gamma"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise InvalidInputError(f"{name} must be a positive finite number, got {value}")
        if self.beta is not None and not (math.isfinite(self.beta) and self.beta > 0):
            raise InvalidInputError(f"beta must be positive and finite, got {self.beta}")
        if self.basis_width is not None and not (
            math.isfinite(self.basis_width) and self.basis_width > 0
        ):
            raise InvalidInputError(f"basis_width must be positive, got {self.basis_width}")
        if not (math.isfinite(self.settle_fraction) and self.settle_fraction >= 0):
            raise InvalidInputError(f"settle_fraction must be >= 0, got {self.settle_fraction}")

    @property
    def beta_value(self) -> float:
        return self.alpha / 4.0 if self.beta is None else self.beta

    @property
    def sigma(self) -> float:
        """Gaussian width in normalized time."""
        return 1.0 / (self.n_basis - 1) if self.basis_width is None else self.basis_width

    @property
    def h(self) -> float:
        return 1.0 / self.sigma**2

    @property
    def horizon_phase(self) -> float:
        """End of the produced trajectory in units of T."""
        return 1.0 + self.settle_fraction

    @property
    def damping_ratio(self) -> float:
        return self.alpha / (2.0 * math.sqrt(self.alpha * self.beta_value))
