"""Point-cloud files and single-superquadric fitting (work toward issue 3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from semsafe.exceptions import PointCloudError
from semsafe.geometry.pointcloud_io import load_points, save_points
from semsafe.geometry.superquadric import Superquadric
from semsafe.geometry.superquadric_fit import fit_superquadric
from semsafe.geometry.surface_sampling import corrupt, sample_superquadric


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
    assert fit.coverage == 1.0 and fit.volume_overhead >= 0.0
    assert np.all(fit.envelope.gauge(surface)[0] <= 1.0 + 1e-9)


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
