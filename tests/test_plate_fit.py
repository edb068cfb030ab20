"""Plates (thin clouds), the interior residual, and the boundary of a union (issue 3)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from semsafe.exceptions import InvalidInputError
from semsafe.geometry.fitting.plate_distance import plate_distances, plate_normals
from semsafe.geometry.fitting.residuals import taubin_distances
from semsafe.geometry.fitting.single_fit import fit_superquadric
from semsafe.geometry.rotations import rpy_to_matrix
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.geometry.shapes.surface_sampling import camera_facing, corrupt, sample_surface, sample_union

NO_VIEWS = np.zeros((0, 3))
SCREEN = Primitive("box", (0.32, 0.01, 0.21), np.array([0.0, 0.11, 0.105]), rpy_to_matrix([-0.2, 0, 0]))
CAMERAS = np.array([[0.0, -0.6, 0.8], [0.6, -0.6, 0.6], [-0.6, -0.4, 0.7]])


def _parameters(centre, rotation, scales, eps2):
    rotvec = Rotation.from_matrix(rotation).as_rotvec()
    return np.concatenate([centre, rotvec, np.log(scales), [0.1, eps2]])


def test_plate_distance_is_the_signed_distance_of_a_disc_off_its_edges():
    """A round plate (eps2 = 1) is a cylinder: away from its edge circles (where the max of the
    two terms is a lower bound), the residual is the exact signed distance, inside and out."""
    rng = np.random.default_rng(0)
    rotation = Rotation.random(random_state=rng).as_matrix()
    centre = np.array([0.1, -0.2, 0.3])
    disc = Primitive("cylinder", (0.1, 0.02), centre, rotation)
    x = _parameters(centre, rotation, [0.1, 0.1, 0.01], 1.0)
    points = centre + rng.uniform(-0.15, 0.15, size=(4000, 3))
    local = (points - centre) @ rotation
    radial, height = np.hypot(local[:, 0], local[:, 1]) - 0.1, np.abs(local[:, 2]) - 0.01
    off_edges = (radial <= 0) | (height <= 0)  # not in the region beyond both faces and rim
    d = plate_distances(x, np.ascontiguousarray(points), NO_VIEWS)
    np.testing.assert_allclose(d[off_edges], disc.signed_distance(points)[off_edges], atol=1e-9)
    # Outward normals: the face's where the face is nearer, the rim's where the rim is.
    n = plate_normals(x, points, NO_VIEWS)
    face = off_edges & (height > radial) & (radial < -0.005)
    np.testing.assert_allclose(np.abs(n[face] @ rotation[:, 2]), 1.0, atol=1e-9)


def test_an_unseen_face_is_no_measurement():
    """Seen from +z only, a point between the faces belongs to the seen face or the rim, not
    to the unseen face behind it; behind that face it is outside."""
    x = _parameters(np.zeros(3), np.eye(3), [0.1, 0.1, 0.01], 0.1)
    above = np.array([[0.0, 0.0, 1.0]])
    points = np.array([[0.0, 0.0, -0.008], [0.0, 0.0, 0.008], [0.0, 0.0, -0.012]])
    both, seen_above = plate_distances(x, points, NO_VIEWS), plate_distances(x, points, above)
    np.testing.assert_allclose(both, [-0.002, -0.002, 0.002], atol=1e-12)
    np.testing.assert_allclose(seen_above, [-0.018, -0.002, 0.022], atol=1e-12)


def test_an_unseen_edge_is_no_measurement_either():
    """Seen from above (+z) and from +x, a point 1 cm behind the unseen face is 1 cm from the
    rim at +x (seen), and 5 mm inside the mid-plane it is 5 mm from it; at the rim at -x,
    which no camera sees, both are matched to the seen face instead (c - z)."""
    x = _parameters(np.zeros(3), np.eye(3), [0.1, 0.1, 0.01], 0.1)
    camera = np.array([[1.0, 0.0, 1.0]])
    behind = np.array([[0.1, 0.0, -0.02], [-0.1, 0.0, -0.02]])
    np.testing.assert_allclose(plate_distances(x, behind, camera), [0.01, 0.03], atol=1e-9)
    inside = np.array([[0.095, 0.0, 0.0], [-0.095, 0.0, 0.0]])
    np.testing.assert_allclose(plate_distances(x, inside, camera), [-0.005, -0.01], atol=1e-9)


def test_a_screen_seen_from_both_sides_is_fitted_as_a_plate_of_its_thickness():
    rng = np.random.default_rng(1)
    surface, _ = sample_surface(SCREEN, 20000, rng)
    cloud = corrupt(surface[rng.choice(len(surface), 1500, replace=False)], 0.002, 0.05, rng)
    fit = fit_superquadric(cloud)
    assert fit.plate
    np.testing.assert_allclose(np.sort(fit.fitted.scale), [0.005, 0.105, 0.16], atol=0.003)
    assert np.all(fit.envelope.gauge(surface)[0] <= 1.0)


def test_a_screen_seen_from_the_front_keeps_its_back_inside_when_told_the_cameras():
    """Only the front face and the edges are seen. Fitted to the points alone, a slab straddles
    the front face's noise and the back face (1 cm behind) is missed; told the cameras, the
    front face is fitted as a face, the edges set the thickness, and the back is covered."""
    rng = np.random.default_rng(2)
    surface, normals = sample_surface(SCREEN, 40000, rng)
    seen = surface[camera_facing(surface, normals, CAMERAS)]
    cloud = corrupt(seen[rng.choice(len(seen), 1500, replace=False)], 0.002, 0.05, rng)
    back = surface[(normals @ SCREEN.rotation[:, 1]) > 0.99]
    blind = fit_superquadric(cloud)
    told = fit_superquadric(cloud, viewpoints=CAMERAS)
    assert blind.plate and told.plate
    assert np.mean(blind.envelope.gauge(back)[0] <= 1.0) < 0.5
    assert np.all(told.envelope.gauge(back)[0] <= 1.0)
    assert np.min(told.fitted.scale) == pytest.approx(0.005, abs=0.0025)


def test_viewpoints_must_be_camera_positions():
    cloud = np.random.default_rng(0).normal(size=(100, 3))
    for bad in (np.zeros(3), np.zeros((2, 2)), np.array([[0.0, np.nan, 1.0]])):
        with pytest.raises(InvalidInputError, match="viewpoints"):
            fit_superquadric(cloud, viewpoints=bad)


def test_inside_a_long_bar_the_residual_is_the_distance_to_the_nearest_face():
    """The first-order distance follows the gauge's dominant axis (here the bar's length); the
    residual is capped by the distance along the nearest axis. On a sphere it stays exact."""
    bar = np.array([0, 0, 0, 0, 0, 0, np.log(0.15), np.log(0.025), np.log(0.025), 0.1, 0.1])
    points = np.array([[0.136, 0.0, 0.018], [0.0, 0.0, 0.0], [0.14, 0.0, 0.0]])
    np.testing.assert_allclose(taubin_distances(bar, points), [-0.007, -0.025, -0.01], atol=3e-4)
    sphere = np.array([0, 0, 0, 0, 0, 0, *np.log([0.08] * 3), 1.0, 1.0])
    rng = np.random.default_rng(3)
    u = rng.normal(size=(500, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    r = rng.uniform(0.02, 0.12, 500)
    np.testing.assert_allclose(taubin_distances(sphere, u * r[:, None]), r - 0.08, atol=1e-12)


def test_a_union_boundary_leaves_out_the_faces_buried_in_other_parts():
    rng = np.random.default_rng(4)
    base = Primitive("box", (0.32, 0.22, 0.02), np.array([0.0, 0.0, 0.01]), np.eye(3))
    points, normals = sample_union([base, SCREEN], 5000, rng)
    assert len(points) == len(normals) < 10000
    for part in (base, SCREEN):
        assert np.all(part.signed_distance(points) >= -1e-9)  # nothing inside either part
    on_both = np.minimum(np.abs(base.signed_distance(points)), np.abs(SCREEN.signed_distance(points)))
    np.testing.assert_allclose(on_both, 0.0, atol=1e-9)
    alone, _ = sample_union([base], 5000, np.random.default_rng(5))
    assert len(alone) == 5000


@pytest.mark.parametrize("noise", [0.002, 0.005])
def test_a_laptop_seen_from_the_front_is_split_into_base_and_screen_and_covered(noise):
    """Three cameras in front: the union finds the base and the screen, at 5 mm noise too
    (there a split takes the RMS residual from about 6.8 to 4.9 mm, no better than 0.7 times
    the parent's: it is the misfit above the cloud's noise that the split removes), and the
    envelopes hold the whole laptop, the faces no camera sees included."""
    from semsafe.geometry.fitting.union_fit import fit_union

    rng = np.random.default_rng(6)
    base = Primitive("box", (0.32, 0.22, 0.02), np.array([0.0, 0.0, 0.01]), np.eye(3))
    surface, normals = sample_union([base, SCREEN], 20000, rng)
    seen = surface[camera_facing(surface, normals, CAMERAS)]
    cloud = corrupt(seen[rng.choice(len(seen), 2000, replace=False)], noise, 0.07, rng)
    union = fit_union(cloud, max_parts=4, viewpoints=CAMERAS)
    assert len(union.parts) == 2
    assert union.coverage(surface) == 1.0


@pytest.mark.parametrize("seed", [0, 2, 3, 4])
def test_a_rectangular_plate_keeps_its_sharp_corners_inside_its_envelope(seed):
    """The fit rounds a plate's outline off at the corners (eps2 at or near 0.05 cuts them by
    1.7 % of each extent, more than the noise margin); the envelope takes the sharp outline."""
    rng = np.random.default_rng(seed)
    plate = Primitive("box", (0.3, 0.2, 0.01), np.zeros(3), np.eye(3))
    cloud = corrupt(sample_surface(plate, 2000, rng)[0], 0.001, 0.0, rng)
    fit = fit_superquadric(cloud, seed=seed)
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
    corners = signs * [0.15, 0.1, 0.005]
    assert fit.plate
    assert np.all(fit.envelope.contains(corners))
    assert fit.envelope.epsilon.max() < fit.fitted.epsilon.min()


@pytest.mark.parametrize("seed", [4, 5])
def test_a_laptop_seen_whole_is_covered_where_the_screen_meets_the_base(seed):
    """The screen's last points stop short of the base (the nearer ones go to the base); run on
    by a point spacing, its envelope reaches the base's, and its fitted foot does not run on
    through the base and out below it (z = 0)."""
    from semsafe.geometry.fitting.union_fit import fit_union

    rng = np.random.default_rng(seed)
    base = Primitive("box", (0.32, 0.22, 0.02), np.array([0.0, 0.0, 0.01]), np.eye(3))
    surface, _ = sample_union([base, SCREEN], 20000, rng)
    cloud = corrupt(surface[rng.choice(len(surface), 2000, replace=False)], 0.001, 0.07, rng)
    union = fit_union(cloud, max_parts=4)
    assert len(union.parts) == 2
    assert union.coverage(surface) == 1.0
    lowest = min(sample_union([p.fitted], 20000, rng)[0][:, 2].min() for p in union.parts)
    assert lowest > -0.001
