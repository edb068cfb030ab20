"""The smallest of a few candidate superquadrics that hold a convex hull.

The envelope over an object's unseen space must hold a convex polytope, the hull of its points
and of the far ends of its unseen space (``cloud_envelope``): a box-like wedge behind a box, a
sphere with a tail. A least-squares fit to the hull's surface rounds its corners and then has to
grow on every side. Instead, each candidate fixes a rotation R and exponents, takes the hull's
bounding box in R as centre c and half extents a, and scales a about c by the smallest t that
holds every vertex: the gauge is homogeneous, so t = max over vertices of F(v; c, R, a, eps).
A convex superquadric that holds the vertices holds the hull. Rotations tried: the part's own
fit, the hull's principal axes, and the frames upright (z up) turned to either's heading, each
with its axes cycled; exponents: the fit's and SHAPE_CANDIDATES. The REFINED smallest are then
refined with centre and scales free (the least volume holding every vertex, by SLSQP), with
the smallest upright one, and the smallest of all wins, scaled to hold every vertex, unless an
upright one is within UPRIGHT_PREFERENCE of it.
"""

from __future__ import annotations

import numpy as np

from semsafe.geometry.shapes.superquadric import EPSILON_MIN, Superquadric

UPRIGHT_PREFERENCE = 1.2
"""An upright candidate wins unless another is smaller by more than this factor: a tilted
envelope's columns and rings are up to twice its exact regions, an upright one's 1.05."""
REFINED = 3
"""The smallest candidates refined with their scales free (``_refined``)."""
SHAPE_CANDIDATES = (
    (EPSILON_MIN, EPSILON_MIN),
    (EPSILON_MIN, 1.0),
    (1.0, EPSILON_MIN),
    (0.3, 0.3),
    (0.5, 1.0),
    (1.0, 1.0),
)
"""(eps1, eps2) tried besides the fit's own: a box, an upright and a lying cylinder, a rounded
box, a capsule-like and an ellipsoid."""


def _upright(rotation: np.ndarray) -> np.ndarray:
    """The z-up frame turned to the heading of ``rotation``'s most horizontal axis."""
    axis = rotation[:, int(np.argmin(np.abs(rotation[2])))]
    yaw = np.arctan2(axis[1], axis[0])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rotations(fitted: np.ndarray, vertices: np.ndarray) -> list[np.ndarray]:
    centred = vertices - vertices.mean(axis=0)
    principal = np.linalg.svd(centred, full_matrices=False)[2].T
    if np.linalg.det(principal) < 0:
        principal[:, 2] = -principal[:, 2]
    bases = [fitted, principal, _upright(fitted), _upright(principal)]
    return [base[:, [(i + k) % 3 for i in range(3)]] for base in bases for k in range(3)]


def enclosing_superquadric(vertices: np.ndarray, fitted: Superquadric) -> Superquadric:
    """The smallest candidate superquadric holding every point of ``vertices`` (M, 3) (module
    doc); ``fitted`` is the part's own fit, whose rotation and exponents are candidates."""
    shapes = {tuple(np.round(fitted.epsilon, 6)), *SHAPE_CANDIDATES}
    candidates = []
    for rotation in _rotations(fitted.rotation, vertices):
        local = vertices @ rotation
        lo, hi = local.min(axis=0), local.max(axis=0)
        centre = rotation @ ((lo + hi) / 2.0)
        half = np.maximum((hi - lo) / 2.0, 1e-9 * float(np.max(hi - lo)) + 1e-300)
        for eps in shapes:
            candidates.append(_holding(Superquadric(centre, rotation, half, np.array(eps)), vertices))
    candidates.sort(key=lambda sq: sq.volume())
    upright = [sq for sq in candidates if _is_upright(sq)]
    refined = [_holding(_refined(sq, vertices), vertices) for sq in candidates[:REFINED] + upright[:1]]
    best = min(candidates[:1] + refined, key=lambda sq: sq.volume())
    best_upright = min((sq for sq in refined + upright[:1] if _is_upright(sq)), key=lambda sq: sq.volume())
    return best_upright if best_upright.volume() <= UPRIGHT_PREFERENCE * best.volume() else best


def _is_upright(sq: Superquadric) -> bool:
    """Whether one of ``sq``'s axes is vertical (its regions are then prisms of its own
    cross-section, ``world.envelope_regions``)."""
    return bool(np.abs(sq.rotation[2]).max() > 1.0 - 1e-9)


def _holding(sq: Superquadric, vertices: np.ndarray) -> Superquadric:
    """``sq`` scaled about its centre by the largest gauge of ``vertices``: it holds them all."""
    t = float(sq.gauge(vertices)[0].max()) * (1.0 + 1e-9)
    return Superquadric(sq.center, sq.rotation, sq.scale * t, sq.epsilon)


def _refined(sq: Superquadric, vertices: np.ndarray) -> Superquadric:
    """``sq`` with centre and scales moved to the least volume that keeps every vertex inside
    (SLSQP from ``sq``; its rotation and exponents fixed): the scales need not grow alike."""
    from scipy.optimize import minimize

    size = float(sq.scale.max())

    def shape(x: np.ndarray) -> Superquadric:
        return Superquadric(sq.center + size * x[:3], sq.rotation, sq.scale * np.exp(x[3:]), sq.epsilon)

    result = minimize(
        lambda x: float(np.sum(x[3:])),
        np.zeros(6),
        jac=lambda x: np.r_[np.zeros(3), np.ones(3)],
        method="SLSQP",
        constraints=[{"type": "ineq", "fun": lambda x: 1.0 - shape(x).gauge(vertices)[0]}],
        options={"maxiter": 30},
    )
    return shape(result.x) if np.all(np.isfinite(result.x)) else sq
