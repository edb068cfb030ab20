"""The one row pass (issues 19, 29): the recorded outputs, the broad phase, no compiling."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

from semsafe.control.barriers.envelope import EnvelopeBarriers
from semsafe.control.barriers.row_pass import NEEDS_GENERAL_PATH
from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.qp_solvers import solve_qp
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.scene import load_scene

sys.path.insert(0, str(Path(__file__).parent / "data"))
from record_filter_steps import OUT, RATE, replay

RECORDED = np.load(OUT)
SCENES = sorted({key.split("/")[0] for key in RECORDED.files})


def recorded(scene: str) -> list[tuple[np.ndarray, np.ndarray]]:
    return list(zip(RECORDED[f"{scene}/q"], RECORDED[f"{scene}/u_cmd"], strict=True))


@pytest.mark.parametrize("scene", SCENES)
def test_certified_commands_are_the_recorded_ones(scene):
    """Every shipped scene: the same command (1e-9 rad/s) and status as the filter before the
    barrier kinds certified on the same closed-loop states (tests/data/record_filter_steps.py)."""
    setup = SceneSetup(load_scene(SCENE_DIR / f"{scene}.yaml"))
    u_cert, statuses = replay(setup, recorded(scene))
    assert statuses == RECORDED[f"{scene}/status"].tolist()
    np.testing.assert_allclose(u_cert, RECORDED[f"{scene}/u_cert"], rtol=0.0, atol=1e-9)


@pytest.fixture(scope="module")
def desk():
    return SceneSetup(load_scene(SCENE_DIR / "cluttered_desk.yaml"))


def test_the_compiled_step_gives_what_the_general_path_gives(desk):
    """The compiled step and the general path side by side: command, active set, QP size and
    every h."""
    fused, general = (desk.make_filter("semantic", RATE) for _ in range(2))
    skipped = 0
    for filt in (fused, general):
        filt.latch_orientation(desk.start_q)
    for q, u in recorded("cluttered_desk"):
        a, b = fused.step(q, u), general._general_step(q, u, 0.0)
        skipped += int(np.isnan(a.h_values).sum())
        assert (a.status, a.active, a.rows) == (b.status, b.active, b.rows)
        np.testing.assert_allclose(a.u_cert, b.u_cert, rtol=0.0, atol=1e-12)
        np.testing.assert_allclose(a.h, b.h, rtol=0.0, atol=1e-12)  # skipped rows filled on read
    assert skipped > 0  # the broad phase did skip rows


def random_states(setup: SceneSetup, count: int, seed: int):
    """(state, u_cmd) at random joint positions (some near obstacles) and random commands up to
    twice the speed limits."""
    rng = np.random.default_rng(seed)
    spec = setup.kinematics.spec
    recorded_q = [q for q, _ in recorded("cluttered_desk")]
    for k in range(count):
        if k % 2:
            q = rng.uniform(spec.q_min, spec.q_max)
        else:  # close to the recorded (closed-loop) states, which graze the regions
            q = recorded_q[rng.integers(len(recorded_q))] + rng.normal(0.0, 0.05, spec.q_min.size)
        yield (
            setup.kinematics.compute(np.clip(q, spec.q_min, spec.q_max)),
            rng.uniform(-2, 2) * spec.v_max * (rng.uniform(-1.0, 1.0, spec.q_min.size)),
        )


def test_the_broad_phase_never_skips_a_row_that_binds(desk):
    """Property: a row the broad phase skips holds on the whole optimum ellipsoid, so it is
    slack at the optimum of the full problem (every row, no reduction)."""
    filt = desk.make_filter("semantic", RATE)
    filt.latch_orientation(desk.start_q)
    checked = 0
    for state, u_cmd in random_states(desk, 300, seed=3):
        setup = filt.problem.setup(state, u_cmd, filt.R_des)
        if filt.problem.reduced(state, setup) < 0:
            continue
        skipped = np.flatnonzero(np.isnan(filt.problem.row_buffers.h))
        full, h, ellipsoid = filt.problem.full(state, setup)
        assert ellipsoid is not None and skipped.size
        c, L_inv, r = ellipsoid
        on_e = full.G[skipped] @ c - r * np.linalg.norm(full.G[skipped] @ L_inv.T, axis=1)
        assert np.all(on_e >= full.b[skipped])  # min over E of G_i u, against b_i
        sol = solve_qp(full, "daqp")
        assert sol.success
        slack = full.G[skipped] @ sol.x - full.b[skipped]
        assert slack.min() > 0.0
        assert np.all(h[skipped] > 0.0)
        checked += skipped.size
    assert checked > 1000


def test_a_violated_row_takes_the_general_path(desk):
    """A held sphere 1 mm from a forbidden region's centre: the pass hands over to the general
    path, whose rows recover from that region."""
    filt = desk.make_filter("semantic", RATE)
    filt.latch_orientation(desk.start_q)
    state = desk.kinematics.compute(desk.start_q)
    ((first, envelopes),) = filt.constraints.kind(EnvelopeBarriers)
    region = next(i for i, b in enumerate(envelopes.barriers) if b.kind == "semantic")
    p_spheres = state.p_spheres.copy()
    p_spheres[envelopes.table.sphere[region]] = envelopes.table.params[region, :3] + [1e-3, 0.0, 0.0]
    inside = dataclasses.replace(state, p_spheres=p_spheres)
    setup = filt.problem.setup(inside, np.zeros(7), filt.R_des)
    assert filt.problem.reduced(inside, setup) == NEEDS_GENERAL_PATH
    assert first + region in filt.problem.general(inside, setup).recovering


def compiled_signatures() -> int:
    """Compiled specialisations of every numba kernel in semsafe's modules."""
    kernels = {
        id(value): value
        for name, module in list(sys.modules.items())
        if name.startswith("semsafe.") and module is not None
        for value in vars(module).values()
        if isinstance(value, numba.core.registry.CPUDispatcher)
    }
    return sum(len(k.signatures) for k in kernels.values())


def test_nothing_compiles_on_the_first_steps_after_construction(desk):
    """Construction warms every kernel of the step (fused and general path, recovery)."""
    filt = desk.make_filter("semantic", RATE)
    before = compiled_signatures()
    for q, u in recorded("kitchen_microwave")[:1] + recorded("cluttered_desk")[:3]:
        filt.step(q, u)
    filt.step(desk.start_q + 0.3, np.full(7, 0.5))
    assert compiled_signatures() == before


def test_a_qp_built_from_the_pass_is_the_reduced_full_problem(desk):
    """The pass's rows, solved, give the full problem's optimum."""
    filt = desk.make_filter("semantic", RATE)
    filt.latch_orientation(desk.start_q)
    for state, u_cmd in random_states(desk, 40, seed=5):
        setup = filt.problem.setup(state, u_cmd, filt.R_des)
        k = filt.problem.reduced(state, setup)
        if k < 0:
            continue
        rows, rhs = filt.problem.row_buffers.rows[:k], filt.problem.row_buffers.rhs[:k]
        small = solve_qp(QPProblem(setup.H, setup.f, rows, rhs, setup.lb, setup.ub), "daqp")
        full = solve_qp(filt.problem.full(state, setup)[0], "daqp")
        np.testing.assert_allclose(small.x, full.x, rtol=0.0, atol=1e-7)


def test_h_is_complete_whatever_the_last_pass_before_the_step_skipped(desk):
    """``FilterResult.h`` fills the rows the step's own pass skipped, whatever an earlier pass
    (the warm-up's, a benchmark's) left behind."""
    filt = desk.make_filter("semantic", RATE)
    filt.latch_orientation(desk.start_q)
    q, u = recorded("cluttered_desk")[0]
    result = filt.step(q, u)
    assert np.isnan(result.h_values).any()  # the broad phase skipped rows
    assert np.isfinite(result.h).all()
