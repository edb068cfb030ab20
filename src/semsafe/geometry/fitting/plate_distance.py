"""Signed distances to a plate: the residual of a thin cloud's fit (``fitting.single_fit``).

A plate is a prism, the slab |z| <= c of a superellipse cylinder, in local coordinates
l = R^T (p - c0) of x = (centre c0 (3), rotation vector (3), log scales (a, b, c), eps1, eps2):

    d(p) = max(|l_z| - c,  (F2(l) - 1) / ||grad F2(l)||),
    F2(l) = (|l_x / a|^(2/eps2) + |l_y / b|^(2/eps2))^(eps2/2),

the first term the distance to the faces, the second the first-order distance to the rim of
the outline (F2 its gauge, degree-one homogeneous: exact for circles and for rectangles). It is
the superquadric of eps1 -> 0 (``PLATE_EPS1`` stands in for 0 when the plate is stored as a
superquadric); eps1 itself does not enter.

Why not the Taubin distance of the superquadric: inside a thin superquadric the gauge is set
by the in-plane coordinates, so a point between the faces, where a plate's points lie when the
sensor noise is comparable to the thickness, gets the distance to the rim (centimetres), not to
the face. A fit then collapses the thickness, or moves the plate so that every point lies near
one face of a thick box. Here a point between the faces has residual |l_z| - c.

Seen faces. A face that no camera sees holds no measured point, and a slab that straddles the
one face seen fits that face's noise better than the face itself does (with |l_z| - c the
noise folds: the residual spread drops to 0.6 sigma at c = 0.8 sigma), so the plate collapses
onto the seen face and its back is lost. Given the camera positions, a face is seen when some
camera lies in front of its plane; when only one face is seen, a point is matched to that face
or the rim, never to the unseen face (d = max(z - c, rim) with z the height towards the seen
face; behind the unseen face, the distance to the rim's edge there, or to the seen face). Nor
to a stretch of rim that no camera sees (its outward normal faces away from every camera):
inside the plate near it, d = z - c, and behind the unseen face, d = c - z. The edges seen
then set the thickness, and the buried foot of a laptop's screen, whose back and bottom edge
no camera sees, does not claim the points of the base around it.
"""

from __future__ import annotations

import math

import numpy as np

from semsafe.compiled import kernel
from semsafe.geometry.fitting.residuals import fill_rotation_columns, packed_from_parameters

PLATE_EPS1 = 0.1
"""eps1 of the superquadric that stores a fitted plate: flat faces (2/eps1 = 20), square rim
edges rounded by under 4 % of the thickness."""


@kernel(inline="always")
def _faces_a_viewpoint(origin, nx, ny, nz, offset, viewpoints):
    """Whether some viewpoint v (C, 3) [m] lies more than ``offset`` [m] in front of ``origin``
    along the normal (nx, ny, nz): (v - origin) . n > offset (n of unit length when
    ``offset`` != 0)."""
    for v in range(viewpoints.shape[0]):
        dot = (
            (viewpoints[v, 0] - origin[0]) * nx
            + (viewpoints[v, 1] - origin[1]) * ny
            + (viewpoints[v, 2] - origin[2]) * nz
        )
        if dot > offset:
            return True
    return False


@kernel(inline="always")
def _rim(lx, ly, a, b, k):
    """First-order distance [m] to the outline F2 = 1 from the in-plane point (lx, ly) (local
    coordinates / scales), and grad F2 (world units, 1/m) there; k = 2 / eps2."""
    m = max(abs(lx), abs(ly))  # F2 is homogeneous: evaluate at l / m, in [-1, 1]
    if m < 1e-12:  # on the axis: the rim is a whole half-axis away
        return -min(a, b), 0.0, 0.0
    ux, uy = abs(lx) / m, abs(ly) / m
    sx, sy = ux ** (k - 1.0), uy ** (k - 1.0)
    s = sx * ux + sy * uy
    common = s ** (1.0 / k - 1.0)  # dF2/d(l/a) = s^(1/k - 1) u^(k - 1)
    gx, gy = math.copysign(common * sx / a, lx), math.copysign(common * sy / b, ly)
    return (m * s ** (1.0 / k) - 1.0) / max(math.sqrt(gx * gx + gy * gy), 1e-9), gx, gy


@kernel(inline="always")
def _seen_side(x, rotation, viewpoints):
    """+1 (-1): only the +z (-z) face is seen; 0: both are, or neither (seen edge-on), or the
    viewpoints are unknown (C = 0)."""
    if viewpoints.shape[0] == 0:
        return 0.0
    c, normal = math.exp(x[8]), rotation[:, 2]  # the +z face's plane is c along R e_z
    top = _faces_a_viewpoint(x, normal[0], normal[1], normal[2], c, viewpoints)
    bottom = _faces_a_viewpoint(x, -normal[0], -normal[1], -normal[2], c, viewpoints)
    return 1.0 if top and not bottom else (-1.0 if bottom and not top else 0.0)


@kernel(inline="always")
def _plate_point(point, x, rotation, seen, viewpoints):
    """Signed distance [m] of one point to the plate x (module doc) and the unit gradient of
    that distance in local coordinates (nx, ny, nz): the outward normal of the face, rim or
    edge it is measured to."""
    a, b, c = math.exp(x[6]), math.exp(x[7]), math.exp(x[8])
    dx, dy, dz = point[0] - x[0], point[1] - x[1], point[2] - x[2]
    lx = (rotation[0, 0] * dx + rotation[1, 0] * dy + rotation[2, 0] * dz) / a
    ly = (rotation[0, 1] * dx + rotation[1, 1] * dy + rotation[2, 1] * dz) / b
    lz = rotation[0, 2] * dx + rotation[1, 2] * dy + rotation[2, 2] * dz
    rim, gx, gy = _rim(lx, ly, a, b, 2.0 / x[10])
    norm = max(math.sqrt(gx * gx + gy * gy), 1e-12)
    rx, ry = gx / norm, gy / norm
    if seen == 0.0:
        if abs(lz) - c >= rim:
            return abs(lz) - c, 0.0, 0.0, (1.0 if lz >= 0.0 else -1.0)
        return rim, rx, ry, 0.0
    z = seen * lz  # height above the mid-plane, towards the seen face
    if z >= -c:  # the unseen face is no measurement: the nearer of the seen face and the rim
        if z - c >= rim or (rim <= 0.0 and not _rim_visible(point, rotation, gx, gy, viewpoints)):
            return z - c, 0.0, 0.0, seen
        return rim, rx, ry, 0.0
    # Behind the unseen face: the distance to the rim's edge there, or to the seen face.
    edge = math.sqrt(rim * rim + (z + c) ** 2)
    if edge < c - z and _rim_visible(point, rotation, gx, gy, viewpoints):
        e = max(edge, 1e-12)
        return edge, rim * rx / e, rim * ry / e, seen * (z + c) / e
    return c - z, 0.0, 0.0, -seen


@kernel
def plate_distances(x, points, viewpoints):
    """Signed distances d (N,) [m] of ``points`` (N, 3) [m] to the plate x, or to its seen
    surface when ``viewpoints`` (C, 3) [m] leave one face unseen (module doc; C = 0: all seen)."""
    rotation = packed_from_parameters(x)[0, 3:12].reshape(3, 3)
    seen = _seen_side(x, rotation, viewpoints)
    out = np.empty(points.shape[0])
    for i in range(points.shape[0]):
        out[i] = _plate_point(points[i], x, rotation, seen, viewpoints)[0]
    return out


@kernel(inline="always")
def _rim_visible(point, rotation, gx, gy, viewpoints):
    """Whether the rim's outward normal R (gx, gy, 0) at ``point`` faces some viewpoint."""
    nx = rotation[0, 0] * gx + rotation[0, 1] * gy
    ny = rotation[1, 0] * gx + rotation[1, 1] * gy
    nz = rotation[2, 0] * gx + rotation[2, 1] * gy
    return _faces_a_viewpoint(point, nx, ny, nz, 0.0, viewpoints)


@kernel
def plate_jacobian(x, points, viewpoints, r0):
    """Jacobian (N, 11) of ``plate_distances`` (the eps1 column is zero); ``r0`` (N,) are the
    distances at x. Forward differences, but for the rotation (``fill_rotation_columns``: the
    faces and rims seen change with the pose only in steps, where no derivative exists)."""
    J = np.zeros((points.shape[0], x.size))
    for j in (0, 1, 2, 6, 7, 8, 10):
        step = 1e-6 * max(1.0, abs(x[j]))
        xp = x.copy()
        xp[j] += step
        J[:, j] = (plate_distances(xp, points, viewpoints) - r0) / step
    fill_rotation_columns(J, x, points)
    return J


@kernel
def plate_normals(x, points, viewpoints):
    """Outward unit normals (N, 3) at ``points`` (N, 3) [m] of the face, rim or edge of the
    plate x that ``plate_distances`` (same ``viewpoints``) measures each point to: the
    gradient of the distance, so p - (d - t) n moves p to distance t, to first order."""
    rotation = packed_from_parameters(x)[0, 3:12].reshape(3, 3)
    seen = _seen_side(x, rotation, viewpoints)
    out = np.empty((points.shape[0], 3))
    for i in range(points.shape[0]):
        _, nx, ny, nz = _plate_point(points[i], x, rotation, seen, viewpoints)
        for j in range(3):
            out[i, j] = rotation[j, 0] * nx + rotation[j, 1] * ny + rotation[j, 2] * nz
    return out
