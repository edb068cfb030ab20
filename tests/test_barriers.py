"""Every barrier group's joint-space gradient against finite differences, and the builder."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

seed = st.integers(0, 2**31 - 1)


@given(seed)
def test_every_barrier_gradient_matches_finite_differences(small_setup, s):
    rng = np.random.default_rng(s)
    filt = small_setup.make_filter("semantic", 45.0)
    kin, cons = filt.kinematics, filt.constraints
    q = small_setup.start_q + rng.normal(scale=0.3, size=7)
    _, G = cons.evaluate(kin.compute(q))
    h_step = 1e-6
    fd = np.zeros_like(G)
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = h_step
        fd[:, j] = (cons.evaluate(kin.compute(q + dq))[0] - cons.evaluate(kin.compute(q - dq))[0]) / (
            2 * h_step
        )
    np.testing.assert_allclose(G, fd, rtol=1e-4, atol=1e-5)


def test_builder_rows_have_provenance_and_caution(small_setup):
    filt = small_setup.make_filter("semantic", 45.0)
    barriers = filt.constraints.barriers
    kinds = {b.kind for b in barriers}
    assert kinds == {"semantic", "environment", "table", "self"}
    sem = [b for b in barriers if b.kind == "semantic"]
    assert {(b.obj, b.relation) for b in sem} == {("laptop", "above"), ("balloon", "below")}
    held = len(small_setup.held_indices)
    assert sum(b.obj == "laptop" for b in sem) == 2 * held  # two parts x held spheres
    gains = {b.name: k.gain for b, k in zip(barriers, filt.constraints.class_k, strict=True)}
    laptop = next(b.name for b in sem if b.obj == "laptop")
    balloon = next(b.name for b in sem if b.obj == "balloon")
    assert gains[laptop] == 0.25 * gains[balloon]  # caution weight on the laptop only
    names = [b.name for b in barriers]
    assert len(set(names)) == len(names)


def test_geometric_filter_has_no_semantic_rows(small_setup):
    filt = small_setup.make_filter("geometric", 45.0)
    assert not [b for b in filt.constraints.barriers if b.kind == "semantic"]
    assert filt.rotation is None
    assert small_setup.make_filter("none", 45.0) is None
