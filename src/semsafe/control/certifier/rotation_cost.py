"""The paper's soft pose constraint: a rotation cost  w_rot^T L_rot(q, u).

    L_rot = [ ||e - psi||^2 , ||psi||^2 ],   e = log(R_des R_cur^T)^v,   psi = J_r(q) u T,

where ``e`` [rad] is the rotation (world frame) that takes the current TCP orientation to the
latched one, and ``psi`` the rotation predicted over the horizon ``T`` [s]. The paper takes
``T`` as the control period; semsafe states weights per unit of angular velocity,
``w_rot = (k_err, k_rate) / T^2``, and keeps ``T`` a fixed horizon (default 0.1 s), so the
behaviour does not change with the filter rate. The cost adds to the QP (1/2 u^T H u + f^T u)
(``qp_setup.cost_and_bounds``):

    H += 2 (w_1 + w_2) T^2 J_r^T J_r,        f += -2 w_1 T J_r^T e.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.exceptions import InvalidInputError


@dataclass(frozen=True)
class RotationCost:
    """Soft orientation hold of the TCP.

    Attributes:
        k_err: Weight of reaching the latched orientation within ``horizon`` (dimensionless).
        k_rate: Weight of the predicted rotation (damps any rotation), dimensionless.
        horizon: Prediction horizon T [s].
    """

    k_err: float = 10.0
    k_rate: float = 10.0
    horizon: float = 0.1

    def __post_init__(self) -> None:
        if not (self.k_err >= 0 and self.k_rate >= 0 and np.isfinite(self.k_err + self.k_rate)):
            raise InvalidInputError("rotation weights must be non-negative and finite")
        if not (np.isfinite(self.horizon) and self.horizon > 0):
            raise InvalidInputError(f"rotation horizon must be positive, got {self.horizon}")

    @property
    def w_rot(self) -> tuple[float, float]:
        """The paper's weight vector (w_1, w_2) [1/s^2 per rad^2 ... scaled by T^-2]."""
        return self.k_err / self.horizon**2, self.k_rate / self.horizon**2
