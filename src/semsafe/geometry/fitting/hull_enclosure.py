"""The smallest of a few candidate superquadrics that hold a convex hull.

The envelope over an object's unseen space must hold a convex polytope, the hull of its points
and of the far ends of its unseen space (``cloud_envelope``): a box-like wedge behind a box, a
sphere with a tail. A least-squares fit to the hull's surface rounds its corners and then has to
grow on every side. Instead, each candidate fixes a rotation R and exponents, takes the hull's
bounding box in R as centre c and half extents a, and scales a about c by the smallest t that
holds every vertex: the gauge is homogeneous, so t = max over vertices of F(v; c, R, a, eps).
A convex superquadric that holds the vertices holds the hull. Rotations tried: the part's own
fit, the hull's principal axes, and the frames upright (z up) turned to either's heading, each
with its axes cycled; exponents: the fit's and SHAPE_CANDIDATES. The smallest wins, unless an
upright one is within UPRIGHT_PREFERENCE of it. (Refining the best few with centre and scales
free, by SLSQP, took a single-view median volume from 3.43 to 3.34 times the solid's at a
fifth of a map's fit time: not kept.)
"""

from __future__ import annotations

import numpy as np

from semsafe.geometry.shapes.superquadric import EPSILON_MIN, Superquadric

UPRIGHT_PREFERENCE = 1.2
"""An upright candidate wins unless another is smaller by more than this factor: a tilted
envelope's columns and rings are up to twice its exact regions, an upright one's 1.05."""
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
    for k, rotation in enumerate(_rotations(fitted.rotation, vertices)):
        local = vertices @ rotation
        lo, hi = local.min(axis=0), local.max(axis=0)
        centre = rotation @ ((lo + hi) / 2.0)
        half = np.maximum((hi - lo) / 2.0, 1e-9 * float(np.max(hi - lo)) + 1e-300)
        for eps in shapes:
            if eps[0] == eps[1] and k % 3:  # equal exponents: cycling the axes changes nothing
                continue
            candidates.append(_scaled_to_hold(Superquadric(centre, rotation, half, np.array(eps)), vertices))
    best = min(candidates, key=lambda sq: sq.volume())
    best_upright = min((sq for sq in candidates if _is_upright(sq)), key=lambda sq: sq.volume())
    return best_upright if best_upright.volume() <= UPRIGHT_PREFERENCE * best.volume() else best


def enclosing_grown_hull(points: np.ndarray, fitted: Superquadric, grow: float) -> Superquadric | None:
    """``enclosing_superquadric`` of the convex hull of ``points`` (M, 3) with its vertices moved
    out from their centre by ``grow`` [m]: past a face seen edge-on, and where two parts of a
    union meet, the outermost points stop up to a point spacing short of the true edge. None
    when the points span no volume (flat, or too few)."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        vertices = points[ConvexHull(points).vertices]
    except QhullError:
        return None
    out = vertices - vertices.mean(axis=0)
    out /= np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-12)
    return enclosing_superquadric(vertices + grow * out, fitted)


def _is_upright(sq: Superquadric) -> bool:
    """Whether one of ``sq``'s axes is vertical (its regions are then prisms of its own
    cross-section, ``world.envelope_regions``)."""
    return bool(np.abs(sq.rotation[2]).max() > 1.0 - 1e-9)


def _scaled_to_hold(sq: Superquadric, vertices: np.ndarray) -> Superquadric:
    """``sq`` scaled about its centre by the largest gauge of ``vertices``: it holds them all."""
    t = float(sq.gauge(vertices)[0].max()) * (1.0 + 1e-9)
    return Superquadric(sq.center, sq.rotation, sq.scale * t, sq.epsilon)
