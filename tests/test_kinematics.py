"""FR3 kinematics: known poses, Jacobians of every sphere and the TCP against finite
differences, held-object spheres cover the object, other arms from MJCF."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from semsafe.exceptions import InvalidInputError, RobotModelError
from semsafe.geometry.rotations import rotation_log
from semsafe.robots.fr3 import Q_MAX, Q_MIN, fr3_spec
from semsafe.robots.kinematics import Kinematics
from semsafe.robots.spec import RobotSpec, held_object_spheres

SPEC = fr3_spec()
KIN = Kinematics(SPEC)
configs = st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7).map(
    lambda f: Q_MIN + np.array(f) * (Q_MAX - Q_MIN)
)


def test_zero_configuration_tcp_matches_the_dh_table():
    state = KIN.compute(np.zeros(7))
    np.testing.assert_allclose(state.p_tcp, [0.088, 0.0, 0.333 + 0.316 + 0.384 - 0.107 - 0.1034], atol=1e-12)
    np.testing.assert_allclose(state.R_tcp[:, 2], [0, 0, -1], atol=1e-12)  # gripper points down


def test_home_is_inside_the_limits_and_self_collision_free():
    state = KIN.compute(SPEC.q_home)
    r = KIN.radii
    for i, j in SPEC.self_pairs:
        assert np.linalg.norm(state.p_spheres[i] - state.p_spheres[j]) > r[i] + r[j]


@given(configs)
def test_sphere_and_tcp_jacobians_match_finite_differences(q):
    state = KIN.compute(q)
    h = 1e-6
    J_fd = np.zeros_like(state.J_spheres)
    Jp_fd = np.zeros((3, 7))
    Jr_fd = np.zeros((3, 7))
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = h
        plus, minus = KIN.compute(q + dq), KIN.compute(q - dq)
        J_fd[:, :, j] = (plus.p_spheres - minus.p_spheres) / (2 * h)
        Jp_fd[:, j] = (plus.p_tcp - minus.p_tcp) / (2 * h)
        Jr_fd[:, j] = rotation_log(plus.R_tcp @ minus.R_tcp.T) / (2 * h)
    np.testing.assert_allclose(state.J_spheres, J_fd, atol=1e-7)
    np.testing.assert_allclose(state.J_tcp[:3], Jp_fd, atol=1e-7)
    np.testing.assert_allclose(state.J_tcp[3:], Jr_fd, atol=1e-6)


@pytest.mark.parametrize(
    ("shape", "size"),
    [("cylinder", (0.04, 0.10)), ("box", (0.02, 0.03, 0.18)), ("sphere", (0.05,))],
)
def test_held_object_spheres_cover_the_object(shape, size):
    body, pos, rot = KIN.tcp_frame()
    spheres = held_object_spheres(shape, size, body, pos, rot, 8)
    rng = np.random.default_rng(0)
    if shape == "cylinder":
        r, length = size
        ang = rng.uniform(0, 2 * np.pi, 2000)
        local = np.stack([r * np.cos(ang), r * np.sin(ang), rng.uniform(-length / 2, length / 2, 2000)], 1)
    elif shape == "box":
        local = rng.choice([-0.5, 0.5], size=(2000, 3)) * np.array(size)
        local[:, 2] = rng.uniform(-size[2] / 2, size[2] / 2, 2000)
    else:
        local = rng.normal(size=(2000, 3))
        local *= size[0] / np.linalg.norm(local, axis=1, keepdims=True)
    points_body = pos + local @ rot.T
    centres = np.array([s.pos for s in spheres])
    radii = np.array([s.radius for s in spheres])
    dist = np.linalg.norm(points_body[:, None] - centres[None], axis=2) - radii[None]
    assert np.all(dist.min(axis=1) <= 1e-12)


def test_extra_spheres_follow_the_tcp_body():
    body, pos, rot = KIN.tcp_frame()
    held = held_object_spheres("sphere", (0.03,), body, pos, rot, 8)
    kin = Kinematics(SPEC, held)
    state = kin.compute(SPEC.q_home)
    np.testing.assert_allclose(state.p_spheres[-1], state.p_tcp, atol=1e-12)
    assert len(kin.self_pairs) > len(SPEC.self_pairs)


def test_bad_configurations_are_rejected():
    with pytest.raises(InvalidInputError):
        KIN.compute(np.zeros(6))
    with pytest.raises(InvalidInputError):
        KIN.compute(np.full(7, np.nan))


TWO_LINK = """
<mujoco><worldbody><body name="base">
  <body name="l1" pos="0 0 0.1"><joint name="a" axis="0 0 1"/>
    <geom type="capsule" size="0.02" fromto="0 0 0 0.3 0 0"/>
    <body name="l2" pos="0.3 0 0"><joint name="b" axis="0 1 0"/><joint name="c" type="slide" axis="1 0 0"/>
      <geom type="sphere" size="0.02"/><site name="tip" pos="0.2 0 0"/>
    </body></body></body></worldbody></mujoco>
"""


def test_any_mjcf_arm_with_hinge_and_slide_joints():
    from semsafe.robots.spec import CollisionSphere

    spec = RobotSpec(
        "two",
        TWO_LINK,
        ("a", "b", "c"),
        "tip",
        np.array([-3, -3, -0.1]),
        np.array([3, 3, 0.1]),
        np.ones(3),
        np.zeros(3),
        (CollisionSphere("s", "l2", (0.1, 0, 0), 0.02, 2),),
        (),
    )
    kin = Kinematics(spec)
    q = np.array([0.3, -0.4, 0.05])
    state = kin.compute(q)
    h = 1e-6
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = h
        fd = (kin.compute(q + dq).p_tcp - kin.compute(q - dq).p_tcp) / (2 * h)
        np.testing.assert_allclose(state.J_tcp[:3, j], fd, atol=1e-7)
    np.testing.assert_allclose(state.J_tcp[3:, 2], 0.0)  # a slide joint does not rotate
    with pytest.raises(RobotModelError, match="not in the model"):
        Kinematics(
            RobotSpec(
                "two",
                TWO_LINK,
                ("a", "zz", "c"),
                "tip",
                -np.ones(3),
                np.ones(3),
                np.ones(3),
                np.zeros(3),
                (),
                (),
            )
        )


def test_urdf_arm_from_a_spec_file():
    from pathlib import Path

    from semsafe.robots.loader import load_robot

    spec = load_robot(Path(__file__).parent / "data" / "two_link.yaml")
    np.testing.assert_allclose(spec.q_min, [-2.0, -2.5])  # from the URDF limits
    kin = Kinematics(spec)
    np.testing.assert_allclose(kin.compute(np.zeros(2)).p_tcp, [0, 0, 0.9], atol=1e-12)
    q = np.array([0.4, -0.7])
    state = kin.compute(q)
    fd = np.stack(
        [(kin.compute(q + 1e-6 * e).p_tcp - kin.compute(q - 1e-6 * e).p_tcp) / 2e-6 for e in np.eye(2)],
        1,
    )
    np.testing.assert_allclose(state.J_tcp[:3], fd, atol=1e-7)


def test_bad_robot_spec_names_the_problem(tmp_path):
    from semsafe.robots.loader import load_robot

    bad = tmp_path / "bad.yaml"
    bad.write_text("model: missing.urdf\njoints: [a]\ntcp: {body: b}\nhome: [0]\nv_max: [1]\nspheres: []\n")
    with pytest.raises(RobotModelError, match="cannot load model"):
        load_robot(bad)
    bad.write_text("modle: x\n")
    with pytest.raises(RobotModelError, match="modle: unknown field"):
        load_robot(bad)


def test_reach_bounds_every_anchor_to_point_distance():
    """The discrete-time margin needs spec.reach >= ||p - o_j|| for every upstream joint j."""
    body, pos, rot = KIN.tcp_frame()
    kin = Kinematics(SPEC, held_object_spheres("box", (0.02, 0.03, 0.18), body, pos, rot, 8))
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(2000):
        state = kin.compute(Q_MIN + rng.random(7) * (Q_MAX - Q_MIN))
        anchors = kin.data.xanchor[kin._jids]
        worst = max(worst, float(np.linalg.norm(state.p_spheres[:, None] - anchors[None], axis=2).max()))
    assert worst < SPEC.reach
