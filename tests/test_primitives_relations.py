"""Primitives (exact signed distances, conservative envelopes) and the relation regions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from semsafe.exceptions import InvalidInputError, UnknownNameError
from semsafe.geometry.rotations import rpy_to_matrix
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.world.relation_regions import relation_region, relation_regions
from semsafe.world.relations import RELATIONS, RelationParameters

seed = st.integers(0, 2**31 - 1)
shape = st.sampled_from(["box", "cylinder", "sphere"])


def random_primitive(rng: np.random.Generator, kind: str) -> Primitive:
    size = {
        "box": rng.uniform(0.02, 0.4, 3),
        "cylinder": rng.uniform(0.02, 0.3, 2),
        "sphere": rng.uniform(0.02, 0.3, 1),
    }[kind]
    return Primitive(
        kind,
        tuple(size),
        rng.normal(scale=0.3, size=3),
        Rotation.random(random_state=rng).as_matrix(),
    )


def test_rpy_matches_scipy_extrinsic_xyz():
    rpy = np.array([0.3, -0.7, 1.9])
    np.testing.assert_allclose(rpy_to_matrix(rpy), Rotation.from_euler("xyz", rpy).as_matrix(), atol=1e-12)


def test_box_signed_distance_by_hand():
    box = Primitive("box", (2.0, 4.0, 6.0), np.zeros(3), np.eye(3))
    pts = np.array([[0, 0, 0], [2, 0, 0], [2, 3, 0], [0.5, 0, 0]])
    np.testing.assert_allclose(box.signed_distance(pts), [-1.0, 1.0, np.sqrt(2.0), -0.5])


def test_cylinder_signed_distance_by_hand():
    cyl = Primitive("cylinder", (1.0, 2.0), np.zeros(3), np.eye(3))
    pts = np.array([[0, 0, 0], [2, 0, 0], [0, 0, 3], [2, 0, 2], [0.9, 0, 0]])
    np.testing.assert_allclose(cyl.signed_distance(pts), [-1.0, 1.0, 2.0, np.sqrt(2.0), -0.1])


@given(seed, shape)
def test_signed_distance_agrees_with_point_membership(s, kind):
    rng = np.random.default_rng(s)
    prim = random_primitive(rng, kind)
    local = rng.uniform(-1.5, 1.5, size=(400, 3)) * prim.half_extents
    pts = prim.position + local @ prim.rotation.T
    if kind == "box":
        inside = np.all(np.abs(local) <= prim.half_extents, axis=1)
    elif kind == "cylinder":
        inside = (np.hypot(local[:, 0], local[:, 1]) <= prim.size[0]) & (
            np.abs(local[:, 2]) <= prim.size[1] / 2
        )
    else:
        inside = np.linalg.norm(local, axis=1) <= prim.size[0]
    assert np.array_equal(prim.signed_distance(pts) <= 0, inside)


@given(seed, shape, st.floats(0.0, 0.2))
def test_envelope_contains_every_point_within_margin(s, kind, margin):
    """Points at distance <= margin from the solid lie inside envelope(margin)."""
    rng = np.random.default_rng(s)
    prim = random_primitive(rng, kind)
    local = rng.uniform(-1.0, 1.0, size=(3000, 3)) * (prim.half_extents + margin)
    pts = prim.position + local @ prim.rotation.T
    near = pts[prim.signed_distance(pts) <= margin]
    assert np.all(prim.envelope(margin).gauge(near)[0] <= 1.0 + 1e-9)


@pytest.mark.parametrize(
    "bad", [("cone", (1.0,)), ("box", (1.0, 1.0)), ("sphere", (-1.0,)), ("box", (1, 1, np.inf))]
)
def test_primitive_validation(bad):
    with pytest.raises(InvalidInputError):
        Primitive(bad[0], bad[1], np.zeros(3), np.eye(3))


BOX = Primitive("box", (0.2, 0.1, 0.1), np.array([0.5, 0.0, 0.05]), np.eye(3))
P = RelationParameters()


@pytest.mark.parametrize(
    ("relation", "inside", "outside"),
    [
        ("above", [[0.5, 0.0, 0.5], [0.59, 0.04, 1.1]], [[0.5, 0.2, 0.5], [0.7, 0.0, 0.3]]),
        ("on", [[0.5, 0.0, 0.15]], [[0.5, 0.0, 0.25], [0.5, 0.2, 0.15]]),
        ("inside", [[0.5, 0.0, 0.05]], [[0.5, 0.0, 0.15]]),
        ("around", [[0.5, 0.0, 0.18], [0.68, 0.0, 0.05]], [[0.5, 0.0, 0.22], [0.72, 0.0, 0.05]]),
        ("near", [[0.5, 0.0, 0.3], [0.84, 0.0, 0.05]], [[0.5, 0.0, 0.4], [0.86, 0.0, 0.05]]),
        ("beside", [[0.5, 0.19, 0.05]], [[0.5, 0.0, 0.2], [0.5, 0.21, 0.05]]),
        ("in_front_of", [[0.3, 0.0, 0.05]], [[0.7, 0.0, 0.05], [0.05, 0.0, 0.05]]),
        ("behind", [[0.7, 0.0, 0.05]], [[0.3, 0.0, 0.05], [0.95, 0.0, 0.05]]),
        ("left_of", [[0.5, 0.2, 0.05]], [[0.5, -0.2, 0.05], [0.5, 0.4, 0.05]]),
        ("right_of", [[0.5, -0.2, 0.05]], [[0.5, 0.2, 0.05]]),
    ],
)
def test_relation_regions_of_a_box(relation, inside, outside):
    region = relation_region(BOX, relation, P)
    assert region is not None
    assert np.all(region.signed_distance(np.array(inside, float)) < 0)
    assert np.all(region.signed_distance(np.array(outside, float)) > 0)
    # The filter's envelope contains the exact region.
    assert np.all(region.envelope(0.0).gauge(region.corners_world())[0] <= 1 + 1e-9)


def test_below_and_under_of_a_floating_and_a_resting_object():
    balloon = Primitive("sphere", (0.1,), np.array([0.5, 0.0, 0.5]), np.eye(3))
    below = relation_region(balloon, "below", P)
    assert below.signed_distance(np.array([[0.5, 0.0, 0.05], [0.5, 0.0, 0.35]])).max() < 0
    under = relation_region(balloon, "under", P)
    assert under.signed_distance(np.array([[0.5, 0.0, 0.35]]))[0] < 0
    assert under.signed_distance(np.array([[0.5, 0.0, 0.2]]))[0] > 0
    assert relation_region(BOX, "under", P) is None  # resting on the table: empty region
    union = relation_regions([BOX, balloon], "under", P)
    assert len(union) == 1 and np.allclose(union[0].position, under.position)


def test_all_twelve_relations_and_unknown_name():
    assert len(RELATIONS) == 12
    for rel in RELATIONS:
        relation_region(BOX, rel, P)
    with pytest.raises(UnknownNameError, match="valid choices"):
        relation_region(BOX, "over", P)


def test_yaw_frame_follows_the_part_heading():
    turned = Primitive("box", (0.4, 0.1, 0.1), np.array([0.5, 0.0, 0.05]), rpy_to_matrix([0, 0, np.pi / 4]))
    above = relation_region(turned, "above", P)
    along = 0.5 + 0.18 * np.array([np.cos(np.pi / 4), np.sin(np.pi / 4)])
    assert above.signed_distance(np.array([[along[0], along[1] - 0.5, 0.6]]))[0] < 0
    across = 0.5 + 0.18 * np.array([np.cos(3 * np.pi / 4), np.sin(3 * np.pi / 4)])
    assert above.signed_distance(np.array([[across[0], across[1] - 0.5, 0.6]]))[0] > 0
