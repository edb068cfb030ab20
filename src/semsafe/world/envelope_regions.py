"""Forbidden regions of fitted envelopes in closed form: the registry's rules on a superquadric.

A fitted envelope E (a convex superquadric) is a continuum of points, and each rule of the
registry (``world.relations``) acts on it as on a cloud, in the relation's frame:

- ``extrude`` and ``slab`` along axis k: every point is swept along k, so the region lies over
  P, the projection of E onto the plane normal to k, between ``slab_bounds`` of E's extent
  [lo, hi] along k. It is built as the prism P x [start, end] (for ``above``, the column over E
  from its lowest point up to z_top: beyond the exact sweep only by the part of [lo, hi] below
  E's own lower surface);
- ``grow`` along all three axes (``around``, ``near``; ``inside`` with 0): E with every scale
  grown by the margin, in its own shape, as the registry grows a primitive (a box-like E, both
  exponents up to BOX_LIKE, by the margin times 3^(eps/2), so that it holds its box grown by the
  margin as ``Superquadric.enclosing_box`` holds a box);
- ``grow`` along the horizontal axes (``beside``): the prism over P plus the yaw frame's square
  [-m, m]^2, over E's height [lo, hi] (the registry's box rule on E's points).

P is exact through E's support function (``support_function``): the lines
u_k . x = h_E(u_k) for ``DIRECTIONS`` unit directions u_k of the plane (every candidate axis
among them) circumscribe P by a polygon, and the prism's cross-section is the smallest-area
superellipse, among candidates aligned with E's axes and the frame's, that holds the polygon's
vertices. Both are convex, so the cross-section holds P: every point of the exact region lies
inside the region's superquadric. For an upright E (one axis along k) the cross-section is E's
own, and the prism is exact up to its rim (``PRISM_EPSILON``).
"""

from __future__ import annotations

import numpy as np
from scipy.special import gammaln

from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.geometry.shapes.support_function import contact, support
from semsafe.world.relations import MIN_REGION_THICKNESS, RelationParameters, frame_rotation, relation

DIRECTIONS = 1440
"""In-plane directions of the circumscribing polygon (0.25 degrees apart: the polygon lies within
about L * 0.001 of P, L its size, where no direction meets an edge's normal exactly)."""
PRISM_EPSILON = 0.05
"""Exponent of a prism's profile along its axis (flat ends). The superquadric rounds the rim
where side meets end; scaled by 2^(eps/2) (1.7 %) it holds the sharp prism."""
BOX_LIKE = 0.2
"""Exponents up to this make an envelope box-like (module doc)."""
COLUMN_SAVING = 0.9
"""A column is split into E and the prism beyond E's silhouette when that saves 10 % of volume."""
SECTION_EXPONENTS = (0.05, 0.3, 0.6, 1.0, 1.5)
"""Cross-section exponents tried besides the shadow's own: a box-like projection (a polygon),
the rounded rectangles and octagons a square adds (``beside``), an ellipse, a diamond."""


def envelope_region(
    envelope: Superquadric, relation_name: str, params: RelationParameters | None = None
) -> list[Superquadric]:
    """The parts of the forbidden region of ``relation_name`` to ``envelope`` (module doc): none
    when it is empty (``under`` an envelope resting on the table), two for a column that is
    clearly smaller as E plus the prism beyond E's silhouette (COLUMN_SAVING)."""
    rel = relation(relation_name)
    p = params or RelationParameters()
    margin = p.value(rel)
    if rel.rule == "grow" and rel.axes == (0, 1, 2):
        sharp = float(envelope.epsilon.max())
        growth = margin * (Superquadric.box_enclosure_scale(sharp) if sharp <= BOX_LIKE else 1.0)
        return [Superquadric(envelope.center, envelope.rotation, envelope.scale + growth, envelope.epsilon)]
    frame = frame_rotation(envelope.rotation, rel.frame)
    if rel.rule == "grow":  # the horizontal axes: beside
        section = _Section(envelope, frame, 2, square=margin)
        return [section.prism(*_extent(envelope, frame[:, 2]))]
    (axis,) = rel.axes
    lo, hi = _extent(envelope, frame[:, axis])
    start, end = p.slab_bounds(rel, lo, hi)
    if end - start < MIN_REGION_THICKNESS:
        return []
    section = _Section(envelope, frame, axis)
    whole = section.prism(start, end)
    if rel.rule != "extrude":
        return [whole]
    # Where E's silhouette lies (the contact points of the planes along the axis), E itself
    # holds the sweep on E's near side: a point there lies between a point of E and E's far
    # surface over it, which is no nearer than the silhouette (concave over P).
    rim = contact(envelope, section.directions) @ section.axis
    if rel.side > 0:
        cut, near = section.prism(float(rim.min()), end), (float(rim.min()) - lo) / (hi - lo)
    else:
        cut, near = section.prism(start, float(rim.max())), (hi - float(rim.max())) / (hi - lo)
    # the union's volume, E's share beyond the rim estimated by its extent there (a choice only:
    # both hold the region)
    if near * envelope.volume() + cut.volume() < COLUMN_SAVING * whole.volume():
        return [envelope, cut]
    return [whole]


def _extent(sq: Superquadric, axis: np.ndarray) -> tuple[float, float]:
    """(lo, hi) [m] of ``sq`` along the unit vector ``axis``."""
    h = support(sq, np.stack([-axis, axis]))
    return -float(h[0]), float(h[1])


class _Section:
    """The cross-section of the prisms of ``sq`` along ``frame[:, axis]`` (module doc), with the
    frame's square of half side ``square`` [m] added in the plane."""

    def __init__(self, sq: Superquadric, frame: np.ndarray, axis: int, square: float = 0.0) -> None:
        self.axis = frame[:, axis]
        self.plane = frame[:, [i for i in range(3) if i != axis]]  # (3, 2): the plane's frame axes
        candidates = _candidate_axes(sq, self.axis, self.plane)
        angles = np.concatenate(
            [np.linspace(0.0, 2 * np.pi, DIRECTIONS, endpoint=False)]
            + [np.arctan2(c[1], c[0]) + np.arange(4) * np.pi / 2 for c, _ in candidates]
        )
        angles = np.sort(np.mod(angles, 2 * np.pi))
        angles = angles[np.diff(angles, append=angles[0] + 2 * np.pi) > 1e-6]  # parallel lines never meet
        u2 = np.column_stack([np.cos(angles), np.sin(angles)])  # in the plane's frame
        self.directions = u2 @ self.plane.T
        h = support(sq, self.directions) + square * np.abs(u2).sum(axis=1)
        vertices = _polygon_vertices(u2, h)
        self.centre, self.axes, self.half, _, self.eps = min(
            (_superellipse(vertices, c, e) for c, e in candidates), key=lambda s: s[3]
        )

    def prism(self, start: float, end: float) -> Superquadric:
        """The prism over the section from ``start`` to ``end`` [m] along the axis."""
        grow = 2.0 ** (PRISM_EPSILON / 2.0)
        rotation = np.column_stack([self.plane @ self.axes[:, 0], self.plane @ self.axes[:, 1], self.axis])
        if np.linalg.det(rotation) < 0:
            rotation[:, 1] = -rotation[:, 1]
        centre = self.plane @ self.centre + self.axis * (start + end) / 2.0
        scale = np.array([self.half[0] * grow, self.half[1] * grow, (end - start) / 2.0 * grow])
        return Superquadric(centre, rotation, scale, np.array([PRISM_EPSILON, self.eps]))


def _candidate_axes(sq: Superquadric, k: np.ndarray, plane: np.ndarray) -> list[tuple[np.ndarray, float]]:
    """(first axis (2,) in the plane's frame, exponent) of the cross-sections to try: E's axes as
    the plane sees them, and the frame's own, each with the exponent of E's shadow along an axis
    near k (eps2 across local z, eps1 across x or y) and SECTION_EXPONENTS."""
    own = []
    for i in range(3):
        first = plane.T @ sq.rotation[:, (i + 1) % 3]
        if np.linalg.norm(first) > 1e-6:
            own.append(first / np.linalg.norm(first))
    shadow = [float(sq.epsilon[1] if abs(sq.rotation[:, 2] @ k) > 0.5 else sq.epsilon[0])]
    exponents = sorted({*shadow, *SECTION_EXPONENTS})
    return [(a, e) for a in [*own, np.array([1.0, 0.0])] for e in exponents]


def _polygon_vertices(u: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Vertices (K, 2) of the polygon {x : u_k . x <= h_k} for unit directions u (K, 2) in
    increasing angle: where consecutive lines meet."""
    u_next, h_next = np.roll(u, -1, axis=0), np.roll(h, -1)
    det = u[:, 0] * u_next[:, 1] - u[:, 1] * u_next[:, 0]
    x = (h * u_next[:, 1] - h_next * u[:, 1]) / det
    y = (u[:, 0] * h_next - u_next[:, 0] * h) / det
    return np.column_stack([x, y])


def _superellipse(
    vertices: np.ndarray, first: np.ndarray, eps: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
    """(centre (2,), axes (2, 2) columns, half-axes (2,), area, eps) of the superellipse
    |x1 / b1|^(2/eps) + |x2 / b2|^(2/eps) <= 1 with first axis ``first`` that holds every vertex:
    centred on their bounds in its axes, the half-axes those bounds scaled by the largest gauge."""
    axes = np.column_stack([first, [-first[1], first[0]]])
    local = vertices @ axes
    lo, hi = local.min(axis=0), local.max(axis=0)
    centre_local = (lo + hi) / 2.0
    half = np.maximum((hi - lo) / 2.0, MIN_REGION_THICKNESS / 2.0)
    x = np.abs(local - centre_local) / half
    m = x.max(axis=1)
    gauge = m * np.sum((x / m[:, None]) ** (2.0 / eps), axis=1) ** (eps / 2.0)
    half = half * max(1.0, float(gauge.max()))
    area = 4.0 * float(np.prod(half)) * np.exp(2.0 * gammaln(1.0 + eps / 2.0) - gammaln(1.0 + eps))
    return axes @ centre_local, axes, half, area, eps
