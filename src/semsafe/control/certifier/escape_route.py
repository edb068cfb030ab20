"""EscapeRoute: the way out for a held object inside forbidden regions.

Recovery from an unsafe state (``SafetyFilter``) needs a direction. Each violated region's
own gradient points to its nearest exit, but in a cluttered scene that exit can lie inside
the next region (still safe, so its rows are hard): following it walks the held object into
a wall and it stays there. The route looks at all of them at once, on a horizontal grid of
translations t of the held object (all its spheres moved together, ``STEP`` apart, up to
``REACH`` each way; regions extruded along z are left sideways). A cell is

* blocked if a sphere moved there is inside a superquadric envelope (forbidden region or
  obstacle) it is not inside now, or if the arm cannot reach it: the held object's centre
  lies farther from the shoulder (the second joint's anchor) than it can get (its largest
  distance over ``REACH_SAMPLES`` random configurations) less ``REACH_MARGIN``, and farther
  than now; on a monotone search, also if a sphere is deeper there (a smaller gauge F) in an
  envelope it is inside now;
* free if every sphere is outside every envelope;
* passable otherwise (inside only envelopes it is inside now).

A breadth-first search over 8-connected passable cells from t = 0 finds the nearest free cell
(``_nearest_free``); failing that, straight up is tried (to the top of a column that ends).
The way found is the route, a path of the held object's centre in the world. Moving along it
enters no new region, so it can be followed with every other row hard. Failing both, there is
no route (``Recovery`` then falls back on the regions' own gradients).

Monotone first, from near the surface. Inside an envelope the filter knows only the envelope,
not where within it the region itself lies. A sphere whose centre is within its envelope's
growth (its radius plus the filter's margin) of the envelope's surface may be outside the
region: in the margin, or in the gap between a boxy envelope's corner and its region's rounded
edge. A way that goes deeper may then cross the region on its way out (random_18626 of the
static campaign: 0.62 mm into a region the cup started 0.47 mm outside of). So when every
sphere inside an envelope is that shallow (its depth estimated as (1 - F) / ||grad F||, at least
the distance to the surface, F being convex), the search is run first with the monotone rule, a
way that goes no deeper into any of them (``monotone``), and ``Recovery`` holds the violated rows
at "no deeper" along it. Deeper in, the held object is inside the region anyway and the
shortest way out is taken, across the region if need be (a monotone way there can be much
longer: up to 2.4 s instead of 0.6 s to safe in ``benchmarks/recovery.py``).

Cost: one compiled search that classifies a cell when it first reaches it, and stops at the
nearest free cell (a cell's gauges skip the rows whose envelope the held object cannot reach by
the grid's translations, and stop at the first new envelope): a median of 0.5 ms (at most
1.2 ms) for a layer of 3,721 cells on the 330 unsafe starts of ``benchmarks/recovery.py``,
which prints it (1.7 and 4.5 ms on 110 of them when every cell was classified first), once per
recovery, not per step.
"""

from __future__ import annotations

import math

import numpy as np

from semsafe.compiled import kernel
from semsafe.control.barriers.constraint_set import ConstraintSet
from semsafe.control.barriers.envelope import EnvelopeBarriers
from semsafe.geometry.shapes.superquadric import PACKED_WIDTH, gauge_point
from semsafe.robots.kinematics import Kinematics, KinematicsState

STEP = 0.015
"""Grid spacing of the tested translations [m]."""
REACH = 0.45
"""Largest translation tested along x or y [m] (and straight up)."""
REACH_SAMPLES = 256
"""Random configurations that estimate how far the held object's centre reaches."""
_REACH: dict[tuple, tuple[Kinematics, float]] = {}
"""(id of the kinematics, held spheres) -> (the kinematics, its ``EscapeRoute.reach``)."""
REACH_MARGIN = 0.03
"""[m] Cells within this of the estimated reach are blocked: the arm is stretched out there."""
LOOKAHEAD = 3
"""Cells ahead of the nearest path cell that the held object is steered to."""
GRADIENT_STEP = 1e-4
"""[m] Central differences' step for a gauge's gradient (``EscapeRoute._near_surface``)."""

_BLOCKED, _PASSABLE, _FREE = 0, 1, 2


@kernel
def shifted_gauges(points, point_idx, packed, shifts):
    """Gauge F (C, K) of K (point, superquadric) pairs, every point moved by each of C shifts.

    Row k pairs point ``point_idx[k]`` of ``points`` (P, 3) [m] with packed superquadric k;
    ``shifts`` (C, 3) [m] are translations of all points together (a held object moved).
    """
    c_count, k_count = shifts.shape[0], point_idx.size
    f = np.empty((c_count, k_count))
    for c in range(c_count):
        for r in range(k_count):
            s = point_idx[r]
            f[c, r] = gauge_point(
                points[s, 0] + shifts[c, 0],
                points[s, 1] + shifts[c, 1],
                points[s, 2] + shifts[c, 2],
                packed,
                r,
            )[0]
    return f


def _segment(dz: float) -> np.ndarray:
    """Vertical translations (k, 3) every ``STEP`` from 0 (excluded) up to ``dz`` [m]."""
    k = round(dz / STEP)
    return np.column_stack([np.zeros(k), np.zeros(k), STEP * np.arange(1, k + 1)])


@kernel
def _cell_class(points, idx, packed, floor, shift, centre, shoulder, reach):
    """Blocked, passable or free (module doc): the spheres ``points[idx]`` (P, 3) [m] and the
    held object's ``centre`` (3,) moved by ``shift`` (3,) [m], against the K rows' envelopes
    ``packed`` (K, PACKED_WIDTH), each row's sphere blocked where its gauge F < ``floor`` (K,)
    (``EscapeRoute._floor``: 1 for an envelope it is outside now); blocked too beyond ``reach``
    [m] of the ``shoulder`` (3,)."""
    d2 = 0.0
    for i in range(3):
        d = centre[i] + shift[i] - shoulder[i]
        d2 += d * d
    if math.sqrt(d2) > reach:
        return _BLOCKED
    cls = _FREE
    for r in range(idx.size):
        s = idx[r]
        x, y, z = points[s, 0] + shift[0], points[s, 1] + shift[1], points[s, 2] + shift[2]
        f = gauge_point(x, y, z, packed, r)[0]
        if f < floor[r]:
            return _BLOCKED
        if f < 1.0:
            cls = _PASSABLE
    return cls


@kernel
def _classes(points, idx, packed, floor, shifts, centre, shoulder, reach):
    """``_cell_class`` (C,) of every translation in ``shifts`` (C, 3) [m]."""
    out = np.empty(shifts.shape[0], np.int64)
    for c in range(shifts.shape[0]):
        out[c] = _cell_class(points, idx, packed, floor, shifts[c], centre, shoulder, reach)
    return out


@kernel
def _nearest_free(points, idx, packed, floor, grid, centre, shoulder, reach, start, width):
    """Cell indices of the shortest 8-connected path through passable cells from ``start`` to
    the nearest free cell of the row-major ``grid`` (width x width translations, (C, 3) [m]),
    or an empty array. A cell is classified (``_cell_class``, same arguments) when the search
    first reaches it: it stops at the nearest free cell, usually long before the last."""
    cell = (points, idx, packed, floor)
    classes = np.full(grid.shape[0], -1, np.int64)
    classes[start] = _cell_class(*cell, grid[start], centre, shoulder, reach)
    parent = np.full(grid.shape[0], -1, np.int64)
    queue = np.empty(grid.shape[0], np.int64)
    parent[start], queue[0] = start, start
    head, tail = 0, 1
    while head < tail:
        c = queue[head]
        head += 1
        if classes[c] == _FREE:
            length = 1
            k = c
            while k != start:
                k = parent[k]
                length += 1
            path = np.empty(length, np.int64)
            k = c
            for i in range(length - 1, -1, -1):
                path[i] = k
                k = parent[k]
            return path
        row, col = c // width, c % width
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                r2, c2 = row + dr, col + dc
                if (dr or dc) and 0 <= r2 < width and 0 <= c2 < width:
                    k = r2 * width + c2
                    if classes[k] < 0:  # first reached
                        classes[k] = _cell_class(*cell, grid[k], centre, shoulder, reach)
                    if parent[k] < 0 and classes[k] != _BLOCKED:
                        parent[k] = c
                        queue[tail] = k
                        tail += 1
    return np.empty(0, np.int64)


class EscapeRoute:
    """Plans and steers the held object's way out of the regions it is inside (module doc).

    Args:
        constraints: The filter's rows; the route tests the superquadric rows (semantic and
            environment) of the spheres that semantic rows use (the held object's).
        kinematics: The arm's kinematics, for its reach.
        margin: The margin [m] the envelopes were grown by besides the sphere's radius
            (``DiscreteMargin.cartesian``): with the radius, how deep a sphere may be in an
            envelope and still outside its region (module doc).
    """

    def __init__(self, constraints: ConstraintSet, kinematics: Kinematics, margin: float) -> None:
        kinds = [kind for _, kind in constraints.kind(EnvelopeBarriers)]
        held = {
            int(k.table.sphere[r]) for k in kinds for r, b in enumerate(k.barriers) if b.kind == "semantic"
        }
        self.held = np.array(sorted(held), dtype=np.int64)
        """Sphere indices of the held object."""
        rows = [(k, r) for k in kinds for r in np.flatnonzero(np.isin(k.table.sphere, self.held))]
        self._idx = np.array([k.table.sphere[r] for k, r in rows], dtype=np.int64)
        self._packed = np.ascontiguousarray([k.table.params[r, :PACKED_WIDTH] for k, r in rows]).reshape(
            -1, PACKED_WIDTH
        )
        self._shallow = np.asarray(kinematics.radii, float)[self._idx] + margin
        """[m] Per row: the depth within which its sphere may be outside the region (module doc)."""
        envelopes = [k.envelopes[r] for k, r in rows]
        half_extent = np.array([np.abs(e.rotation) @ e.scale for e in envelopes]).reshape(-1, 3)
        centres = np.array([e.center for e in envelopes]).reshape(-1, 3)
        self._box = (centres - half_extent, centres + half_extent)  # world bounding boxes (K, 3)
        self.reach = self._reach(kinematics) if self.held.size else 0.0
        """The largest distance [m] of the held object's centre from the shoulder (estimated)."""
        half = round(REACH / STEP)
        self._width = 2 * half + 1
        offsets = STEP * np.arange(-half, half + 1)
        gx, gy = np.meshgrid(offsets, offsets, indexing="ij")
        self._grid = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
        self._start = half * self._width + half
        self.path: np.ndarray | None = None
        """The planned route (L, 3) [m]: the held object's centre at each cell, or None."""
        self._at = 0
        self._heading: np.ndarray | None = None
        self.monotone = False
        """Whether the planned route goes no deeper into any envelope it starts inside."""

    def warm_up(self) -> None:
        """Compile (or load) the route's kernels now, not at the first recovery (~1 s)."""
        rows = (np.zeros((1, 3)), np.zeros(1, np.int64), np.zeros((1, PACKED_WIDTH)), np.zeros(1))
        shifted_gauges(*rows[:3], np.zeros((1, 3)))
        reach = (np.zeros(3), np.ones(3), 1.0)
        _nearest_free(*rows, np.zeros((1, 3)), *reach, 0, 1)
        _classes(*rows, np.zeros((1, 3)), *reach)

    def plan(self, state: KinematicsState) -> bool:
        """Plan a route from ``state`` (module doc), monotone if one is; whether one was found."""
        self.path, self._at, self._heading, self.monotone = None, 0, None, False
        if self._idx.size == 0:
            return False
        p = np.ascontiguousarray(state.p_spheres, float)
        gauges = shifted_gauges(p, self._idx, self._packed, np.zeros((1, 3)))[0]
        if not (gauges < 1.0).any():
            return False
        reach = (
            self.centre(state),
            state.p_joints[1],
            max(self.reach - REACH_MARGIN, self._from_shoulder(state)),
        )
        for monotone in (True, False) if self._near_surface(p, gauges) else (False,):
            shifts = self._search(p, self._floor(gauges, monotone), reach)
            if shifts is not None:
                self.monotone = monotone
                return self._take(state, shifts)
        return False

    def _near_surface(self, p: np.ndarray, gauges: np.ndarray) -> bool:
        """Whether every sphere inside an envelope is within its ``_shallow`` depth of the
        surface, the depth estimated as (1 - F) / ||grad F|| (module doc), from the gauges now
        ``gauges`` (K,) at the sphere positions p (S, 3) [m]."""
        inside = np.flatnonzero(gauges < 1.0)
        shifts = np.vstack([GRADIENT_STEP * np.eye(3), -GRADIENT_STEP * np.eye(3)])
        f = shifted_gauges(p, self._idx[inside], self._packed[inside], shifts)
        grad = np.linalg.norm(f[:3] - f[3:], axis=0) / (2.0 * GRADIENT_STEP)
        return bool(np.all(1.0 - gauges[inside] <= self._shallow[inside] * grad))

    @staticmethod
    def _floor(gauges: np.ndarray, monotone: bool) -> np.ndarray:
        """The least gauge (K,) each row's sphere may have in a passable cell, from its gauge
        now ``gauges`` (K,): 1 outside the envelope (never entered), inside it the gauge now
        (``monotone``: no deeper) or 0 (any depth)."""
        return np.where(gauges < 1.0, gauges if monotone else 0.0, 1.0)

    def _search(self, p: np.ndarray, floor: np.ndarray, reach: tuple) -> np.ndarray | None:
        """The held object's shifts (L, 3) [m] to the nearest free cell, or straight up to the
        top of a column that ends, through cells above ``floor`` (``_floor``); None if neither."""
        path = _nearest_free(*self._rows(p, floor, self._grid), self._grid, *reach, self._start, self._width)
        if path.size:
            return self._grid[path[1:]]
        up = _segment(REACH)
        cells = _classes(*self._rows(p, floor, up), up, *reach)
        stop = np.flatnonzero(cells != _PASSABLE)
        if stop.size and cells[stop[0]] == _FREE:
            return up[: stop[0] + 1]
        return None

    def _rows(self, p: np.ndarray, floor: np.ndarray, shifts: np.ndarray) -> tuple:
        """(sphere positions p (S, 3), and of the rows the spheres may enter under ``shifts``
        (``_may_enter``): their spheres, envelopes and ``floor``), as ``_cell_class`` takes
        them."""
        near = self._may_enter(p, shifts)
        return p, self._idx[near], self._packed[near], floor[near]

    def _take(self, state: KinematicsState, shifts: np.ndarray) -> bool:
        """Keep the route through ``shifts`` (L, 3) of the held object's centre."""
        self.path = self.centre(state) + np.vstack([np.zeros((1, 3)), shifts])
        return True

    def _may_enter(self, p: np.ndarray, shifts: np.ndarray) -> np.ndarray:
        """Mask (K,) of the rows whose envelope's bounding box the row's sphere can enter under
        some of ``shifts`` (C, 3): the others cannot change a cell, and are not evaluated."""
        lo, hi = p[self._idx] + shifts.min(axis=0), p[self._idx] + shifts.max(axis=0)
        return np.all((lo <= self._box[1]) & (hi >= self._box[0]), axis=1)

    def direction(self, state: KinematicsState) -> np.ndarray | None:
        """Unit direction (3,) to steer the held object's centre along the planned route: to
        the cell ``LOOKAHEAD`` past the path cell nearest to it (never going back), or on at the
        end of the path the last heading; None without a route."""
        if self.path is None:
            return None
        c = self.centre(state)
        ahead = self.path[self._at :]
        self._at += int(np.argmin(np.linalg.norm(ahead - c, axis=1)))
        d = self.path[min(self._at + LOOKAHEAD, len(self.path) - 1)] - c
        norm = float(np.linalg.norm(d))
        if norm > 1e-6:
            self._heading = d / norm
        return self._heading

    def remaining(self, state: KinematicsState) -> float:
        """Length [m] of the route still ahead of the held object's centre (inf without one)."""
        if self.path is None:
            return float("inf")
        gap = float(np.linalg.norm(self.path[self._at] - self.centre(state)))
        return gap + STEP * (len(self.path) - 1 - self._at)

    def _reach(self, kinematics: Kinematics) -> float:
        """``reach`` of these kinematics, estimated once per model (a live map's swaps reuse it)."""
        key = (id(kinematics), tuple(self.held.tolist()))
        known = _REACH.get(key)
        if known is None or known[0] is not kinematics:
            spec = kinematics.spec
            samples = np.random.default_rng(0).uniform(
                spec.q_min, spec.q_max, (REACH_SAMPLES, spec.q_min.size)
            )
            reach = max((self._from_shoulder(kinematics.compute(q)) for q in samples), default=0.0)
            known = _REACH[key] = (kinematics, reach)
        return known[1]

    def _from_shoulder(self, state: KinematicsState) -> float:
        """Distance [m] of the held object's centre from the second joint's anchor."""
        return float(np.linalg.norm(self.centre(state) - state.p_joints[1])) if self.held.size else 0.0

    def centre(self, state: KinematicsState) -> np.ndarray:
        """The held object's centre (3,) [m]: the mean of its sphere centres."""
        return state.p_spheres[self.held].mean(axis=0)

    def centre_jacobian(self, state: KinematicsState) -> np.ndarray:
        """d(centre)/dq (3, n)."""
        return state.J_spheres[self.held].mean(axis=0)
