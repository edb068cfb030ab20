"""Closed-form regions of fitted envelopes: the support function, containment of the exact region
(points swept as the registry's rule says), volume against the exact region, and the primitive
rule's box inside the region of the box's own envelope."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from semsafe.geometry.shapes.primitives import Primitive
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.geometry.shapes.support_function import contact, support
from semsafe.geometry.shapes.surface_sampling import sample_superquadric
from semsafe.world.envelope_regions import envelope_region
from semsafe.world.region_volume import exact_region_volume, union_volume
from semsafe.world.relations import RELATIONS, RelationParameters, frame_rotation, relation

PARAMS = RelationParameters()


def _superquadric(seed: int, upright: bool, max_profile: float = 2.0) -> Superquadric:
    """A random envelope resting on the table (upright: turned about z only) or anywhere, its
    profile exponent eps1 at most ``max_profile``."""
    rng = np.random.default_rng(seed)
    scale = rng.uniform(0.015, 0.15, 3)
    eps = rng.uniform(0.05, 2.0, 2)
    eps[0] = min(eps[0], max_profile)
    if upright:
        rotation = Rotation.from_euler("z", rng.uniform(-np.pi, np.pi)).as_matrix()
        centre = np.array([rng.uniform(0.3, 0.7), rng.uniform(-0.3, 0.3), scale[2]])
    else:
        rotation = Rotation.random(random_state=rng).as_matrix()
        centre = np.array([rng.uniform(0.3, 0.7), rng.uniform(-0.3, 0.3), rng.uniform(0.2, 0.5)])
    return Superquadric(centre, rotation, scale, eps)


def _exact_region_points(sq: Superquadric, name: str, rng: np.random.Generator, n: int = 4000) -> np.ndarray:
    """Points (M, 3) of the exact region: points of ``sq`` swept, slabbed or shifted as the
    registry's rule says (``envelope_regions``' module doc)."""
    rel = relation(name)
    surface = sample_superquadric(sq, n, rng)[0]
    solid = sq.center + rng.uniform(0.0, 1.0, (n, 1)) ** (1 / 3) * (surface - sq.center)
    points = np.vstack([surface, solid])
    frame = frame_rotation(sq.rotation, rel.frame)
    local = points @ frame
    margin = PARAMS.value(rel)
    if rel.rule == "grow":
        if rel.axes == (0, 1, 2):
            return points
        local[:, :2] += rng.choice([-1.0, 1.0, *rng.uniform(-1, 1, 4)], size=(len(local), 2)) * margin
        return local @ frame.T
    (axis,) = rel.axes
    k = frame[:, axis]
    lo, hi = -float(support(sq, -k)[0]), float(support(sq, k)[0])  # E's extent, not the samples'
    start, end = PARAMS.slab_bounds(rel, lo, hi)
    t = rng.uniform(0.0, 1.0, len(local))
    t[:100], t[100:200] = 0.0, 1.0
    if rel.rule == "extrude":
        bound = end if rel.side > 0 else start
        local[:, axis] = local[:, axis] + t * (bound - local[:, axis])
    else:
        local[:, axis] = start + t * (end - start)
    return local @ frame.T


def test_the_support_function_and_contact_points_are_exact():
    rng = np.random.default_rng(0)
    for eps in [(0.1, 0.1), (1.0, 1.0), (0.5, 1.5), (1.9, 0.3), (2.0, 2.0)]:
        rotation = Rotation.random(random_state=rng).as_matrix()
        sq = Superquadric(rng.normal(size=3), rotation, rng.uniform(0.05, 0.3, 3), np.array(eps))
        u = rng.normal(size=(40, 3))
        sampled = (u @ sample_superquadric(sq, 100_000, rng)[0].T).max(axis=1)
        h = support(sq, u)
        assert np.all(h >= sampled - 1e-12) and np.all(h - sampled < 5e-3 * np.linalg.norm(u, axis=1))
        if eps[0] < 2.0:
            touching = contact(sq, u)
            np.testing.assert_allclose(sq.gauge(touching)[0], 1.0, atol=1e-9)
            np.testing.assert_allclose(np.sum(u * touching, axis=1), h, atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), upright=st.booleans(), name=st.sampled_from(RELATIONS))
def test_every_point_of_the_exact_region_is_inside_the_region(seed, upright, name):
    sq = _superquadric(seed, upright)
    parts = envelope_region(sq, name, PARAMS)
    points = _exact_region_points(sq, name, np.random.default_rng(seed))
    if not parts:  # empty: under an envelope that rests on the table
        assert name == "under" and upright
        return
    inside = np.zeros(len(points), dtype=bool)
    for part in parts:
        inside |= part.gauge(points)[0] <= 1.0 + 1e-9
    assert inside.all(), f"{np.sum(~inside)} of {len(points)} points outside"


@pytest.mark.parametrize("upright,max_profile,bound", [(True, 1.0, 1.3), (True, 2.0, 1.7), (False, 2.0, 1.7)])
def test_a_region_is_close_to_the_exact_regions_volume(upright, max_profile, bound):
    """Resting (upright) envelopes with flat or round sides (eps1 <= 1): every region within 1.3x
    of the exact region's volume. A diamond profile (eps1 up to 2), where ``beside``'s prism takes
    the widest layer over the whole height, or any orientation (a tilted shape's projection is
    not its own cross-section): within 1.7x."""
    ratios = []
    for seed in range(5):
        sq = _superquadric(seed, upright, max_profile)
        for name in ("above", "below", "on", "beside", "left_of", "in_front_of"):
            parts = envelope_region(sq, name, PARAMS)
            exact = exact_region_volume(sq, name, PARAMS, cell=0.003)
            if parts:
                ratios.append(union_volume(parts, cell=0.003) / exact)
    assert max(ratios) <= bound and min(ratios) >= 0.95, ratios  # below 1: the grid's error


@pytest.mark.parametrize("name", [r for r in RELATIONS if r != "under"])
def test_the_region_of_a_boxs_envelope_holds_the_boxs_exact_region(name):
    """A box on the table, its envelope the superquadric that encloses it: the primitive rule's
    region (the simulator's truth) lies inside the envelope and its region, but for the
    envelope's own overhang over the box (a slab starts at the envelope's face, not the box's)."""
    from semsafe.world.relation_regions import relation_region

    yaw = Rotation.from_euler("z", 0.5).as_matrix()
    box = Primitive("box", (0.2, 0.1, 0.06), np.array([0.5, 0.1, 0.03]), yaw)
    envelope = box.envelope(0.0)
    overhang = float(np.max(envelope.scale - box.half_extents))
    truth = relation_region(box, name, PARAMS)
    half = truth.half_extents - overhang
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    local = np.vstack([signs, np.random.default_rng(0).uniform(-1, 1, (3000, 3))]) * half
    points = truth.position + local @ truth.rotation.T
    inside = envelope.gauge(points)[0] <= 1.0
    for part in envelope_region(envelope, name, PARAMS):
        inside |= part.gauge(points)[0] <= 1.0 + 1e-9
    assert inside.all()


def test_under_a_resting_envelope_is_empty():
    assert envelope_region(_superquadric(3, upright=True), "under", PARAMS) == []
