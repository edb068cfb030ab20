"""Differential inverse kinematics: an end-effector twist becomes a joint-velocity command.

    u = J^T (J J^T + lambda^2 I)^-1 v  +  (I - V_r V_r^T) k_null (q_posture - q),

with ``J`` the TCP Jacobian (6, n) (world frame: linear rows first), ``v`` the twist
[m/s, rad/s] (6,), damped least squares with damping ``lambda`` and a posture task in the
exact nullspace of J (``V_r`` its right singular vectors of non-zero singular value): the
posture term never moves the TCP. (With the damped pseudo-inverse in its place, I - J^+ J
leaks the posture pull into the task and holds the TCP centimetres off a slow target.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.exceptions import InvalidInputError
from semsafe.robots.kinematics import Kinematics

RANK_TOL = 1e-6
"""Singular values below this fraction of the largest one count as zero (nullspace)."""


@dataclass(frozen=True)
class DifferentialIK:
    """Damped least-squares IK with a nullspace posture term.

    Attributes:
        damping: lambda [m or rad] of the damped pseudo-inverse.
        posture_gain: k_null [1/s] pulling toward ``q_posture``.
        q_posture: Preferred configuration (n,) [rad], or None for no posture task.
    """

    damping: float = 0.05
    posture_gain: float = 1.0
    q_posture: np.ndarray | None = None

    def __post_init__(self) -> None:
        if not (self.damping > 0 and np.isfinite(self.damping)):
            raise InvalidInputError(f"damping must be positive, got {self.damping}")
        if not (self.posture_gain >= 0 and np.isfinite(self.posture_gain)):
            raise InvalidInputError(f"posture_gain must be non-negative, got {self.posture_gain}")

    def __call__(self, J_tcp: np.ndarray, twist: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Joint velocity (n,) [rad/s] for the twist (6,) at q (n,) with Jacobian (6, n)."""
        twist = np.asarray(twist, dtype=float)
        if twist.shape != (6,) or not np.all(np.isfinite(twist)):
            raise InvalidInputError(f"twist must be 6 finite values, got shape {twist.shape}")
        jjt = J_tcp @ J_tcp.T + self.damping**2 * np.eye(6)
        j_pinv = J_tcp.T @ np.linalg.solve(jjt, np.eye(6))
        u = j_pinv @ twist
        if self.q_posture is not None and self.posture_gain > 0:
            _, sigma, vt = np.linalg.svd(J_tcp)
            rows = vt[: int(np.sum(sigma > RANK_TOL * sigma[0]))]
            pull = self.posture_gain * (np.asarray(self.q_posture) - q)
            u = u + pull - rows.T @ (rows @ pull)
        return u


MAX_STEP = 0.2
"""[rad] Largest joint change of one ``reach_pose`` step (keeps far targets from overshooting)."""


def reach_pose(
    kinematics: Kinematics,
    p_target: np.ndarray,
    R_target: np.ndarray,
    q_seed: np.ndarray,
    iterations: int = 300,
    tol: float = 1e-4,
) -> np.ndarray:
    """A configuration (n,) [rad] whose TCP is at ``p_target`` (3,) [m] with orientation
    ``R_target`` (3, 3): damped Newton steps ``q <- clip(q + J^+ e)`` from ``q_seed`` (at most
    ``MAX_STEP`` per joint), with the pose error e = (p_target - p, 1/2 sum_i r_i x r_target,i)
    (r_i the TCP axes).
    Raises ``InvalidInputError`` when the pose is out of reach (error > 1 mm).
    """
    spec = kinematics.spec
    step = DifferentialIK(damping=0.01)
    q = np.asarray(q_seed, dtype=float).copy()
    p_target, R_target_t = np.asarray(p_target, float), np.asarray(R_target, float).T
    error = np.inf
    for _ in range(iterations):
        state = kinematics.compute(q)
        e_rot = 0.5 * np.cross(state.R_tcp.T, R_target_t).sum(axis=0)
        e = np.concatenate([p_target - state.p_tcp, e_rot])
        error = float(np.linalg.norm(e))
        if error < tol:
            return q
        dq = step(state.J_tcp, e, q)
        dq *= min(1.0, MAX_STEP / max(float(np.abs(dq).max()), 1e-12))
        q = np.clip(q + dq, spec.q_min, spec.q_max)
    if error > 1e-3:
        raise InvalidInputError(
            f"pose out of reach: TCP error {error:.4f} m after {iterations} steps "
            f"toward {np.round(p_target, 3).tolist()}"
        )
    return q
