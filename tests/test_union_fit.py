"""Hierarchical unions (issue 31): the distance to a union's boundary, the choice of a split, and
unions of a many-part solid that follow it and stay inside its hull."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial import cKDTree

from semsafe.exceptions import InvalidInputError
from semsafe.geometry.fitting.single_fit import fit_superquadric
from semsafe.geometry.fitting.union_fit import _best_split, fit_union, outside_hull_fraction, union_distances
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.geometry.shapes.surface_sampling import (
    corrupt,
    even_subsample,
    sample_superquadric,
    sample_union,
)

EYE = np.eye(3)
MUG = [
    Primitive("cylinder", (0.04, 0.1), np.array([0.0, 0, 0.05]), EYE),
    Primitive("box", (0.035, 0.012, 0.012), np.array([0.055, 0, 0.085]), EYE),
    Primitive("box", (0.035, 0.012, 0.012), np.array([0.055, 0, 0.025]), EYE),
    Primitive("box", (0.012, 0.012, 0.072), np.array([0.072, 0, 0.055]), EYE),
]


def _fit(sq: Superquadric, seed: int = 0):
    rng = np.random.default_rng(seed)
    return fit_superquadric(corrupt(sample_superquadric(sq, 500, rng)[0], 0.001, 0.0, rng))


def test_a_point_buried_in_another_part_is_as_far_from_the_union_as_it_lies_deep():
    """A point on the small sphere's surface but 7 cm deep inside the large one is 7 cm from the
    union's boundary, not 0 (its own part's residual); outside both, the nearest surface counts."""
    large = _fit(Superquadric(np.zeros(3), EYE, np.full(3, 0.1), np.ones(2)))
    small = _fit(Superquadric(np.array([0.07, 0.0, 0.0]), EYE, np.full(3, 0.04), np.ones(2)))
    buried = np.array([[0.03, 0.0, 0.0]])  # on the small sphere, 3 cm from the large one's centre
    assert abs(small.distances(buried)[0]) < 0.003
    assert abs(union_distances(buried, [large, small])[0] - 0.07) < 0.004
    outside = np.array([[0.0, 0.0, 0.12]])
    assert abs(union_distances(outside, [large, small])[0] - 0.02) < 0.003


def test_the_split_nearest_the_points_wins_and_a_tie_goes_to_the_smaller_union():
    """Two parts that follow an L bracket beat one part split off as a blob; splits whose union
    distances are the same (a tie) are settled by the smaller envelope volume."""
    rng = np.random.default_rng(1)
    arms = [
        Primitive("box", (0.3, 0.05, 0.05), np.array([0.15, 0, 0.025]), EYE),
        Primitive("box", (0.05, 0.05, 0.25), np.array([0.025, 0, 0.175]), EYE),
    ]
    surface, _ = sample_union(arms, 5000, rng)
    cloud = corrupt(surface[rng.choice(len(surface), 2000, replace=False)], 0.001, 0.0, rng)
    lower = cloud[:, 2] < 0.05
    good = [(np.flatnonzero(m), fit_superquadric(cloud[m])) for m in (lower, ~lower)]
    halves = cloud[:, 0] < np.median(cloud[:, 0])
    poor = [(np.flatnonzero(m), fit_superquadric(cloud[m])) for m in (halves, ~halves)]
    assert _best_split(cloud, [poor, good])[1] is good
    bigger = [
        (idx, replace(f, envelope=replace(f.envelope, scale=1.2 * f.envelope.scale))) for idx, f in good
    ]
    assert _best_split(cloud, [bigger, good])[1] is good
    assert _best_split(cloud, [good, bigger])[1] is good
    assert _best_split(cloud, []) == (np.inf, None)


CHAIR = [
    Primitive("box", (0.4, 0.4, 0.04), np.array([0.0, 0, 0.45]), EYE),
    *[
        Primitive("box", (0.04, 0.04, 0.43), np.array([x, y, 0.215]), EYE)
        for x in (-0.18, 0.18)
        for y in (-0.18, 0.18)
    ],
    Primitive("box", (0.4, 0.04, 0.4), np.array([0.0, 0.18, 0.67]), EYE),
]


def _seen_all_round(parts: list[Primitive], rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(the true surface (M, 3), a cloud of 2,000 points spread evenly over it at 1 mm noise)."""
    surface, _ = sample_union(parts, 20_000, rng)
    return surface, corrupt(even_subsample(surface, 2000, 0.003, rng), 0.001, 0.0, rng)


def _mean_distance(union, cloud: np.ndarray, rng: np.random.Generator) -> float:
    """Mean distance [m] of the cloud to the boundary of the union's fitted surfaces."""
    boundary, _ = sample_union([p.fitted for p in union.parts], 10_000, rng)
    return float(cKDTree(boundary).query(cloud)[0].mean())


def test_a_chair_union_splits_off_its_legs_and_back():
    """A chair (seat, four legs, back) seen all round: the earlier split rules kept it as one
    superquadric 22 mm from its points on average; the union splits it into at least three parts
    within 8 mm of them, and holds its true surface."""
    rng = np.random.default_rng(0)
    surface, cloud = _seen_all_round(CHAIR, rng)
    union = fit_union(cloud, 8, 0)
    assert len(union.parts) >= 3
    assert _mean_distance(union, cloud, rng) < 0.008
    assert union.coverage(surface) >= 0.999


def test_a_mug_union_follows_its_handle_and_stays_inside_its_hull():
    """A mug seen all round: the union splits its handle off the body, its boundary lies within
    2 mm of the points on average (one superquadric: 5.7 mm), it holds the true surface, and at
    most 10 % of its envelopes' volume lies outside the cloud's convex hull grown by 5 mm (the
    earlier envelopes: 16.5 %)."""
    rng = np.random.default_rng(0)
    surface, cloud = _seen_all_round(MUG, rng)
    union = fit_union(cloud, 8, 0)
    assert len(union.parts) >= 2
    assert _mean_distance(union, cloud, rng) < 0.002
    assert union.coverage(surface) >= 0.999
    assert outside_hull_fraction(union.envelopes, cloud, 0.005, rng) <= 0.10


def test_restarts_keep_the_union_the_cloud_lies_nearest():
    """``restarts`` k fits from seeds 0 ... k - 1 and keeps the union nearest the cloud's dense
    points (RMS of ``union_distances``): here the three seeds' chairs lie 10.7-12.5 mm from it."""
    from semsafe.geometry.fitting.single_fit import sparse_outliers

    rng = np.random.default_rng(0)
    surface, _ = sample_union(CHAIR, 40000 // len(CHAIR), rng)
    cloud = corrupt(even_subsample(surface, 1000, 0.003, rng), 0.002, 0.0, rng)
    dense = cloud[~sparse_outliers(cloud)]

    def rms(union) -> float:
        return float(np.sqrt(np.mean(union_distances(dense, union.parts) ** 2)))

    alone = [rms(fit_union(cloud, 6, seed)) for seed in range(3)]
    best = fit_union(cloud, 6, 0, restarts=3)
    assert max(alone) > 1.1 * min(alone)  # the seeds differ: the choice matters
    assert rms(best) == pytest.approx(min(alone), rel=1e-9)
    with pytest.raises(InvalidInputError, match="restarts"):
        fit_union(cloud, 6, 0, restarts=0)
