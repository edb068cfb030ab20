"""Envelopes of whole object clouds (issue 20): subsampled fits, resting objects, the laptop split."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from semsafe.geometry.fitting.cloud_envelope import fit_cloud, fit_clouds, grounded
from semsafe.geometry.fitting.single_fit import sparse_outliers
from semsafe.geometry.fitting.union_fit import fit_union
from semsafe.geometry.rotations import rpy_to_matrix
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.geometry.shapes.surface_sampling import (
    camera_facing,
    corrupt,
    sample_superquadric,
    sample_surface,
    sample_union,
)


def _inside_any(envelopes, points: np.ndarray) -> np.ndarray:
    inside = np.zeros(len(points), dtype=bool)
    for env in envelopes:
        inside |= env.gauge(points)[0] <= 1.0
    return inside


def _resting_box(n: int, noise: float, seed: int) -> np.ndarray:
    """A 16 x 10 x 6 cm box on the table (z = 0), its bottom unseen and the segmenter's cut
    taking the lowest 3 mm of its sides with the table."""
    rng = np.random.default_rng(seed)
    box = Primitive("box", (0.16, 0.10, 0.06), np.array([0.5, 0.1, 0.03]), rpy_to_matrix([0, 0, 0.4]))
    pts, normals = sample_surface(box, 3 * n, rng)
    pts = pts[normals[:, 2] > -0.5]  # no bottom face
    pts = corrupt(pts[rng.choice(len(pts), n, replace=False)], noise, 0.02, rng)
    return pts[pts[:, 2] > 0.003]


@pytest.mark.parametrize("seed", [0, 1])
def test_a_subsampled_fit_holds_every_dense_point_of_the_full_cloud(seed):
    cloud = _resting_box(12_000, 0.002, seed)
    fit = fit_cloud(cloud, max_parts=2, seed=seed, fit_points=2000)
    dense = cloud[~sparse_outliers(cloud)]
    assert fit.points == len(cloud) and fit.fitted_points == 2000
    assert _inside_any(fit.envelopes, dense).all()
    assert fit.coverage == 1.0
    # The union fitted to the subsample alone leaves some of them out (the noise tail, the
    # points the subsample missed): the growth is what holds them.
    assert not _inside_any(fit.union.envelopes, dense).all()
    grown = sum(e.volume() for e in fit.envelopes) / sum(e.volume() for e in fit.union.envelopes)
    assert grown < 1.25
    summary = fit.summary()
    assert summary["points"] == len(cloud) and summary["coverage"] == 1.0 and summary["fit_ms"] > 0


def test_a_resting_objects_envelope_reaches_the_table_top():
    cloud = _resting_box(3000, 0.002, 2)
    assert cloud[:, 2].min() > 0.002  # the cut left a gap above the table
    fit = fit_cloud(cloud, max_parts=1, seed=0, support_z=0.0)
    assert fit.grounded
    centre = np.array([0.5, 0.1, 0.0])
    under = centre + np.array([[0.0, 0.0, 0.0], [0.05, 0.0, 0.0], [0.0, -0.03, 0.0]])
    assert _inside_any(fit.envelopes, under).all(), "the envelope stops above the table top"
    assert not _inside_any(fit.envelopes, [centre - [0.0, 0.0, 0.03]]).all()  # and does not sink into it
    floating = fit_cloud(cloud + np.array([0.0, 0.0, 0.05]), max_parts=1, seed=0, support_z=0.0)
    assert not floating.grounded  # 5 cm above the table: not resting on it, nothing filled in


def test_grounded_fills_the_foot_down_to_the_support_only_for_a_small_gap():
    pts = np.random.default_rng(0).uniform([0, 0, 0.01], [0.1, 0.1, 0.05], (500, 3))
    filled = grounded(pts, 0.0)
    assert len(filled) > len(pts) and filled[:, 2].min() == 0.0
    assert len(grounded(pts + np.array([0.0, 0.0, 0.1]), 0.0)) == len(pts)


@pytest.mark.parametrize("seed", [101, 105])
def test_a_partial_laptop_at_5mm_splits_into_its_two_thin_parts(seed):
    """The benchmark's held-out laptops that used to split into a plate and a blob (Chamfer
    24-26 mm): the split into two plates fits as well as the fit can tell, and wins."""
    rng = np.random.default_rng(seed)
    # The draws the benchmark makes for its single shapes first, so the cloud is its own.
    Rotation.random(random_state=rng)
    rng.uniform(0.04, 0.12, 3), rng.uniform(0.2, 1.6, 2)
    cameras = np.array([[0.0, -0.6, 0.8], [0.6, -0.6, 0.6], [-0.6, -0.4, 0.7]])
    laptop = [
        Primitive("box", (0.32, 0.22, 0.02), np.array([0.0, 0.0, 0.01]), np.eye(3)),
        Primitive("box", (0.32, 0.01, 0.21), np.array([0.0, 0.11, 0.105]), rpy_to_matrix([-0.2, 0, 0])),
    ]
    surface, normals = sample_union(laptop, 20_000, rng)
    seen = surface[camera_facing(surface, normals, cameras)]
    cloud = corrupt(seen[rng.choice(len(seen), 2000, replace=False)], 0.005, 0.07, rng)
    union = fit_union(cloud, max_parts=4, seed=seed, viewpoints=cameras)
    assert len(union.parts) == 2 and all(p.plate for p in union.parts)
    fitted = sample_union([p.fitted for p in union.parts], 20_000, rng)[0]
    chamfer = 0.5 * (cKDTree(surface).query(fitted)[0].mean() + cKDTree(fitted).query(surface)[0].mean())
    assert chamfer < 0.01, chamfer


def test_a_map_fitted_in_two_processes_is_the_map_fitted_in_one():
    clouds = [_resting_box(2500, 0.002, seed) + np.array([0.3 * seed, 0.0, 0.0]) for seed in range(3)]
    one = fit_clouds(clouds, max_parts=1, seed=0, support_z=0.0)
    two = fit_clouds(clouds, max_parts=1, seed=0, support_z=0.0, workers=2)
    for a, b in zip(one, two, strict=True):
        assert a.points == b.points and a.coverage == b.coverage == 1.0
        for ea, eb in zip(a.envelopes, b.envelopes, strict=True):
            np.testing.assert_array_equal(ea.scale, eb.scale)
            np.testing.assert_array_equal(ea.center, eb.center)


def test_one_envelope_replaces_the_parts_only_where_it_takes_less_volume():
    """Two overlapping halves of a ball (their summed volume counts the overlap twice) give way to
    one envelope holding every point; an L bracket's two arms, whose hull is mostly empty, stay."""
    from semsafe.geometry.fitting.cloud_envelope import _one_if_smaller
    from semsafe.geometry.shapes.superquadric import Superquadric

    rng = np.random.default_rng(0)
    ball = Superquadric(np.zeros(3), np.eye(3), np.full(3, 0.05), np.ones(2))
    points = corrupt(sample_superquadric(ball, 2000, rng)[0], 0.001, 0.0, rng)
    union = fit_union(points, max_parts=1)
    halves = [
        Superquadric(np.array([x, 0.0, 0.0]), np.eye(3), np.full(3, 0.052), np.ones(2)) for x in (-0.01, 0.01)
    ]
    one = _one_if_smaller(union, halves, points)
    assert len(one) == 1 and one[0].volume() < sum(h.volume() for h in halves)
    assert np.all(one[0].gauge(points)[0] <= 1.0 + 1e-9)
    arms = [
        Primitive("box", (0.3, 0.05, 0.05), np.array([0.15, 0, 0.025]), np.eye(3)),
        Primitive("box", (0.05, 0.05, 0.25), np.array([0.025, 0, 0.175]), np.eye(3)),
    ]
    surface = corrupt(sample_union(arms, 3000, rng)[0], 0.001, 0.0, rng)
    bracket = fit_union(surface, max_parts=4)
    assert len(bracket.parts) >= 2
    assert _one_if_smaller(bracket, bracket.envelopes, surface) == bracket.envelopes


def test_a_part_that_one_seen_point_is_nearest_to_still_holds_its_unseen_space():
    """A union's part may be the nearest surface to a single one of the rays' points (a perceived
    random scene, seed 55150's camera sweep, stopped its campaign on it): its hull is grown by the
    whole cloud's point spacing, and the envelopes hold that point's far ends."""
    from semsafe.geometry.fitting.cloud_envelope import _with_unseen_space
    from semsafe.geometry.fitting.union_fit import inside_union

    rng = np.random.default_rng(0)
    boxes = [
        Primitive("box", (0.3, 0.05, 0.05), np.array([0.15, 0.0, 0.025]), np.eye(3)),
        Primitive("box", (0.05, 0.05, 0.25), np.array([0.025, 0.0, 0.15]), np.eye(3)),
    ]
    cloud = corrupt(sample_union(boxes, 2000, rng)[0], 0.001, 0.0, rng)
    union = fit_union(cloud, 2)
    assert len(union.parts) == 2
    d = np.abs(np.stack([part.distances(cloud) for part in union.parts], axis=1))
    first, second = cloud[d[:, 0] < d[:, 1]], cloud[d[:, 1] <= d[:, 0]]
    dense = np.vstack([first, second[np.argmax(np.abs(second - first.mean(axis=0)).sum(axis=1))]])
    # every point but the last is nearest the first part; the last, the other part's farthest
    hidden = dense[-1] + np.array([[0.0, 0.05, 0.0], [0.0, 0.06, 0.01]])
    source = np.full(2, len(dense) - 1)
    envelopes = _with_unseen_space(union, union.envelopes, dense, np.zeros((0, 3)), hidden, source, cloud)
    assert inside_union(envelopes, hidden).all()
    assert all(np.all(np.isfinite(e.scale)) for e in envelopes)
