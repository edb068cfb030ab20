"""Superquadric gauge: value against the paper's formula, gradients against finite
differences, homogeneity, numerical safety, enclosing constructions, validation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from semsafe.exceptions import InvalidInputError
from semsafe.geometry.shapes.superquadric import Superquadric

exponent = st.floats(0.05, 2.0)
scale = st.floats(0.02, 1.0)
seed = st.integers(0, 2**31 - 1)


def random_sq(rng: np.random.Generator, eps: tuple[float, float], scales: tuple[float, ...]) -> Superquadric:
    return Superquadric(
        rng.normal(size=3),
        Rotation.random(random_state=rng).as_matrix(),
        np.array(scales),
        np.array(eps),
    )


def paper_g(sq: Superquadric, p: np.ndarray) -> np.ndarray:
    x = (p - sq.center) @ sq.rotation / sq.scale
    e1, e2 = sq.epsilon
    return (np.abs(x[:, 0]) ** (2 / e2) + np.abs(x[:, 1]) ** (2 / e2)) ** (e2 / e1) + np.abs(x[:, 2]) ** (
        2 / e1
    )


@given(seed, exponent, exponent, scale, scale, scale)
def test_gauge_matches_paper_function(s, e1, e2, a, b, c):
    rng = np.random.default_rng(s)
    sq = random_sq(rng, (e1, e2), (a, b, c))
    p = sq.center + rng.normal(scale=0.5, size=(50, 3))
    g = paper_g(sq, p)
    f_value, _ = sq.gauge(p)
    np.testing.assert_allclose(f_value, g ** (e1 / 2), rtol=1e-9)
    np.testing.assert_allclose(sq.value(p), g, rtol=1e-8)


@given(seed, exponent, exponent, scale, scale, scale)
def test_gradients_match_finite_differences(s, e1, e2, a, b, c):
    rng = np.random.default_rng(s)
    sq = random_sq(rng, (e1, e2), (a, b, c))
    p = sq.center + rng.normal(scale=0.5, size=(20, 3))
    local = np.abs((p - sq.center) @ sq.rotation / sq.scale)
    p = p[np.all(local > 1e-3, axis=1)]  # |x|^k is not smooth at 0 for small k
    _, grad = sq.gauge(p)
    h = 1e-7
    fd = np.stack([(sq.gauge(p + h * e)[0] - sq.gauge(p - h * e)[0]) / (2 * h) for e in np.eye(3)], axis=1)
    np.testing.assert_allclose(grad, fd, rtol=1e-4, atol=1e-5 * np.abs(grad).max(initial=1.0))
    _, dg = sq.value_and_gradient(p)
    fd_g = np.stack([(sq.value(p + h * e) - sq.value(p - h * e)) / (2 * h) for e in np.eye(3)], axis=1)
    np.testing.assert_allclose(dg, fd_g, rtol=1e-3, atol=1e-6 * np.abs(dg).max(initial=1.0))


@given(seed, st.floats(1.1, 1e6))
def test_gauge_is_degree_one_homogeneous(s, t):
    rng = np.random.default_rng(s)
    sq = random_sq(rng, (0.1, 0.1), (0.3, 0.2, 0.1))
    d = rng.normal(size=(10, 3))
    f1, g1 = sq.gauge(sq.center + d)
    ft, gt = sq.gauge(sq.center + t * d)
    np.testing.assert_allclose(ft, t * f1, rtol=1e-9)
    np.testing.assert_allclose(gt, g1, rtol=1e-7, atol=1e-12)


def test_safe_on_axes_at_centre_and_far_away():
    sq = Superquadric(np.zeros(3), np.eye(3), np.array([0.1, 0.2, 0.3]), np.array([0.05, 0.05]))
    points = np.array(
        [
            [0, 0, 0],
            [1e-300, 0, 0],
            [0, 0, 0.3],
            [0.1, 0, 0],
            [0, 0.2, 0],
            [1e8, 0, 0],
            [1e8, 1e8, 1e8],
            [-1e12, 3.0, 0.0],
            [1e-12, 1e-12, 1e-12],
        ],
        float,
    )
    f_value, grad = sq.gauge(points)
    assert np.all(np.isfinite(f_value)) and np.all(np.isfinite(grad))
    assert f_value[0] < 1e-12 and np.all(grad[0] == 0.0)
    np.testing.assert_allclose(f_value[2:5], 1.0, rtol=1e-12)
    assert f_value[5] == pytest.approx(1e9, rel=1e-12)


@given(seed, st.floats(0.02, 0.5), scale, scale, scale)
def test_enclosing_box_contains_every_corner(s, e, a, b, c):
    rng = np.random.default_rng(s)
    rot = Rotation.random(random_state=rng).as_matrix()
    half = np.array([a, b, c])
    sq = Superquadric.enclosing_box(np.zeros(3), rot, half, e)
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    corners = (signs * half) @ rot.T
    assert np.all(sq.gauge(corners)[0] <= 1.0 + 1e-12)
    inside = (rng.uniform(-1, 1, size=(200, 3)) * half) @ rot.T
    assert np.all(sq.gauge(inside)[0] <= 1.0 + 1e-12)


@given(seed, st.floats(0.02, 0.5), scale, scale)
def test_enclosing_cylinder_contains_the_cylinder(s, e, r, hh):
    rng = np.random.default_rng(s)
    sq = Superquadric.enclosing_cylinder(np.zeros(3), np.eye(3), r, hh, e)
    ang = rng.uniform(0, 2 * np.pi, 300)
    rad = r * np.sqrt(rng.uniform(0, 1, 300))
    rad[:50] = r
    pts = np.stack([rad * np.cos(ang), rad * np.sin(ang), rng.choice([-hh, hh], 300)], axis=1)
    assert np.all(sq.gauge(pts)[0] <= 1.0 + 1e-12)


def test_volume_of_sphere_and_box_limit():
    assert Superquadric.sphere(np.zeros(3), 0.5).volume() == pytest.approx(4 / 3 * np.pi * 0.125)
    box = Superquadric(np.zeros(3), np.eye(3), np.ones(3), np.array([0.02, 0.02]))
    assert box.volume() == pytest.approx(8.0, rel=0.02)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"center": [0, 0]},
        {"scale": [0.1, -0.1, 0.1]},
        {"epsilon": [2.5, 1.0]},
        {"epsilon": [0.0, 1.0]},
        {"rotation": np.diag([1.0, 1.0, -1.0])},
        {"center": [np.nan, 0, 0]},
    ],
)
def test_invalid_parameters_are_rejected(kwargs):
    base = {
        "center": np.zeros(3),
        "rotation": np.eye(3),
        "scale": np.ones(3),
        "epsilon": np.ones(2),
    }
    base.update(kwargs)
    with pytest.raises(InvalidInputError):
        Superquadric(**base)


def _central_differences(x: np.ndarray, points: np.ndarray) -> np.ndarray:
    from semsafe.geometry.fitting.residuals import taubin_distances

    central = np.empty((len(points), 11))
    for j in range(11):
        step = np.zeros(11)
        step[j] = 1e-7 * max(1.0, abs(x[j]))
        central[:, j] = (taubin_distances(x + step, points) - taubin_distances(x - step, points)) / (
            2 * step[j]
        )
    return central


@given(seed, exponent, exponent, scale, scale, scale)
def test_taubin_jacobian_matches_central_differences(s, e1, e2, a, b, c):
    """The analytic Jacobian (gauge Hessian, exponents by logarithmic differentiation, the
    cap's gradient where it binds, rotation columns by the chain rule) against central
    differences of the distances, inside and outside, away from the local axes where |x|^k is
    not smooth."""
    from semsafe.geometry.fitting.residuals import taubin_jacobian

    rng = np.random.default_rng(s)
    x = np.concatenate(
        [rng.normal(size=3) * 0.1, Rotation.random(random_state=rng).as_rotvec(), np.log([a, b, c]), [e1, e2]]
    )
    sq = Superquadric(
        x[:3], Rotation.from_rotvec(x[3:6]).as_matrix(), np.array([a, b, c]), np.array([e1, e2])
    )
    points = x[:3] + rng.normal(scale=0.5, size=(40, 3)) * [a, b, c] @ sq.rotation.T
    local = np.abs((points - sq.center) @ sq.rotation / sq.scale)
    points = np.ascontiguousarray(points[np.all(local > 1e-2, axis=1)])
    jacobian = taubin_jacobian(x, points)
    central = _central_differences(x, points)
    np.testing.assert_allclose(jacobian, central, rtol=1e-3, atol=1e-4 * np.abs(central).max(initial=1.0))


def test_taubin_jacobian_where_the_depth_cap_binds():
    """Inside a box-like superquadric near its faces the distance is the capped axis depth: its
    rows of the Jacobian are the depth's gradient, checked against central differences."""
    from semsafe.geometry.fitting.residuals import taubin_distances, taubin_jacobian

    rng = np.random.default_rng(3)
    x = np.concatenate([[0.1, -0.2, 0.3], [0.3, -0.5, 0.2], np.log([0.2, 0.12, 0.08]), [0.15, 0.3]])
    rotation = Rotation.from_rotvec(x[3:6]).as_matrix()
    local = rng.uniform(0.05, 0.95, size=(400, 3)) * rng.choice([-1.0, 1.0], size=(400, 3))
    points = np.ascontiguousarray(x[:3] + (local * np.exp(x[6:9])) @ rotation.T)
    capped = np.abs(taubin_distances(x, points) - taubin_distances(x, points, False)) > 1e-9
    assert capped.sum() > 100
    central = _central_differences(x, points)
    np.testing.assert_allclose(taubin_jacobian(x, points), central, rtol=1e-3, atol=1e-5)


@pytest.mark.parametrize("e1, e2", [(0.05, 0.05), (1.5, 0.3), (1.9, 0.05), (0.3, 1.9), (1.0, 1.0)])
def test_taubin_jacobian_is_finite_on_the_local_axes_and_at_the_centre(e1, e2):
    """Points exactly on a local axis or plane, or at the centre (a constructed cloud can hold
    them), give finite rows: the powers' logarithms at 0 must not turn 0 * inf into NaN."""
    from semsafe.geometry.fitting.residuals import taubin_jacobian

    x = np.concatenate([np.zeros(6), np.log([0.1, 0.06, 0.04]), [e1, e2]])
    points = np.array(
        [[0, 0, 0], [0, 0, 0.03], [0, 0, 0.06], [0.05, 0, 0], [0, 0.2, 0], [0.05, 0.02, 0], [0, 0.03, 0.05]],
        dtype=float,
    )
    assert np.all(np.isfinite(taubin_jacobian(x, points)))
