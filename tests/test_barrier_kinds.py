"""A barrier kind added in one file (issue 29): a half-space, defined here and nowhere in the
package, gets the compiled fast path, the general path and recovery with no edit to the pass."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pytest

from semsafe.compiled import kernel
from semsafe.control.barriers.barrier import Barrier
from semsafe.control.barriers.class_k import ClassK
from semsafe.control.barriers.constraint_set import ConstraintSet
from semsafe.control.barriers.kind import BarrierKind, barrier_table, register_rows
from semsafe.control.barriers.table_plane import TableBarrier
from semsafe.control.certifier.safety_filter import FilterStatus, SafetyFilter

RATE = 45.0


class HalfSpaceRows(NamedTuple):
    """The half-space kind's token; parameters: the unit normal n (columns 0-2), the offset
    [m] of h = n . p - offset (3) and h's own rate [m/s] (4): a plane moving along its normal
    at -rate."""


@kernel(inline="always")
def half_space_row(params, i, xa, ya, za, xb, yb, zb):
    n = params
    h = n[i, 0] * xa + n[i, 1] * ya + n[i, 2] * za - params[i, 3]
    return h, n[i, 0], n[i, 1], n[i, 2], params[i, 4]


@kernel(inline="always")
def half_space_bound(params, i, xa, ya, za, xb, yb, zb):
    h, _, _, _, rate = half_space_row(params, i, xa, ya, za, xb, yb, zb)
    return h, 1.0, rate, True


register_rows(HalfSpaceRows, half_space_row, half_space_bound)


class HalfSpaceBarriers(BarrierKind):
    """Sphere centres kept where n . p >= offset (the offset includes radius and margin)."""

    def __init__(self, spheres, normal, offsets, class_k, rate=0.0):
        spheres = np.asarray(spheres, np.int64)
        normals = np.tile(np.asarray(normal, float) / np.linalg.norm(normal), (spheres.size, 1))
        params = np.column_stack([normals, np.asarray(offsets, float), np.full(spheres.size, rate)])
        self.table = barrier_table(HalfSpaceRows(), spheres, np.full(spheres.size, -1), params)
        self.barriers = tuple(Barrier("environment", f"environment/wall/{s}", "wall") for s in spheres)
        self.class_k = (class_k,) * spheres.size


def wall_right_of_the_cup(setup, gap: float, rate: float = 0.0) -> HalfSpaceBarriers:
    """A wall ``gap`` [m] right of (below in y) the held object at the start, moving at ``-rate``
    along its normal +y; rows for the held object's spheres, with the filter's margin."""
    kin = setup.kinematics
    spheres = np.asarray(setup.held_indices, np.int64)
    radii = kin.radii[spheres]
    margin = setup.settings.margin.cartesian
    y_wall = float(np.min(kin.compute(setup.start_q).p_spheres[spheres, 1] - radii)) - gap
    return HalfSpaceBarriers(spheres, [0.0, 1.0, 0.0], y_wall + radii + margin, ClassK(4.0), rate)


def filter_with(setup, kinds_of) -> SafetyFilter:
    """The small scene's semantic filter with its kinds replaced by ``kinds_of(kinds)``."""
    base = setup.make_filter("semantic", RATE)
    constraints = ConstraintSet(kinds_of(list(base.constraints.kinds)))
    settings = setup.settings
    return SafetyFilter(
        base.kinematics,
        constraints,
        RATE,
        settings.margin,
        base.rotation,
        settings.max_joint_speed,
        settings.gains.joint_limits,
        settings.solver,
    )


def commands(setup, count: int, seed: int):
    """(q, u_cmd) near the start, commands up to the speed limits."""
    rng = np.random.default_rng(seed)
    spec = setup.kinematics.spec
    for _ in range(count):
        q = np.clip(setup.start_q + rng.normal(0.0, 0.1, spec.dof), spec.q_min, spec.q_max)
        yield q, rng.uniform(-1.0, 1.0, spec.dof) * spec.v_max


def test_a_half_space_in_place_of_the_table_certifies_the_same_commands(small_setup):
    """The table is a half-space: the added kind, with the table's rows, gives the table kind's
    commands and statuses exactly, on the compiled and the general path."""

    def as_half_space(kinds):
        (table,) = [k for k in kinds if isinstance(k, TableBarrier)]
        others = [k for k in kinds if not isinstance(k, TableBarrier)]
        plane = HalfSpaceBarriers(
            table.table.sphere, [0.0, 0.0, 1.0], table.table.params[:, 0], table.class_k[0]
        )
        plane.barriers = table.barriers
        return [*others[:1], plane, *others[1:]]  # the table's place in the row order

    table_filter = filter_with(small_setup, lambda kinds: kinds)
    plane_filter = filter_with(small_setup, as_half_space)
    assert plane_filter.barrier_names == table_filter.barrier_names
    compiled = 0
    for filt in (table_filter, plane_filter):
        filt.latch_orientation(small_setup.start_q)
    for q, u in commands(small_setup, 200, seed=1):
        a, b = table_filter.step(q, u), plane_filter.step(q, u)
        compiled += int(np.isnan(b.solve_time))  # NaN: solved inside the one compiled call
        assert a.status == b.status
        np.testing.assert_array_equal(a.u_cert, b.u_cert)
        np.testing.assert_array_equal(a.h, b.h)
    assert compiled > 100  # the added kind took the fast path


@pytest.fixture(scope="module")
def walled(small_setup):
    """The small scene's filter with a wall 5 cm right of the held cup at its start."""
    return filter_with(small_setup, lambda kinds: [*kinds, wall_right_of_the_cup(small_setup, 0.05)])


def test_the_added_kind_binds_and_the_compiled_step_agrees_with_the_general_path(small_setup, walled):
    """Commands toward the wall are cut (its rows active), the certified u keeps every wall row's
    condition, and the compiled step gives what the general path gives."""
    wall = slice(len(walled.constraints) - len(walled.constraints.kinds[-1]), None)
    walled.latch_orientation(small_setup.start_q)
    active = 0
    for q, u in commands(small_setup, 150, seed=2):
        result = walled.step(q, u)
        if result.status is not FilterStatus.OK:
            continue
        reference = walled._general_step(q, u, 0.0)
        np.testing.assert_allclose(result.u_cert, reference.u_cert, rtol=0.0, atol=1e-9)
        h, G = walled.constraints.evaluate(walled.kinematics.compute(q))
        alpha = np.minimum(4.0 * h[wall], h[wall] / walled.dt)
        assert np.all(G[wall] @ result.u_cert >= -alpha - 1e-7)
        active += any(name.startswith("environment/wall/") for name in result.active)
    assert active > 0


def test_a_moving_wall_pushes_the_arm_away(small_setup):
    """A wall approaching at 0.1 m/s (h_t = -0.1 m/s) 1 cm outside the margin: the rows ask even
    u = 0 to move away (alpha(h) = 0.04 < 0.1), and the certified u does, as fast as asked."""
    moving = wall_right_of_the_cup(small_setup, 0.01 + small_setup.settings.margin.cartesian, rate=-0.1)
    filt = filter_with(small_setup, lambda kinds: [*kinds, moving])
    filt.latch_orientation(small_setup.start_q)
    result = filt.step(small_setup.start_q, np.zeros(7))
    assert result.status is FilterStatus.OK and not result.scaled
    h, G = filt.constraints.evaluate(small_setup.kinematics.compute(small_setup.start_q))
    wall = slice(len(filt.constraints) - len(moving), None)
    alpha = np.minimum(4.0 * h[wall], h[wall] / filt.dt)
    assert np.max(0.1 - alpha) > 0.0  # u = 0 would not do
    assert np.all(G[wall] @ result.u_cert >= 0.1 - alpha - 1e-7)


def test_a_token_with_fields_and_an_unregistered_token_are_refused():
    class Fields(NamedTuple):
        offset: np.ndarray

    class Unregistered(NamedTuple):
        pass

    with pytest.raises(TypeError, match="empty NamedTuple"):
        register_rows(Fields, half_space_row, half_space_bound)
    with pytest.raises(TypeError, match="not a registered barrier kind"):
        barrier_table(Unregistered(), [0], [-1], np.zeros((1, 5)))
