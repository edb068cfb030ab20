"""Point-cloud files and single-superquadric fitting (work toward issue 3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from semsafe.exceptions import PointCloudError
from semsafe.geometry.fitting.single_fit import fit_superquadric
from semsafe.geometry.pointcloud_io import load_points, save_points
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.geometry.shapes.surface_sampling import corrupt, sample_superquadric


@pytest.mark.parametrize("ext", [".ply", ".npy", ".xyz", ".txt"])
def test_point_files_round_trip(tmp_path, ext):
    pts = np.random.default_rng(0).normal(size=(50, 3))
    path = tmp_path / f"cloud{ext}"
    save_points(path, pts)
    np.testing.assert_allclose(load_points(path), pts, atol=1e-6)


def test_ascii_ply_and_pcd(tmp_path):
    ply = tmp_path / "a.ply"
    ply.write_text(
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
        "property float z\nproperty uchar red\nend_header\n1 2 3 255\n4 5 6 0\n"
    )
    np.testing.assert_allclose(load_points(ply), [[1, 2, 3], [4, 5, 6]])
    pcd = tmp_path / "a.pcd"
    pcd.write_text(
        "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
        "POINTS 2\nDATA ascii\n1 2 3\n4 5 6\n"
    )
    np.testing.assert_allclose(load_points(pcd), [[1, 2, 3], [4, 5, 6]])
    binary = tmp_path / "b.pcd"
    header = b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n"
    binary.write_bytes(header + np.array([[1, 2, 3], [4, 5, 6]], "<f4").tobytes())
    np.testing.assert_allclose(load_points(binary), [[1, 2, 3], [4, 5, 6]])


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("a.obj", b"v 1 2 3\n", "unknown point-cloud format"),
        (
            "a.ply",
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
            "x, y and z",
        ),
        ("a.xyz", b"1 2 three\n", "malformed"),
        ("a.ply", b"plx\n", "not a PLY file"),
    ],
)
def test_bad_point_files_name_the_problem(tmp_path, name, content, message):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(PointCloudError, match=message):
        load_points(path)


def test_degenerate_clouds():
    rng = np.random.default_rng(0)
    with pytest.raises(PointCloudError, match="fewer than"):
        fit_superquadric(rng.normal(size=(5, 3)))
    with pytest.raises(PointCloudError, match="NaN"):
        fit_superquadric(np.full((20, 3), np.nan))
    line = np.outer(np.linspace(0, 1, 30), [1.0, 2.0, 0.5])
    with pytest.raises(PointCloudError, match="collinear"):
        fit_superquadric(line)
    sheet = np.column_stack([rng.uniform(0, 0.3, 100), rng.uniform(0, 0.2, 100), np.zeros(100)])
    fit = fit_superquadric(sheet)  # a sheet of paper: the documented thin box
    assert np.all(fit.envelope.gauge(sheet)[0] <= 1.0 + 1e-9)
    assert sorted(fit.envelope.scale)[0] < 0.002


@settings(max_examples=8)
@given(st.integers(0, 2**31 - 1), st.floats(0.3, 1.5), st.floats(0.3, 1.5))
def test_recovers_known_superquadrics_and_contains_the_inliers(seed, e1, e2):
    rng = np.random.default_rng(seed)
    scales = rng.uniform(0.04, 0.12, 3)
    truth = Superquadric(
        rng.normal(scale=0.3, size=3),
        Rotation.random(random_state=rng).as_matrix(),
        scales,
        np.array([e1, e2]),
    )
    surface, _ = sample_superquadric(truth, 1500, rng)
    fit = fit_superquadric(corrupt(surface, 0.001, 0.0, rng), seed=1)
    # the fitted surface is close to the true one: true points lie near F = 1
    f_true, _ = fit.fitted.gauge(surface)
    assert np.median(np.abs(f_true - 1.0)) < 0.05
    np.testing.assert_allclose(fit.fitted.center, truth.center, atol=0.01)
    # the envelope holds the true surface, and the noisy inliers but for part of the noise tail
    assert np.all(fit.envelope.gauge(surface)[0] <= 1.0 + 1e-9)
    assert 0.95 <= fit.coverage <= 1.0 and fit.volume_overhead >= 0.0


def test_fit_is_deterministic_and_order_and_motion_invariant():
    rng = np.random.default_rng(7)
    truth = Superquadric(
        np.array([0.5, 0.1, 0.2]),
        Rotation.random(random_state=3).as_matrix(),
        np.array([0.1, 0.06, 0.04]),
        np.array([0.6, 1.0]),
    )
    pts = corrupt(sample_superquadric(truth, 1000, rng)[0], 0.001, 0.0, rng)
    a = fit_superquadric(pts, seed=3)
    b = fit_superquadric(pts, seed=3)
    np.testing.assert_array_equal(a.fitted.scale, b.fitted.scale)
    shuffled = fit_superquadric(pts[rng.permutation(len(pts))], seed=3)
    probe = truth.center + rng.normal(scale=0.1, size=(200, 3))
    np.testing.assert_allclose(shuffled.fitted.gauge(probe)[0], a.fitted.gauge(probe)[0], rtol=0.05)
    R = Rotation.from_rotvec([0.3, -0.5, 0.9]).as_matrix()
    t = np.array([0.2, -0.4, 0.1])
    moved = fit_superquadric(pts @ R.T + t, seed=3)
    np.testing.assert_allclose(moved.fitted.gauge(probe @ R.T + t)[0], a.fitted.gauge(probe)[0], rtol=0.05)


def test_a_refit_from_an_earlier_fit_is_one_refinement_back_to_the_same_surface(monkeypatch):
    """Started from an earlier fit moved 5 mm and grown 5 %, the fit refines that start alone
    (one solve, not the multi-start search) and returns to the surface it came from; a plate
    ignores the start and searches as before (same result as without it)."""
    import dataclasses

    import semsafe.geometry.fitting.single_fit as fit_module

    _, cloud = _box_cloud(noise=0.001)
    cold = fit_superquadric(cloud, seed=2)
    sq = cold.fitted
    moved = dataclasses.replace(
        cold, fitted=Superquadric(sq.center + 0.005, sq.rotation, 1.05 * sq.scale, sq.epsilon)
    )
    solves = []
    solve = fit_module.solve
    monkeypatch.setattr(fit_module, "solve", lambda *a, **k: solves.append(1) or solve(*a, **k))
    warm = fit_superquadric(cloud, seed=2, start=moved)
    assert len(solves) == 1
    probe = sq.center + np.random.default_rng(3).uniform(-0.12, 0.12, (500, 3))
    np.testing.assert_allclose(warm.fitted.gauge(probe)[0], sq.gauge(probe)[0], rtol=0.01)
    assert warm.envelope.volume() == pytest.approx(cold.envelope.volume(), rel=0.02)

    plate_cloud = cloud * [1.0, 1.0, 0.1]
    plate = fit_superquadric(plate_cloud, seed=2)
    solves.clear()
    again = fit_superquadric(plate_cloud, seed=2, start=dataclasses.replace(plate, fitted=moved.fitted))
    assert plate.plate and len(solves) > 1
    np.testing.assert_array_equal(again.fitted.scale, plate.fitted.scale)


def _box_cloud(noise: float = 0.0):
    from semsafe.geometry.shapes.primitives import Primitive
    from semsafe.geometry.shapes.surface_sampling import sample_surface

    rng = np.random.default_rng(0)
    box = Primitive("box", (0.2, 0.1, 0.06), np.array([0.5, 0.0, 0.03]), np.eye(3))
    points, _ = sample_surface(box, 1500, rng)
    return box, corrupt(points, noise, 0.0, rng)


def test_union_of_an_l_shape_uses_several_parts_and_covers_it():
    from semsafe.geometry.fitting.union_fit import fit_union
    from semsafe.geometry.shapes.primitives import Primitive
    from semsafe.geometry.shapes.surface_sampling import sample_surface

    rng = np.random.default_rng(0)
    arms = [
        Primitive("box", (0.3, 0.05, 0.05), np.array([0.15, 0, 0.025]), np.eye(3)),
        Primitive("box", (0.05, 0.05, 0.25), np.array([0.025, 0, 0.15]), np.eye(3)),
    ]
    surface = np.vstack([sample_surface(a, 800, rng)[0] for a in arms])
    noisy = corrupt(surface, 0.001, 0.03, rng)
    union = fit_union(noisy, max_parts=4)
    assert 2 <= len(union.parts) <= 4
    assert union.coverage(surface) == 1.0  # the true surface
    assert union.coverage(noisy[union.labels >= 0]) > 0.95  # the inliers, but for noise tails
    single = fit_superquadric(surface)
    assert sum(e.volume() for e in union.envelopes) < single.envelope.volume()


def test_fit_command_json(tmp_path, capsys):
    import json

    from semsafe.cli.main import main

    _, cloud = _box_cloud(noise=0.001)
    path = tmp_path / "box.ply"
    save_points(path, cloud)
    assert main(["fit", str(path), "--max-parts", "2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert 1 <= len(doc["superquadrics"]) <= 2 and 0.95 <= doc["coverage"] <= 1.0
    assert set(doc["superquadrics"][0]) == {"center", "rotation", "scale", "epsilon"}
    assert doc["volume_overhead"] >= 0 and doc["fit_ms"] > 0
    assert main(["fit", str(path), "--viewpoint", "0", "-0.6", "0.8", "--viewpoint", "0.6", "0", "0.6"]) == 0
    assert "superquadric(s)" in capsys.readouterr().out
    bad = tmp_path / "bad.npy"
    np.save(bad, np.zeros((4, 3)))
    assert main(["fit", str(bad)]) == 2


def test_fit_command_restarts_reach_the_union_fit(tmp_path, capsys):
    """``--restarts K`` is the union fit's: the JSON's superquadrics are ``fit_cloud``'s with
    ``restarts=K``; 0 restarts is a usage error."""
    import json

    from semsafe.cli.main import main
    from semsafe.geometry.fitting.cloud_envelope import fit_cloud
    from semsafe.geometry.shapes.primitives import Primitive
    from semsafe.geometry.shapes.surface_sampling import even_subsample, sample_union

    rng = np.random.default_rng(0)
    chair = [Primitive("box", (0.4, 0.4, 0.04), np.array([0.0, 0, 0.45]), np.eye(3))] + [
        Primitive("box", (0.04, 0.04, 0.43), np.array([x, y, 0.215]), np.eye(3))
        for x in (-0.18, 0.18)
        for y in (-0.18, 0.18)
    ]
    cloud = corrupt(even_subsample(sample_union(chair, 8000, rng)[0], 1000, 0.003, rng), 0.002, 0.0, rng)
    path = tmp_path / "chair.npy"
    np.save(path, cloud)
    assert main(["fit", str(path), "--max-parts", "6", "--restarts", "3", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    expected = fit_cloud(cloud, 6, 0, restarts=3).envelopes
    one_seed = fit_cloud(cloud, 6, 0).envelopes
    assert [e.scale.tolist() for e in expected] != [e.scale.tolist() for e in one_seed]  # the flag matters
    assert len(doc["superquadrics"]) == len(expected)
    for got, sq in zip(doc["superquadrics"], expected, strict=True):
        np.testing.assert_allclose(got["scale"], sq.scale, rtol=1e-9)
    with pytest.raises(SystemExit) as exit_info:
        main(["fit", str(path), "--restarts", "0"])
    assert exit_info.value.code == 2


@settings(max_examples=10)
@given(st.integers(0, 2**31 - 1), st.floats(0.2, 1.8), st.floats(0.2, 1.8), st.floats(0.0, 0.1))
def test_fitted_part_envelope_contains_the_grown_superquadric(seed, e1, e2, margin):
    """envelope(m) holds every point within m of the superquadric (Minkowski sum with a ball)."""
    from semsafe.geometry.shapes.fitted_part import FittedPart

    rng = np.random.default_rng(seed)
    sq = Superquadric(
        rng.normal(size=3),
        Rotation.random(random_state=rng).as_matrix(),
        rng.uniform(0.02, 0.3, 3),
        np.array([e1, e2]),
    )
    surface, _ = sample_superquadric(sq, 500, rng)
    direction = rng.normal(size=(500, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    grown = surface + direction * margin * rng.uniform(0, 1, (500, 1))
    assert np.all(FittedPart(sq).envelope(margin).gauge(grown)[0] <= 1.0 + 1e-9)


def test_perceived_obstacles_cover_the_true_objects():
    from semsafe.geometry.shapes.surface_sampling import sample_surface
    from semsafe.sim.perceived_geometry import fitted_safety_map
    from semsafe.sim.scenes import SCENE_DIR
    from semsafe.world.scene import load_scene

    scene = load_scene(SCENE_DIR / "laptop_books_cup_of_water.yaml")
    fitted = fitted_safety_map(scene)
    obstacles, regions = fitted.objects, fitted.regions
    rng = np.random.default_rng(5)
    for obstacle, obj in zip(obstacles, scene.objects, strict=True):
        truth = np.vstack([sample_surface(p, 2000, rng)[0] for p in obj.parts])
        truth = truth[truth[:, 2] > 0.003]  # faces resting on the table are never seen
        inside = np.zeros(len(truth), dtype=bool)
        for part in obstacle.parts:
            inside |= part.envelope(0.0).gauge(truth)[0] <= 1.0
        assert inside.mean() > 0.99, obj.name
    assert {(r.obj, r.relation) for r in regions} == {("laptop", "above"), ("books", "above")}


def test_compiled_least_squares_matches_scipy_on_a_bounded_superquadric_fit():
    """The fit's compiled solver and scipy's least_squares (same residuals, exact Jacobian,
    soft-L1, bounds) reach the same solution and cost; eps2 is held at its bound."""
    from scipy.optimize import least_squares

    from semsafe.geometry.fitting.least_squares import jacobian, residuals, solve

    rng = np.random.default_rng(4)
    truth = Superquadric(np.zeros(3), np.eye(3), np.array([0.1, 0.07, 0.05]), np.array([0.5, 0.4]))
    cloud = corrupt(sample_superquadric(truth, 300, rng)[0], 0.002, 0.05, rng)
    x0 = np.array([0.01, -0.01, 0.0, 0.05, -0.05, 0.1, *np.log([0.09, 0.08, 0.06]), 0.8, 0.8])
    lower = np.array([-0.2] * 3 + [-np.pi] * 3 + [np.log(1e-3)] * 3 + [0.05, 0.6])
    upper = np.array([0.2] * 3 + [np.pi] * 3 + [np.log(0.5)] * 3 + [1.9, 1.9])
    ours = solve(x0, cloud, lower, upper, 0.01, 200, rtol=1e-12)
    ref = least_squares(
        residuals,
        x0,
        jac=lambda x, c, plate, views, exact: jacobian(
            x, c, exact, plate, views, residuals(x, c, plate, views, exact)
        ),
        args=(cloud, False, np.zeros((0, 3)), True),
        bounds=(lower, upper),
        loss="soft_l1",
        f_scale=0.01,
        xtol=1e-12,
        ftol=1e-12,
    )
    assert ours.x[10] == pytest.approx(0.6)
    assert ours.cost == pytest.approx(2.0 * ref.cost, rel=1e-4)  # scipy reports half the cost
    np.testing.assert_allclose(ours.x, ref.x, atol=1e-3)


def test_partial_view_of_a_box_recovers_its_unseen_extent():
    """Three cameras on one side: the size prior picks the smallest box the points allow."""
    from semsafe.geometry.shapes.primitives import Primitive
    from semsafe.geometry.shapes.surface_sampling import camera_facing, sample_surface

    rng = np.random.default_rng(2)
    box = Primitive("box", (0.2, 0.12, 0.08), np.zeros(3), Rotation.random(random_state=rng).as_matrix())
    surface, normals = sample_surface(box, 20000, rng)
    cameras = np.array([[0.0, -0.6, 0.8], [0.6, -0.6, 0.6], [-0.6, -0.4, 0.7]])
    seen = surface[camera_facing(surface, normals, cameras)]
    cloud = corrupt(seen[rng.choice(len(seen), 2000, replace=False)], 0.002, 0.07, rng)
    fit = fit_superquadric(cloud)
    np.testing.assert_allclose(np.sort(fit.fitted.scale), [0.04, 0.06, 0.1], atol=0.004)
    assert np.all(fit.envelope.gauge(surface)[0] <= 1.0)  # the unseen faces are covered too


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_pointed_profile_is_fitted_with_its_exponent_past_the_search_bound(seed):
    """A bicone (eps1 = 2: no twin in the family) is fitted up to EPS_FULL, as EMS does, where the
    search alone stops at its bound; an L's two arms, which a diamond at 2 fits as two of its
    edges, keep the search's bound (its fourth corner would reach past the L)."""
    from semsafe.geometry.fitting.single_fit import EPS_BOUNDS
    from semsafe.geometry.shapes.primitives import Primitive
    from semsafe.geometry.shapes.surface_sampling import sample_union

    rng = np.random.default_rng(seed)
    bicone = Superquadric(np.zeros(3), np.eye(3), np.array([0.06, 0.06, 0.1]), np.array([2.0, 1.0]))
    surface, _ = sample_superquadric(bicone, 20000, rng)
    fit = fit_superquadric(corrupt(surface[rng.choice(len(surface), 2000, replace=False)], 0.001, 0.0, rng))
    assert fit.fitted.epsilon[0] > 1.95 > EPS_BOUNDS[1]
    assert fit.fitted.volume() == pytest.approx(bicone.volume(), rel=0.03)
    assert np.all(fit.envelope.gauge(surface)[0] <= 1.0)
    arms = [
        Primitive("box", (0.3, 0.2, 0.004), np.array([0.15, 0.0, 0.002]), np.eye(3)),
        Primitive("box", (0.004, 0.2, 0.3), np.array([0.002, 0.0, 0.15]), np.eye(3)),
    ]
    surface, _ = sample_union(arms, 20000, rng)
    fit = fit_superquadric(corrupt(surface[rng.choice(len(surface), 2000, replace=False)], 0.002, 0.0, rng))
    assert fit.fitted.epsilon.max() <= EPS_BOUNDS[1]


@settings(max_examples=12, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(0.1, 1.9), st.floats(0.1, 1.9))
def test_no_fitted_axis_is_longer_than_the_cloud_allows(seed, e1, e2):
    """Seen from one side, every full axis 2 a_i is at most 1 + AXIS_SLACK times the cloud's
    diameter (the largest distance between two of its points)."""
    from scipy.spatial.distance import pdist

    from semsafe.geometry.fitting.single_fit import AXIS_SLACK
    from semsafe.geometry.shapes.surface_sampling import camera_facing

    rng = np.random.default_rng(seed)
    truth = Superquadric(
        np.zeros(3),
        Rotation.random(random_state=rng).as_matrix(),
        rng.uniform(0.01, 0.15, 3),
        np.array([e1, e2]),
    )
    surface, normals = sample_superquadric(truth, 6000, rng)
    seen = surface[camera_facing(surface, normals, np.array([[0.0, -0.6, 0.8]]))]
    cloud = corrupt(seen[rng.choice(len(seen), min(800, len(seen)), replace=False)], 0.003, 0.0, rng)
    fit = fit_superquadric(cloud, seed=1)
    assert 2.0 * fit.fitted.scale.max() <= (1.0 + AXIS_SLACK) * pdist(cloud).max() * (1.0 + 1e-9)


def test_same_shape_ignores_the_parametrisation_but_not_the_solid():
    """The fit refines a runner-up start only when it is another solid than the winner."""
    from semsafe.geometry.fitting.single_fit import _same_shape

    box = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, *np.log([0.1, 0.06, 0.04]), 0.1, 0.1])
    cycled = box.copy()  # the same box with its axes cycled (z along the longest side)
    cycled[3:6] = Rotation.from_matrix(np.eye(3)[:, [1, 2, 0]]).as_rotvec()
    cycled[6:9] = np.log([0.06, 0.04, 0.1])
    thicker, rounder, moved = box.copy(), box.copy(), box.copy()
    thicker[8] = np.log(0.06)
    rounder[9:] = 1.0  # an ellipsoid in the box's scales: about half its volume
    moved[:3] = [0.03, 0.0, 0.0]
    assert _same_shape(box, cycled)
    assert not _same_shape(box, thicker)
    assert not _same_shape(box, rounder)
    assert not _same_shape(box, moved)


def test_parts_that_meet_share_the_points_on_both_surfaces():
    """At the seam of an L bracket, the corner block's faces lie on the horizontal arm's
    surface run on through its end, and are refitted with it down to the bracket's end at
    x = 0; the rest of the vertical arm is not."""
    from semsafe.geometry.fitting.cloud_neighbours import CloudNeighbours
    from semsafe.geometry.fitting.union_fit import _shared
    from semsafe.geometry.shapes.primitives import Primitive
    from semsafe.geometry.shapes.surface_sampling import sample_surface

    rng = np.random.default_rng(3)
    horizontal = Primitive("box", (0.25, 0.05, 0.05), np.array([0.175, 0, 0.025]), np.eye(3))
    vertical = Primitive("box", (0.05, 0.05, 0.3), np.array([0.025, 0, 0.15]), np.eye(3))
    clouds = [corrupt(sample_surface(p, 1500, rng)[0], 0.001, 0.0, rng) for p in (horizontal, vertical)]
    points = np.vstack(clouds)
    idx = [np.arange(1500), np.arange(1500, 3000)]
    shared = _shared(points, [(i, fit_superquadric(points[i])) for i in idx], CloudNeighbours(points))
    added = np.setdiff1d(shared[0], idx[0])
    assert np.all(np.isin(idx[0], shared[0]))
    assert len(added) > 0
    assert np.all(points[added, 2] < 0.06)
    assert points[added, 0].min() < 0.005


@pytest.mark.parametrize("noise", [0.001, 0.002])
def test_surface_noise_reads_the_sensor_noise_off_a_curved_cloud(noise):
    """The spread across local planes is the noise, not the curvature (a 8 cm sphere), and a
    cloud that its fit follows to within it is not split further."""
    from semsafe.geometry.fitting.union_fit import fit_union, surface_noise

    rng = np.random.default_rng(4)
    sphere = Superquadric(np.zeros(3), np.eye(3), np.full(3, 0.08), np.ones(2))
    cloud = sample_superquadric(sphere, 2000, rng)[0] + rng.normal(scale=noise, size=(2000, 3))
    assert 0.8 * noise < surface_noise(cloud) < 1.1 * noise
    assert len(fit_union(cloud, max_parts=4).parts) == 1


def test_neighbours_within_a_subset_are_the_subsets_own():
    """One query of the cloud gives every subset's k nearest neighbours, as a tree of the
    subset finds them (``cloud_neighbours``), also where the subset is too thin for the list."""
    from semsafe.geometry.fitting.cloud_neighbours import CloudNeighbours
    from semsafe.geometry.fitting.single_fit import nearest_neighbours

    rng = np.random.default_rng(0)
    points = rng.normal(size=(1500, 3))
    cloud = CloudNeighbours(points, K=24)
    for members in (np.sort(rng.choice(1500, 700, replace=False)), rng.choice(1500, 60, replace=False)):
        dist, pos = cloud.within(members, 8)
        ref_dist, ref_pos = nearest_neighbours(points[members], 8)
        assert np.array_equal(pos, ref_pos) and np.allclose(dist, ref_dist)


@settings(max_examples=6, deadline=None)
@given(
    scale=st.sampled_from([0.01, 0.1, 10.0, 100.0]),
    shape=st.sampled_from(["box", "ellipsoid", "L bracket"]),
    seed=st.integers(0, 1000),
)
def test_a_fit_is_scale_free(scale, shape, seed):
    """A one-camera cloud (noise, outliers) and its camera scaled by s fit to the metric fit
    scaled by s, to 1e-6 of the shape's size, a union's parts too."""
    from scipy.spatial.transform import Rotation

    from semsafe.geometry.fitting.union_fit import fit_union
    from semsafe.geometry.shapes.primitives import Primitive
    from semsafe.geometry.shapes.surface_sampling import camera_facing, sample_union

    rng = np.random.default_rng(seed)
    parts = {
        "box": [
            Primitive("box", (0.2, 0.12, 0.08), np.zeros(3), Rotation.random(random_state=rng).as_matrix())
        ],
        "ellipsoid": [
            Superquadric(np.zeros(3), np.eye(3), np.array([0.12, 0.08, 0.05]), np.array([1.0, 1.0]))
        ],
        "L bracket": [
            Primitive("box", (0.3, 0.05, 0.05), np.array([0.15, 0, 0.025]), np.eye(3)),
            Primitive("box", (0.05, 0.05, 0.25), np.array([0.025, 0, 0.15]), np.eye(3)),
        ],
    }[shape]
    camera = np.array([[0.0, -0.6, 0.8]])
    surface, normals = sample_union(parts, 20_000, rng)
    seen = surface[camera_facing(surface, normals, camera)]
    cloud = corrupt(seen[rng.choice(len(seen), 1200, replace=False)], 0.001, 0.05, rng)
    max_parts = 4 if len(parts) > 1 else 1
    metric = fit_union(cloud, max_parts, seed, viewpoints=camera)
    scaled = fit_union(cloud * scale, max_parts, seed, viewpoints=camera * scale)
    assert len(scaled.parts) == len(metric.parts)
    np.testing.assert_array_equal(scaled.labels, metric.labels)
    size = max(p.envelope.scale.max() for p in metric.parts)
    for a, b in zip(scaled.parts, metric.parts, strict=True):
        for got, want in ((a.envelope, b.envelope), (a.fitted, b.fitted)):
            np.testing.assert_allclose(got.center / scale, want.center, atol=1e-6 * size)
            np.testing.assert_allclose(got.scale / scale, want.scale, atol=1e-6 * size)
            np.testing.assert_allclose(got.epsilon, want.epsilon, atol=1e-6)


@pytest.mark.parametrize("factor,warned", [(1.0, False), (1000.0, True), (0.01, True)])
def test_a_cloud_in_implausible_units_is_warned_of(tmp_path, caplog, factor, warned):
    """``semsafe fit`` on a cloud in millimetres (or a tiny one) warns that its extent is
    implausible in metres; a metric one does not."""
    from semsafe.cli.main import main
    from semsafe.geometry.shapes.surface_sampling import sample_superquadric

    sq = Superquadric(np.zeros(3), np.eye(3), np.array([0.05, 0.04, 0.03]), np.array([1.0, 1.0]))
    path = tmp_path / "cloud.npy"
    np.save(path, sample_superquadric(sq, 300, np.random.default_rng(0))[0] * factor)
    with caplog.at_level("WARNING"):
        assert main(["fit", str(path), "--max-parts", "1"]) == 0
    assert any("implausible for an object in metres" in r.getMessage() for r in caplog.records) == warned
