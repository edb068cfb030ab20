"""Forward kinematics and Jacobians of the TCP and every collision sphere, in one call.

MuJoCo computes the body poses (``mj_kinematics``); the Jacobians of all points follow in one
vectorised expression from the joint axes ``z_j`` and anchors ``o_j`` in the world frame:

    J_p(p)[:, j] = z_j x (p - o_j)   (hinge j upstream of p),   z_j   (slide j upstream),
    J_r[:, j]    = z_j               (hinge j upstream of the TCP),

which is cheaper than one ``mj_jacSite`` call per point.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from semsafe.compiled import kernel
from semsafe.exceptions import InvalidInputError, RobotModelError
from semsafe.robots.spec import CollisionSphere, RobotSpec, held_object_spheres


class PointKinematicsArgs(NamedTuple):
    """What the compiled ``point_kinematics`` reads: MuJoCo's body poses (``xpos`` (B, 3),
    ``xmat`` (B, 9)) and joint frames (``xaxis``, ``xanchor`` (J, 3)), views that ``place``
    updates in place, and the model's fixed tables: each point's body and offset, the joints
    ``jids`` and whether each is a hinge, the mask of joints upstream of each point, and the
    TCP site's rotation in its body."""

    xpos: np.ndarray
    xmat: np.ndarray
    bodies: np.ndarray
    offsets: np.ndarray
    xaxis: np.ndarray
    xanchor: np.ndarray
    jids: np.ndarray
    is_hinge: np.ndarray
    mask: np.ndarray
    R_site: np.ndarray


@dataclass
class KinematicsState:
    """Kinematic quantities at one configuration (world frame, metres, radians).

    Attributes:
        q: Joint positions (n,).
        p_spheres: Sphere centres (S, 3).
        J_spheres: Translational Jacobians of the sphere centres (S, 3, n).
        p_tcp: TCP position (3,).
        R_tcp: TCP orientation (3, 3), columns = TCP axes in the world.
        J_tcp: TCP Jacobian (6, n): rows 0-2 translational, 3-5 rotational (world frame).
        p_joints: Joint anchors (n, 3): a point on each joint's axis.
    """

    q: np.ndarray
    p_spheres: np.ndarray
    J_spheres: np.ndarray
    p_tcp: np.ndarray
    R_tcp: np.ndarray
    J_tcp: np.ndarray
    p_joints: np.ndarray


class Kinematics:
    """Kinematics of an arm and its collision spheres (the held object's spheres included)."""

    def __init__(self, spec: RobotSpec, extra_spheres: tuple[CollisionSphere, ...] = ()) -> None:
        """Args: the arm's spec and extra spheres (the held object's) on its bodies."""
        self.spec = spec
        self.model = mujoco.MjModel.from_xml_string(spec.mjcf)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.spheres = tuple(spec.spheres) + tuple(extra_spheres)
        jids = []
        for name in spec.joints:
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
            if jid < 0:
                raise RobotModelError(f"joint {name!r} is not in the model")
            if int(m.jnt_type[jid]) not in (
                int(mujoco.mjtJoint.mjJNT_HINGE),
                int(mujoco.mjtJoint.mjJNT_SLIDE),
            ):
                raise RobotModelError(f"joint {name!r} must be a hinge or slide joint")
            jids.append(jid)
        self._jids = np.array(jids, dtype=np.int64)
        self._qadr = m.jnt_qposadr[self._jids]
        first = int(self._qadr[0]) if self._qadr.size else 0
        if np.array_equal(self._qadr, np.arange(first, first + self._qadr.size)):
            self._qadr = slice(first, first + self._qadr.size)  # the usual case: a faster copy
        self._is_hinge = (m.jnt_type[self._jids] == int(mujoco.mjtJoint.mjJNT_HINGE)).astype(float)
        self._tcp = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, spec.tcp_site)
        if self._tcp < 0:
            raise RobotModelError(f"TCP site {spec.tcp_site!r} is not in the model")
        bids = []
        for s in self.spheres:
            bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, s.body)
            if bid < 0:
                raise RobotModelError(f"sphere {s.name!r} names unknown body {s.body!r}")
            bids.append(bid)
        self._sphere_bodies = np.array(bids, dtype=int)
        self._offsets = np.array([s.pos for s in self.spheres], float).reshape(-1, 3)
        self.radii = np.array([s.radius for s in self.spheres], float)
        joint_bodies = m.jnt_bodyid[self._jids]
        self._mask = np.array([[self._is_ancestor(jb, b) for jb in joint_bodies] for b in bids], float)
        self._mask_tcp = np.array(
            [self._is_ancestor(jb, m.site_bodyid[self._tcp]) for jb in joint_bodies], float
        )
        tcp_body = int(m.site_bodyid[self._tcp])
        self._point_bodies = np.append(self._sphere_bodies, tcp_body).astype(np.int64)
        self._point_offsets = np.vstack([self._offsets, m.site_pos[self._tcp]])
        self._point_mask = np.vstack([self._mask, self._mask_tcp])
        self._R_site = np.zeros(9)
        mujoco.mju_quat2Mat(self._R_site, m.site_quat[self._tcp])
        self._R_site = self._R_site.reshape(3, 3)
        n_arm = len(spec.spheres)
        last_link = max((s.link_index for s in self.spheres), default=0)
        self.self_pairs: tuple[tuple[int, int], ...] = tuple(spec.self_pairs) + tuple(
            (h, s)
            for h in range(n_arm, len(self.spheres))
            for s in range(n_arm)
            if last_link - self.spheres[s].link_index >= spec.self_link_gap
        )
        """Sphere pairs that may not overlap: the spec's, plus held-object spheres (extra
        spheres, counted as the last link) vs arm spheres ``self_link_gap`` links away."""

    def _is_ancestor(self, ancestor: int, body: int) -> bool:
        while body > 0:
            if body == ancestor:
                return True
            body = self.model.body_parentid[body]
        return ancestor == 0

    def tcp_frame(self) -> tuple[str, np.ndarray, np.ndarray]:
        """(body name, position (3,) [m], rotation (3, 3)) of the TCP site in its body."""
        m = self.model
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, m.site_quat[self._tcp])
        body = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.site_bodyid[self._tcp]))
        return body, m.site_pos[self._tcp].copy(), rot.reshape(3, 3)

    @functools.cached_property
    def hinge_chain_upstream(self) -> np.ndarray | None:
        """(S, n): 1 where joint j moves sphere s, for a chain of hinges listed base to tip
        (each row ones, then zeros); None for any other arm (``DiscreteMargin.path_deviation``
        holds only for such a chain)."""
        prefix = np.all(np.diff(self._mask, axis=1) <= 0) if self._mask.size else True
        return self._mask.copy() if prefix and np.all(self._is_hinge == 1.0) else None

    @property
    def dof(self) -> int:
        """Number of controlled joints n."""
        return len(self._jids)

    def sphere_index(self, name: str) -> int:
        """Index of a sphere by name."""
        for i, s in enumerate(self.spheres):
            if s.name == name:
                return i
        raise RobotModelError(f"no collision sphere named {name!r}")

    def compute(self, q: np.ndarray) -> KinematicsState:
        """All positions and Jacobians at ``q`` (n,) [rad]."""
        if not (type(q) is np.ndarray and q.dtype == np.float64):
            q = np.asarray(q, dtype=float)
        if q.shape != (self.dof,) or not np.isfinite(q).all():
            raise InvalidInputError(f"q must be {self.dof} finite values, got shape {q.shape}")
        self.place(q)
        return self.state_from(q, *point_kinematics(*self.point_kinematics_args))

    def place(self, q: np.ndarray) -> None:
        """Put the model at ``q`` (n,) [rad], finite and checked: MuJoCo's body poses, which
        ``point_kinematics_args`` read."""
        self.data.qpos[self._qadr] = q
        mujoco.mj_kinematics(self.model, self.data)

    @functools.cached_property
    def point_kinematics_args(self) -> PointKinematicsArgs:
        """The arguments of the compiled ``point_kinematics`` (MuJoCo's body poses are views
        into its data, which ``place`` updates in place: built once)."""
        d = self.data
        return PointKinematicsArgs(
            d.xpos,
            d.xmat,
            self._point_bodies,
            self._point_offsets,
            d.xaxis,
            d.xanchor,
            self._jids,
            self._is_hinge,
            self._point_mask,
            self._R_site,
        )

    @staticmethod
    def state_from(q, p_all, J_all, R_tcp, J_tcp, anchors) -> KinematicsState:
        """The ``KinematicsState`` of ``point_kinematics``'s outputs at ``q``."""
        return KinematicsState(q.copy(), p_all[:-1], J_all[:-1], p_all[-1], R_tcp, J_tcp, anchors)


@kernel
def point_kinematics(xpos, xmat, bodies, offsets, xaxis, xanchor, jids, is_hinge, mask, R_site):
    """Points p (P, 3) at ``offsets`` in ``bodies``, their Jacobians (P, 3, n), for the last
    point (the TCP) its rotation (3, 3) = R_body R_site and full Jacobian (6, n), and the joint
    anchors (n, 3) [m] (a copy: the outputs stay valid once MuJoCo's data moves on).

    Column j is z_j x (p - o_j) for a hinge and z_j for a slide, zero where joint j is not
    upstream of the point (``mask``); the TCP's rotational column is z_j for an upstream hinge.
    """
    npts = bodies.size
    n = jids.size
    p = np.empty((npts, 3))
    J = np.zeros((npts, 3, n))
    for s in range(npts):
        b = bodies[s]
        for i in range(3):
            p[s, i] = xpos[b, i] + (
                xmat[b, 3 * i] * offsets[s, 0]
                + xmat[b, 3 * i + 1] * offsets[s, 1]
                + xmat[b, 3 * i + 2] * offsets[s, 2]
            )
        for j in range(n):
            if mask[s, j] == 0.0:
                continue
            jid = jids[j]
            z0, z1, z2 = xaxis[jid, 0], xaxis[jid, 1], xaxis[jid, 2]
            if is_hinge[j] == 1.0:
                r0 = p[s, 0] - xanchor[jid, 0]
                r1 = p[s, 1] - xanchor[jid, 1]
                r2 = p[s, 2] - xanchor[jid, 2]
                J[s, 0, j] = z1 * r2 - z2 * r1
                J[s, 1, j] = z2 * r0 - z0 * r2
                J[s, 2, j] = z0 * r1 - z1 * r0
            else:
                J[s, 0, j], J[s, 1, j], J[s, 2, j] = z0, z1, z2
    t = npts - 1
    bt = bodies[t]
    R = np.empty((3, 3))
    for i in range(3):
        for k in range(3):
            R[i, k] = (
                xmat[bt, 3 * i] * R_site[0, k]
                + xmat[bt, 3 * i + 1] * R_site[1, k]
                + xmat[bt, 3 * i + 2] * R_site[2, k]
            )
    J_tcp = np.zeros((6, n))
    for j in range(n):
        for i in range(3):
            J_tcp[i, j] = J[t, i, j]
            if is_hinge[j] == 1.0 and mask[t, j] != 0.0:
                J_tcp[3 + i, j] = xaxis[jids[j], i]
    anchors = np.empty((n, 3))
    for j in range(n):
        for i in range(3):
            anchors[j, i] = xanchor[jids[j], i]
    return p, J, R, J_tcp, anchors


def kinematics_holding(
    spec: RobotSpec, held_shape: str | None = None, held_size: tuple[float, ...] = ()
) -> tuple[Kinematics, list[int]]:
    """The arm's kinematics with the held object's covering spheres (``held_object_spheres``)
    at the TCP, and the indices of those spheres; no held object when ``held_shape`` is None."""
    held: tuple[CollisionSphere, ...] = ()
    if held_shape is not None:
        body, tcp_pos, tcp_rot = Kinematics(spec).tcp_frame()
        last_link = max(sp.link_index for sp in spec.spheres)
        held = held_object_spheres(held_shape, held_size, body, tcp_pos, tcp_rot, last_link)
    n_arm = len(spec.spheres)
    return Kinematics(spec, held), list(range(n_arm, n_arm + len(held)))
