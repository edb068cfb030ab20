"""The built-in FR3 against the FR3 description franky-sim ships (issue 17)."""

from __future__ import annotations

import os

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from semsafe.robots.fr3 import BODIES, SPHERES, fr3_spec
from semsafe.robots.franky_sim_model import body_name, body_surface_points, franky_sim_model
from semsafe.robots.kinematics import Kinematics
from semsafe.robots.sphere_fit import coverage

SPEC = fr3_spec()
CONFIGS = [
    SPEC.q_home,
    np.array([0.5, 0.2, -0.3, -1.8, 0.4, 2.2, -0.5]),
    np.array([-1.2, 0.9, 1.1, -1.1, -2.0, 3.5, 2.4]),
]


def test_link_frames_joint_axes_and_limits_match_franky_sim():
    theirs, ours = franky_sim_model(), mujoco.MjModel.from_xml_string(SPEC.mjcf)
    d_theirs, d_ours = mujoco.MjData(theirs), mujoco.MjData(ours)
    for j in range(7):
        lo, hi = theirs.jnt_range[theirs.joint(f"fr3_joint{j + 1}").id]
        assert (SPEC.q_min[j], SPEC.q_max[j]) == pytest.approx((lo, hi), abs=1e-4)
    for q in CONFIGS:
        for j in range(7):
            d_theirs.qpos[theirs.joint(f"fr3_joint{j + 1}").qposadr[0]] = q[j]
            d_ours.qpos[ours.joint(SPEC.joints[j]).qposadr[0]] = q[j]
        mujoco.mj_kinematics(theirs, d_theirs)
        mujoco.mj_kinematics(ours, d_ours)
        for body in BODIES[1:]:
            a, b = d_theirs.body(body_name(body)), d_ours.body(body)
            assert np.allclose(a.xpos, b.xpos, atol=1e-6) and np.allclose(a.xmat, b.xmat, atol=1e-6), body
        for j in range(7):
            axis_theirs = d_theirs.xaxis[theirs.joint(f"fr3_joint{j + 1}").id]
            assert np.allclose(axis_theirs, d_ours.xaxis[ours.joint(SPEC.joints[j]).id], atol=1e-6)


def test_the_collision_spheres_cover_the_link_meshes():
    rng = np.random.default_rng(12345)  # samples the fit never saw
    for body in BODIES:
        points = body_surface_points(body, 4000, rng)
        spheres = np.array(SPHERES[body])
        covered, gap = coverage(points, spheres[:, :3], spheres[:, 3])
        assert covered > 0.999 and gap < 0.002, (body, covered, gap)


def test_the_tcp_is_frankys_end_effector(franky_sim):
    import franky

    from semsafe.robots.franky_robot import thread_scheduling_kept

    with thread_scheduling_kept():  # the suite's later tests stay out of real-time priority
        robot = franky.Robot("127.0.0.1", realtime_config=franky.RealtimeConfig.Ignore)
    assert os.sched_getscheduler(0) not in (os.SCHED_FIFO, os.SCHED_RR)
    kin = Kinematics(SPEC)
    for q in CONFIGS[:2]:
        robot.move(franky.JointMotion(q.tolist()))
        state = robot.state
        ours = kin.compute(np.array(state.q_d))  # the pose libfranka reports is the desired q's
        pose = state.O_T_EE
        assert np.allclose(ours.p_tcp, pose.translation, atol=1e-5)
        R_theirs = Rotation.from_quat(pose.quaternion).as_matrix()
        assert np.allclose(ours.R_tcp, R_theirs, atol=1e-5)
