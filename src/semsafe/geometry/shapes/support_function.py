"""The support function of a superquadric, exact: h(u) = max over p in S of u . p.

In its local coordinates x = R^T (p - c) / a (component-wise), a superquadric with exponents
eps1, eps2 <= 2 is the unit ball of the nested norm

    N(x) = || ( ||(x1, x2)||_p2 , x3 ) ||_p1,    p_i = 2 / eps_i >= 1,

since g = N^p1 (``superquadric``). The dual of a nested norm nests the dual norms, so

    h(u) = u . c + N*(a * (R^T u)),   N*(w) = || ( ||(w1, w2)||_q2 , w3 ) ||_q1,
    q_i = p_i / (p_i - 1) = 2 / (2 - eps_i)   (q = infinity, the max norm, at eps = 2).

Its gradient in u is the point of S where the plane of normal u touches it (``contact``):
x* = grad N*(w), with d||v||_q / dv_i = sign(v_i) (|v_i| / ||v||_q)^(q - 1), nested by the chain rule.
"""

from __future__ import annotations

import numpy as np

from semsafe.geometry.shapes.superquadric import Superquadric


def _dual_exponent(eps: float) -> float:
    """q = 2 / (2 - eps), infinite at eps = 2."""
    return np.inf if eps >= 2.0 - 1e-12 else 2.0 / (2.0 - eps)


def _norm(w: np.ndarray, q: float) -> np.ndarray:
    """The q-norm of every row of ``w`` (K, n), without overflow at large q."""
    m = np.abs(w).max(axis=1)
    if np.isinf(q):
        return m
    safe = np.where(m > 0.0, m, 1.0)
    return m * np.sum((np.abs(w) / safe[:, None]) ** q, axis=1) ** (1.0 / q)


def _norm_gradient(w: np.ndarray, norm: np.ndarray, q: float) -> np.ndarray:
    """d ||w||_q / dw (K, n) for rows w (K, n) of norms ``norm`` (K,) (a max norm: its largest entry)."""
    safe = np.where(norm > 0.0, norm, 1.0)[:, None]
    if np.isinf(q):
        return np.sign(w) * (np.abs(w) >= np.abs(w).max(axis=1, keepdims=True))
    return np.sign(w) * (np.abs(w) / safe) ** (q - 1.0)


def contact(sq: Superquadric, directions: np.ndarray) -> np.ndarray:
    """Points (K, 3) [m] of ``sq`` where the plane of outward normal u touches it, for every row u
    of ``directions`` (K, 3) (module doc; one of them where the touching set is a face)."""
    u = np.atleast_2d(np.asarray(directions, dtype=float))
    w = (u @ sq.rotation) * sq.scale
    q1, q2 = _dual_exponent(float(sq.epsilon[0])), _dual_exponent(float(sq.epsilon[1]))
    inner = _norm(w[:, :2], q2)
    outer_w = np.column_stack([inner, w[:, 2]])
    outer = _norm_gradient(outer_w, _norm(outer_w, q1), q1)
    x = np.column_stack([outer[:, :1] * _norm_gradient(w[:, :2], inner, q2), outer[:, 1]])
    return sq.center + (x * sq.scale) @ sq.rotation.T


def bounds(parts: list[Superquadric], frame: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(lo (3,), hi (3,)) [m]: the exact bounding box of the union of ``parts`` in the
    coordinates of ``frame`` (3, 3; columns its axes; the world's by default)."""
    axes = np.eye(3) if frame is None else np.asarray(frame, dtype=float)
    h = np.array([support(sq, np.vstack([axes.T, -axes.T])) for sq in parts])
    return (-h[:, 3:]).min(axis=0), h[:, :3].max(axis=0)


def support(sq: Superquadric, directions: np.ndarray) -> np.ndarray:
    """h(u) (K,) [m] of ``sq`` for every row u of ``directions`` (K, 3) (module doc; u need not
    be a unit vector: h is positively homogeneous in u)."""
    u = np.atleast_2d(np.asarray(directions, dtype=float))
    w = (u @ sq.rotation) * sq.scale
    q1, q2 = _dual_exponent(float(sq.epsilon[0])), _dual_exponent(float(sq.epsilon[1]))
    inner = _norm(w[:, :2], q2)
    return u @ sq.center + _norm(np.column_stack([inner, w[:, 2]]), q1)
