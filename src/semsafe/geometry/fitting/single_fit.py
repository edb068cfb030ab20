"""Fitting one superquadric to a point cloud, and its conservative envelope.

Fit. Parameters x = (centre c (3), rotation vector (3), log scales (3), eps1, eps2). The
residual of point p is the first-order (Taubin) distance to the surface,

    d(p) = (F(p) - 1) / ||grad F(p)||,

with F the gauge (``superquadric``): exact for spheres and close to the Euclidean distance
near the surface (the radial distance along rays from the centre is badly amplified near a
flat shape's rim); inside, it is capped by the distance along the nearest local axis
(``taubin_distances``). It is minimised with a compiled robust (soft-L1), bounded
Levenberg-Marquardt (``fitting.least_squares``) on a seeded subsample of at most
``max_fit_points``. Starts: z along each of the three principal axes, each with square and
round cross-sections and profiles (12); each is screened for SCREEN_ITERATIONS with a cheap
Jacobian and scored by its data cost on the whole subsample; the REFINED_STARTS best are
refined with the exact Jacobian, and the best data cost wins (within TIE_TOLERANCE, the
smallest shape: an extent the points leave open is settled by the size prior). Then the
switched twins of the result (EMS's equivalent parametrisations: a cross-section turned 45
degrees, rounded square <-> rounded diamond) are tried and kept when they fit clearly better.
Exponents: the search takes EPS_BOUNDS; a fit at its upper bound is refined up to EPS_FULL (2,
EMS's range) where the data supports it (``_full_exponents``). No full axis is longer than
1 + AXIS_SLACK times the cloud's diameter.
A thin cloud (shortest extent below THIN_RATIO of the middle one) is fitted as a plate: z along
its thin axis, flat faces (the residual is the distance to a prism, ``plate_distance``; the
plate is stored with eps1 = PLATE_EPS1), no twins: at sensor noise comparable to its thickness
the profile across it is unobservable, and inside a thin superquadric Taubin distances measure
to the rim, not to the faces. Three extra residuals SIZE_PRIOR * a_i form a weak size
prior: where a partial view leaves an extent unseen (the back of a box), the smallest shape
consistent with the points wins instead of an arbitrary larger one. Deterministic for a seed.

Inliers. Isolated points (``sparse_outliers``: statistical outlier removal on k-nearest-
neighbour distances) are left out of the fit. After the fit, sigma is the robust (MAD) spread
of the remaining residuals, and a point is an inlier when it lies inside the noise band,
d <= offset + BAND_SIGMAS * sigma, where offset >= 0 is the median residual of its 8 nearest
neighbours: the band follows a handle, a knob or a corner that the superquadric cannot
follow, while a stray point near the surface (sensor outlier, Gaussian tail), whose neighbours
lie on the fit, is dropped. When the rule would drop more than MAX_DROPPED_FRACTION of the
non-isolated points, the fit does not follow the cloud (a shape outside the family, a poor
split of a union) and every non-isolated point is an inlier.

Envelope (the documented inflation rule). The envelope must hold the object, that is the
surface the points measure, not every sample of the sensor noise around it (holding the 3
sigma tail costs 3 sigma on every side).
Each inlier is therefore replaced by its surface estimate, moved along the fit's normal to
the residual ``offset + MARGIN_SIGMAS * sigma`` (its neighbourhood's median residual, which
averages the noise, plus a margin for the fit's own error on unseen sides), and every scale of
the fitted surface, its sharp edges kept sharp (``_sharpened``: exponents up to SHARP_EPS
become EPSILON_MIN), grows by the smallest delta >= 0 that puts all those estimates inside
(bracketed, then bisected: the gauge of every point decreases as the scales grow). Raw
inliers of the noise tail may stay outside by up to (BAND_SIGMAS - MARGIN_SIGMAS) sigma;
``coverage`` reports the fraction inside. A constructed cloud (``measured=False``: a
relation's extrusion) has no noise: every one of its points is inside. The volume overhead is
V(envelope) / V(fit) - 1; ``benchmarks/superquadric_fit.py`` measures both against the true
surface (its figures: ``docs/benchmarks/superquadric_fit.md``).

Degenerate clouds: fewer than 11 points, non-finite values or collinear points raise
``PointCloudError``; a coplanar cloud (a sheet of paper) gets a documented thin box: the
bounding box in its principal axes with a thickness of ``min_thickness``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from semsafe.exceptions import InvalidInputError, PointCloudError
from semsafe.geometry.fitting.cloud_units import CloudUnits
from semsafe.geometry.fitting.least_squares import (
    N_PARAMS,
    distances,
    residuals,
    soft_l1_cost,
    solve,
)
from semsafe.geometry.fitting.plate_distance import PLATE_EPS1, plate_normals
from semsafe.geometry.fitting.residuals import packed_from_parameters
from semsafe.geometry.shapes.superquadric import EPSILON_MAX, EPSILON_MIN, Superquadric, gauge_rows

EPS_BOUNDS = (0.05, 1.9)
"""Exponents the fit's search takes; up to EPS_FULL only where the data supports it
(``_full_exponents``)."""
EPS_FULL = 2.0
"""The largest exponent, as in EMS: a square cross-section's twin (a diamond) is exact only at 2."""
AXIS_SLACK = 0.1
"""No fitted full axis 2 a_i is longer than 1 + AXIS_SLACK times the cloud's diameter, and none
fitted with an exponent over the search's bound longer than that times the cloud's extent along
it plus twice the noise band (``_full_exponents``): slack for noise and for a pointed end's
sparse samples."""
SCREEN_ITERATIONS = 5
REFINED_STARTS = 2
REFINE_ITERATIONS = 30
BAND_SIGMAS = 3.0
MAX_DROPPED_FRACTION = 0.02
MARGIN_SIGMAS = 1.0
TIE_TOLERANCE = 0.1
THIN_RATIO = 0.2
SHARP_EPS = 0.1
MAX_FIT_POINTS = 300
"""Points of the seeded subsample a fit is solved on."""
MIN_THICKNESS = 0.002
"""[m, in the fit's units 4 % of the cloud's RMS radius] Thickness of a coplanar cloud's box."""
NEIGHBOURS = 8
"""Nearest neighbours of a point for the outlier test and the inlier band's offset."""


@dataclass(frozen=True)
class SuperquadricFit:
    """A fitted superquadric and its conservative envelope.

    Attributes:
        fitted: The least-squares surface.
        envelope: The fitted surface inflated to contain every inlier.
        inliers: Mask (N,) of the points the envelope contains (see the module doc).
        isolated: Mask (N,) of the isolated points left out of the fit.
        rms: Root-mean-square (Taubin) residual of the inliers [m].
        sigma: Robust (MAD) spread of the residuals of the non-isolated points [m].
        coverage: Fraction of the inlier points inside the envelope (the envelope holds their
            surface estimates; points of the noise tail may lie outside, see the module doc).
        volume_overhead: V(envelope) / V(fitted) - 1.
        plate: Whether ``fitted`` is a plate (residuals by ``plate_distance``, module doc).
        viewpoints: Camera positions (C, 3) [m] a plate's points were seen from (C = 0: from
            every side).
    """

    fitted: Superquadric
    envelope: Superquadric
    inliers: np.ndarray
    isolated: np.ndarray
    rms: float
    sigma: float
    coverage: float
    volume_overhead: float
    plate: bool = False
    viewpoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    @property
    def parameters(self) -> np.ndarray:
        """The fitted surface as the fit's parameters x (11,) (module doc)."""
        from scipy.spatial.transform import Rotation

        sq = self.fitted
        return np.concatenate(
            [sq.center, Rotation.from_matrix(sq.rotation).as_rotvec(), np.log(sq.scale), sq.epsilon]
        )

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Residual distances (N,) [m] of ``points`` (N, 3) to the fitted surface, as the fit
        measured them (Taubin, or to the plate)."""
        return distances(
            self.parameters, np.ascontiguousarray(points, dtype=float), self.plate, self.viewpoints
        )


def principal_frame(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centre (3,), axes (3, 3) columns by decreasing variance, singular values (3,))."""
    centre = points.mean(axis=0)
    _, sv, vt = np.linalg.svd(points - centre, full_matrices=False)
    axes = vt.T
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return centre, axes, sv / np.sqrt(len(points))


def _starts(points: np.ndarray) -> tuple[list[np.ndarray], bool]:
    """Start parameters on the principal axes, and whether the cloud is thin (a plate): its
    shortest 5 ... 95 % extent below THIN_RATIO times the middle one."""
    from scipy.spatial.transform import Rotation

    centre, axes, _ = principal_frame(points)
    local = (points - centre) @ axes
    lo, hi = np.percentile(local, 1, axis=0), np.percentile(local, 99, axis=0)
    centre = centre + axes @ ((lo + hi) / 2)
    half = np.maximum((hi - lo) / 2, 1e-3)
    core_lo, core_hi = np.percentile(local, [5.0, 95.0], axis=0)  # a few strays do not count
    thin = bool(core_hi[2] - core_lo[2] < THIN_RATIO * (core_hi[1] - core_lo[1]))
    # z along each principal axis (the parametrisations a superquadric can switch between),
    # each with square and round cross-sections and profiles; a plate's z is its thin axis,
    # and its profile is flat.
    orders = [[0, 1, 2]] if thin else [[0, 1, 2], [1, 2, 0], [2, 0, 1]]
    profiles = (PLATE_EPS1,) if thin else (0.3, 1.0)
    rotvecs = Rotation.from_matrix(np.stack([axes[:, order] for order in orders])).as_rotvec()
    starts = [
        np.concatenate([centre, rv, np.log(half[order]), [e1, e2]])
        for order, rv in zip(orders, rotvecs, strict=True)
        for e1 in profiles
        for e2 in (0.3, 1.0)
    ]
    return starts, thin


def _switched_twins(x: np.ndarray) -> list[np.ndarray]:
    """The equivalent parametrisations of x (as in EMS), one per axis: the cross-section normal
    to that axis rotated 45 degrees, a rounded square <-> a rounded diamond, eps -> 2 - eps. The
    axes are first cycled so that the axis becomes z (eps1 and eps2 swap when it was x or y);
    the diagonal of |x/a|^(2/e) + |y/a|^(2/e) = 1 reaches a 2^((1 - e)/2), the new half-axes."""
    from scipy.spatial.transform import Rotation

    matrix = Rotation.from_rotvec(x[3:6]).as_matrix()
    orders = [[(axis + 1) % 3, (axis + 2) % 3, axis] for axis in range(3)]
    turned = Rotation.from_matrix(np.stack([matrix[:, o] for o in orders])) * Rotation.from_rotvec(
        [0.0, 0.0, np.pi / 4]
    )
    twins = []
    for axis, order, rv in zip(range(3), orders, turned.as_rotvec(), strict=True):
        scales = np.exp(x[6:9])[order]
        e1, e2 = (x[9], x[10]) if axis == 2 else (x[10], x[9])
        a = scales[:2].mean() * 2.0 ** ((1.0 - e2) / 2)
        eps = np.clip([e1, 2.0 - e2], *EPS_BOUNDS)
        twins.append(np.concatenate([x[:3], rv, np.log([a, a, scales[2]]), eps]))
    return twins


def checked_points(points: np.ndarray) -> np.ndarray:
    """``points`` as a float array (N, 3) a fit can take, or the fit's ``PointCloudError``."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise PointCloudError("", f"points must have shape (N, 3), got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise PointCloudError("", "points contain NaN or infinite values")
    if len(pts) < N_PARAMS:
        raise PointCloudError("", f"{len(pts)} points are fewer than the {N_PARAMS} superquadric parameters")
    return pts


def validate_viewpoints(viewpoints: np.ndarray | None) -> np.ndarray:
    if viewpoints is None:
        return np.zeros((0, 3))
    views = np.asarray(viewpoints, dtype=float)
    if views.ndim != 2 or views.shape[1] != 3 or not np.all(np.isfinite(views)):
        raise InvalidInputError(
            f"viewpoints must be finite camera positions of shape (C, 3), got {views.shape}"
        )
    return np.ascontiguousarray(views)


def _thin_box(points: np.ndarray, min_thickness: float) -> SuperquadricFit:
    centre, axes, _ = principal_frame(points)
    local = (points - centre) @ axes
    lo, hi = local.min(axis=0), local.max(axis=0)
    half = np.maximum((hi - lo) / 2, min_thickness / 2)
    centre = centre + axes @ ((lo + hi) / 2)
    box = Superquadric.enclosing_box(centre, axes, half)
    everything, nothing = np.ones(len(points), bool), np.zeros(len(points), bool)
    return SuperquadricFit(box, box, everything, nothing, 0.0, 0.0, 1.0, 0.0, plate=True)


def _best_fit(
    sample: np.ndarray,
    starts: list[np.ndarray],
    thin: bool,
    views: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    f_scale: float,
) -> np.ndarray:
    """Parameters (11,) fitted to ``sample`` (N, 3): every start screened briefly (cheap
    Jacobian, the first quarter of the sample) and scored on all of it, the best refined on all
    of it, then, unless the cloud is ``thin`` (a plate, seen from ``views``), its switched twins
    tried (``_switched_twins``). (Scored on the screening quarter alone, a start could win by
    fitting those few points well and the rest badly.)"""
    screen = sample[: max(N_PARAMS * 4, len(sample) // 4)]

    def screened(x0: np.ndarray) -> np.ndarray:
        return solve(
            x0, screen, lower, upper, f_scale, SCREEN_ITERATIONS, exact=False, plate=thin, viewpoints=views
        ).x

    def refined(x0: np.ndarray) -> np.ndarray:
        return solve(x0, sample, lower, upper, f_scale, REFINE_ITERATIONS, plate=thin, viewpoints=views).x

    def data_cost(x: np.ndarray) -> float:
        return soft_l1_cost(distances(x, sample, thin, views), f_scale)

    def total_cost(x: np.ndarray) -> float:
        return soft_l1_cost(residuals(x, sample, thin, views, True), f_scale)

    # Starts compete on the data; the size prior only breaks near-ties (an unseen extent).
    results = sorted((screened(x0) for x0 in starts), key=data_cost)
    # The runner-up is refined too unless it is the same solid (another start that converged
    # to the winner, perhaps in another parametrisation).
    finals = [refined(results[0])] + [
        refined(r) for r in results[1:REFINED_STARTS] if not _same_shape(r, results[0])
    ]
    costs = [data_cost(f) for f in finals]
    near_best = [f for f, c in zip(finals, costs, strict=True) if c <= (1.0 + TIE_TOLERANCE) * min(costs)]
    x = min(near_best, key=total_cost)
    if thin:
        return x
    # A cross-section stuck 45 degrees off (square vs diamond): its switched twin fits clearly
    # better (a near-tie is an unseen extent again, which the prior settles for x).
    twin = min((screened(t) for t in _switched_twins(x)), key=data_cost)
    if data_cost(twin) < (1.0 - TIE_TOLERANCE) * data_cost(x):
        twin = refined(twin)
        if data_cost(twin) < (1.0 - TIE_TOLERANCE) * data_cost(x):
            return twin
    return x


def _full_exponents(
    x: np.ndarray, sample: np.ndarray, views: np.ndarray, lower: np.ndarray, upper: np.ndarray, f_scale: float
) -> np.ndarray:
    """x, or x refined with exponents up to EPS_FULL, where x has one at the search's bound and
    the refined fit is no worse on ``sample`` (N, 3) and has no full axis 2 a_i longer than the
    sample's extent along it times 1 + AXIS_SLACK plus twice the noise band (BAND_SIGMAS sigma,
    its residuals' MAD spread). A cube's twin (its square cross-section as a diamond) is exact
    only at eps = 2; but a diamond at 2 also fits an L's two arms (a laptop seen from the front)
    as two of its edges, and then reaches past the L's extent by its fourth corner."""
    if x[9:].max() < EPS_BOUNDS[1] - 1e-9:
        return x
    full = upper.copy()
    full[9:] = EPS_FULL
    y = solve(x, sample, lower, full, f_scale, REFINE_ITERATIONS, viewpoints=views).x
    d = distances(y, sample, False, views)
    if soft_l1_cost(d, f_scale) > soft_l1_cost(distances(x, sample, False, views), f_scale):
        return x
    sq = _superquadric(y)
    extent = np.ptp((sample - sq.center) @ sq.rotation, axis=0)
    band = BAND_SIGMAS * robust_sigma(d)
    return y if bool(np.all(2.0 * sq.scale <= (1.0 + AXIS_SLACK) * extent + 2.0 * band)) else x


def _diameter(points: np.ndarray) -> float:
    """The largest distance between two of ``points`` (N, 3), over their convex hull's vertices."""
    from scipy.spatial import ConvexHull, QhullError
    from scipy.spatial.distance import pdist

    try:
        points = points[ConvexHull(points).vertices]
    except QhullError:
        pass
    return float(pdist(points).max())


def _same_shape(x: np.ndarray, y: np.ndarray, tolerance: float = 0.1) -> bool:
    """Whether parameters x and y (11,) describe about the same solid, whatever the axis order:
    sorted scales and volumes within ``tolerance`` (relative), centres within ``tolerance``
    times the largest scale."""
    scales_x, scales_y = np.sort(x[6:9]), np.sort(y[6:9])
    near = np.linalg.norm(x[:3] - y[:3]) < tolerance * np.exp(max(scales_x[-1], scales_y[-1]))
    volumes = [_superquadric(p).volume() for p in (x, y)]
    return bool(
        near
        and np.all(np.abs(scales_x - scales_y) < tolerance)
        and abs(volumes[0] - volumes[1]) < tolerance * max(volumes)
    )


def _superquadric(x: np.ndarray) -> Superquadric:
    """The superquadric of parameters x (11,)."""
    rotation = packed_from_parameters(x)[0, 3:12].reshape(3, 3)
    return Superquadric(x[:3], rotation, np.exp(x[6:9]), np.clip(x[9:], EPSILON_MIN, EPSILON_MAX))


def _sharpened(sq: Superquadric, plate: bool) -> Superquadric:
    """``sq`` with every exponent up to SHARP_EPS, and a plate's eps1 (which stands for 0,
    ``plate_distance``), set to EPSILON_MIN. Such an exponent is a flat face meeting another at
    a sharp edge (a box, a plate, a cylinder's rim), which the fit rounds off by 1 - 2^(-eps/2)
    of each extent at the corner (1.7 % at eps = 0.05, 3.4 % at 0.1: the true corners of a
    laptop's screen fell outside its envelope); the envelope keeps the edge sharp. It contains
    ``sq``: inside, every |x_i| <= 1, and |x_i|^(2 / eps) falls as eps falls."""
    eps = np.where(sq.epsilon <= SHARP_EPS, EPSILON_MIN, sq.epsilon)
    if plate:
        eps[0] = EPSILON_MIN
    return Superquadric(sq.center, sq.rotation, sq.scale, eps)


def nearest_neighbours(points: np.ndarray, k: int = NEIGHBOURS) -> tuple[np.ndarray, np.ndarray]:
    """Distances (N, k) [m] and indices (N, k) of every point's k nearest other points."""
    from scipy.spatial import cKDTree

    k = min(k, len(points) - 1)
    dist, idx = cKDTree(points).query(points, k + 1)
    return dist[:, 1:], idx[:, 1:]


def sparse_outliers(points: np.ndarray, k: int = NEIGHBOURS, n_sigma: float = 3.0) -> np.ndarray:
    """Mask of isolated points: mean distance to the k nearest neighbours above
    median + n_sigma * 1.4826 MAD of that distance (statistical outlier removal)."""
    if len(points) <= k:
        return np.zeros(len(points), dtype=bool)
    return _isolated(nearest_neighbours(points, k)[0], n_sigma)


def robust_sigma(values: np.ndarray) -> float:
    """The spread of ``values`` (N,) that a Gaussian's sigma would give: 1.4826 times their
    median absolute deviation (MAD), which outliers barely move."""
    return float(1.4826 * np.median(np.abs(values - np.median(values))))


def _isolated(knn_distances: np.ndarray, n_sigma: float = 3.0) -> np.ndarray:
    mean = knn_distances.mean(axis=1)
    med = np.median(mean)
    return mean > med + n_sigma * robust_sigma(mean) + 1e-12


def grown_to_contain(sq: Superquadric, points: np.ndarray, distances: np.ndarray) -> Superquadric:
    """``sq`` with every scale grown by the smallest delta [m] (to 1e-3 of the first guess)
    that puts all ``points`` inside; ``distances`` are their signed distances to ``sq``, whose
    maximum brackets delta from above once doubled until every point is inside."""
    # Growing the scales lowers every point's gauge, so a point inside at some delta is inside
    # at every larger one: only the points outside at the last lower bound can bound delta.
    outside = sq.gauge(points)[0] > 1.0
    candidates, distances = np.ascontiguousarray(points[outside]), distances[outside]
    if len(candidates) == 0:
        return sq
    centre, rot, eps = sq.center[None], sq.rotation[None], sq.epsilon[None]

    def still_outside(delta: float, pts: np.ndarray) -> np.ndarray:
        idx, zero = np.arange(len(pts)), np.zeros(len(pts), dtype=np.int64)
        return pts[gauge_rows(pts, centre, rot, sq.scale[None] + delta, eps, idx, zero)[0] > 1.0]

    hi = max(float(distances.max()), 1e-3 * float(sq.scale.max()))  # a floor in the shape's own size
    while len(still_outside(hi, candidates)):
        hi *= 2.0
    lo = 0.0
    for _ in range(10):
        mid = 0.5 * (lo + hi)
        out = still_outside(mid, candidates)
        if len(out):
            lo, candidates = mid, out
        else:
            hi = mid
    return Superquadric(sq.center, sq.rotation, sq.scale + hi, sq.epsilon)


def fit_superquadric(
    points: np.ndarray,
    seed: int = 0,
    max_fit_points: int = MAX_FIT_POINTS,
    min_thickness: float = MIN_THICKNESS,
    outliers: np.ndarray | None = None,
    measured: bool = True,
    viewpoints: np.ndarray | None = None,
    start: SuperquadricFit | None = None,
    neighbours: tuple[np.ndarray, np.ndarray] | None = None,
) -> SuperquadricFit:
    """Fit one superquadric to ``points`` (N, 3) and enclose it (see the module doc), in the
    fit's own units (``cloud_units``: scaling the points, viewpoints, ``start`` and
    ``min_thickness`` by s scales the result by s), in the points' units.

    ``outliers`` (N,) bool marks the isolated points when the caller already knows them (a
    union splits one filtered cloud); by default ``sparse_outliers`` finds them here.
    ``measured=False`` marks constructed points: every point that is not isolated is an inlier,
    without the noise-band rule. ``viewpoints`` (C, 3) are the camera positions the points
    were seen from, None when unknown or all round: a plate's face that no viewpoint sees is
    not fitted to the points (``plate_distance``). ``start`` is an earlier fit of about the
    same points (a union's part after its points were reassigned): the fit is refined from it
    alone, without the multi-start search, unless either is a plate. (A plate's search is only
    two starts, and refined from an earlier fit whose points reached over a seam, a laptop's
    screen kept twice its thickness.) ``neighbours`` are the points' nearest neighbours as
    ``nearest_neighbours`` gives them, when the caller has them. ``min_thickness`` is the
    thickness given a coplanar cloud (a sheet of paper: the one length it cannot tell).
    """
    pts = checked_points(points)
    views = validate_viewpoints(viewpoints)
    units = CloudUnits.of(pts)
    fit = fit_in_units(
        units.to_fit(pts),
        seed,
        max_fit_points,
        min_thickness * units.factor,
        outliers,
        measured,
        units.to_fit(views),
        None if start is None else units.fit_to_fit(start),
        None if neighbours is None else (neighbours[0] * units.factor, neighbours[1]),
    )
    return units.fit_to_cloud(fit)


def fit_in_units(
    pts: np.ndarray,
    seed: int,
    max_fit_points: int,
    min_thickness: float,
    outliers: np.ndarray | None,
    measured: bool,
    views: np.ndarray,
    start: SuperquadricFit | None,
    neighbours: tuple[np.ndarray, np.ndarray] | None,
) -> SuperquadricFit:
    """``fit_superquadric`` of checked points ``pts`` already in the fit's units (a union's
    parts, ``union_fit``), every length there too."""
    _, _, spread = principal_frame(pts)
    size = max(spread[0], 1e-12)
    if spread[1] < 1e-6 * size:
        raise PointCloudError("", "points are collinear: no superquadric encloses a line")
    if spread[2] < 1e-4 * size:
        return _thin_box(pts, min_thickness)
    knn_distances, knn = nearest_neighbours(pts) if neighbours is None else neighbours
    dense = ~(_isolated(knn_distances) if outliers is None else np.asarray(outliers, dtype=bool))
    rng = np.random.default_rng(seed)
    clean = pts[dense]
    sample = (
        clean
        if len(clean) <= max_fit_points
        else clean[rng.choice(len(clean), max_fit_points, replace=False)]
    )
    sample = np.ascontiguousarray(sample)
    starts, thin = _starts(sample)
    scale_m = float(np.percentile(np.abs(distances(starts[0], sample, thin, views)), 50)) + 1e-3
    lower = np.full(N_PARAMS, -np.inf)
    upper = np.full(N_PARAMS, np.inf)
    # Keep the solution near the cloud: a huge superquadric whose flat face passes through a
    # thin cloud would otherwise fit it with zero residual.
    lo_box, hi_box = sample.min(axis=0), sample.max(axis=0)
    diameter = float(np.linalg.norm(hi_box - lo_box))
    lower[:3], upper[:3] = lo_box - 0.25 * diameter, hi_box + 0.25 * diameter
    lower[6:9], upper[6:9] = np.log(1e-4), np.log(0.5 * (1.0 + AXIS_SLACK) * _diameter(sample))
    lower[9:], upper[9:] = EPS_BOUNDS
    f_scale = min(scale_m, 0.01)
    if start is not None and not start.plate and not thin:
        # the solver clips the start to the bounds
        x = solve(start.parameters, sample, lower, upper, f_scale, REFINE_ITERATIONS, viewpoints=views).x
    else:
        x = _best_fit(sample, starts, thin, views, lower, upper, f_scale)
    if not thin:
        x = _full_exponents(x, sample, views, lower, upper, f_scale)
    fitted = _superquadric(x)
    d = distances(x, pts, thin, views)
    sigma = robust_sigma(d[dense]) + 1e-6
    # The band follows the neighbourhood where it lies outside the fit (see the module doc).
    offset = np.maximum(np.median(np.where(dense, d, 0.0)[knn], axis=1), 0.0)
    inliers = dense & (d <= offset + BAND_SIGMAS * sigma)
    if not measured or np.sum(dense & ~inliers) > MAX_DROPPED_FRACTION * np.sum(dense):
        inliers = dense  # the fit does not follow the cloud: keep every point that is not isolated
    contained = pts[inliers]
    if measured:
        if thin:
            normal = plate_normals(x, contained, views)
        else:
            grad = fitted.gauge(contained)[1]
            normal = grad / np.maximum(np.linalg.norm(grad, axis=1), 1e-12)[:, None]
        target = offset + MARGIN_SIGMAS * sigma
        contained = contained - (d - target)[inliers][:, None] * normal
    envelope = grown_to_contain(
        _sharpened(fitted, thin), contained, target[inliers] if measured else d[inliers]
    )
    coverage = float(np.mean(envelope.gauge(pts[inliers])[0] <= 1.0 + 1e-12)) if inliers.any() else 1.0
    return SuperquadricFit(
        fitted=fitted,
        envelope=envelope,
        inliers=inliers,
        isolated=~dense,
        rms=float(np.sqrt(np.mean(d[inliers] ** 2))) if inliers.any() else 0.0,
        sigma=sigma,
        coverage=coverage,
        volume_overhead=envelope.volume() / fitted.volume() - 1.0,
        plate=thin,
        viewpoints=views,
    )
