"""The built-in Franka Research 3: kinematics from Franka's published parameters.

Frames follow Franka's modified Denavit-Hartenberg table (Craig's convention: the transform
from frame i-1 to frame i is ``Rot_x(alpha) Trans_x(a) Trans_z(d) Rot_z(theta_i)``):

=====  =========  ======  ========
joint  a [m]      d [m]   alpha
=====  =========  ======  ========
1      0          0.333   0
2      0          0       -pi/2
3      0          0.316   pi/2
4      0.0825     0       pi/2
5      -0.0825    0.384   -pi/2
6      0          0       pi/2
7      0.088      0       pi/2
flange 0          0.107   0
=====  =========  ======  ========

The TCP of the Franka Hand lies 0.1034 m past the flange, turned by -pi/4 about z. Joint
limits are the FR3 datasheet values. Link geometry is a set of collision spheres placed by hand
over the links' outer shells; MuJoCo shows them and the filter uses the very same spheres.
Masses are rough and only matter for the simulated velocity loop (gravity is compensated).
"""

from __future__ import annotations

import numpy as np

from semsafe.robots.spec import CollisionSphere, RobotSpec

DH_TABLE = (
    # (a, d, alpha) per joint 1..7
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -np.pi / 2),
    (0.0, 0.316, np.pi / 2),
    (0.0825, 0.0, np.pi / 2),
    (-0.0825, 0.384, -np.pi / 2),
    (0.0, 0.0, np.pi / 2),
    (0.088, 0.0, np.pi / 2),
)
FLANGE_D = 0.107
TCP_OFFSET = 0.1034
Q_MIN = np.array([-2.7437, -1.7837, -2.9007, -3.0421, -2.8065, 0.5445, -3.0159])
Q_MAX = np.array([2.7437, 1.7837, 2.9007, -0.1518, 2.8065, 4.5169, 3.0159])
V_MAX = np.array([2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26])
Q_HOME = np.array([0.0, -0.7, 0.0, -2.4, 0.0, 1.7, np.pi / 4])
LINK_MASSES = (2.9, 2.7, 2.7, 2.4, 2.4, 2.6, 1.5, 0.6, 0.7)

# Collision spheres per body: (x, y, z, radius) in the body's DH frame [m].
SPHERES: dict[str, tuple[tuple[float, float, float, float], ...]] = {
    "link0": ((0.0, 0.0, 0.06, 0.10), (-0.08, 0.0, 0.07, 0.08)),
    "link1": ((0.0, 0.0, -0.18, 0.08), (0.0, 0.0, -0.09, 0.08)),
    "link2": ((0.0, 0.0, 0.0, 0.085), (0.0, -0.11, 0.0, 0.07), (0.0, -0.2, 0.0, 0.065)),
    "link3": ((0.0, 0.0, -0.1, 0.07), (0.075, 0.0, 0.0, 0.07)),
    "link4": ((0.0, 0.0, 0.0, 0.07), (-0.075, 0.1, 0.0, 0.065)),
    "link5": (
        (0.0, 0.0, -0.23, 0.06),
        (0.0, 0.05, -0.15, 0.055),
        (0.0, 0.05, -0.08, 0.05),
        (0.0, 0.0, 0.0, 0.06),
    ),
    "link6": ((0.0, 0.0, 0.0, 0.06), (0.085, 0.0, 0.0, 0.055)),
    "link7": ((0.0, 0.0, 0.06, 0.05),),
    "hand": (
        (0.0, 0.0, 0.02, 0.045),
        (0.0, 0.065, 0.025, 0.035),
        (0.0, -0.065, 0.025, 0.035),
        (0.0, 0.02, 0.085, 0.02),
        (0.0, -0.02, 0.085, 0.02),
    ),
}
BODIES = ("link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand")


def _rx_quat(alpha: float) -> str:
    return f"{np.cos(alpha / 2):.12g} {np.sin(alpha / 2):.12g} 0 0"


def _sphere_geoms(body: str) -> str:
    return "".join(
        f'<geom name="{body}_s{k}" type="sphere" size="{r}" pos="{x} {y} {z}" group="3" '
        f'contype="0" conaffinity="0" rgba="0.95 0.95 0.95 1"/>'
        for k, (x, y, z, r) in enumerate(SPHERES[body])
    )


def fr3_mjcf() -> str:
    """MJCF text of the FR3 arm with hand: bodies ``link0``..``link7``, ``hand``, site ``tcp``.

    Joints are plain hinges without limits (the filter enforces them, and the evaluation counts
    how often an unfiltered command would break them); velocity actuators ``a1``..``a7`` give
    the joint-velocity interface the paper assumes; every body is gravity compensated.
    """
    inner = f'<site name="tcp" pos="0 0 {TCP_OFFSET}" size="0.005"/>{_sphere_geoms("hand")}'
    hand = (
        f'<body name="hand" pos="0 0 {FLANGE_D}" euler="0 0 {-np.pi / 4:.12g}" gravcomp="1">'
        f'<inertial pos="0 0 0.03" mass="{LINK_MASSES[8]}" diaginertia="0.002 0.002 0.001"/>'
        f"{inner}</body>"
    )
    body = hand
    for i in range(7, 0, -1):
        a, d, alpha = DH_TABLE[i - 1]
        pos = np.array([a, -np.sin(alpha) * d, np.cos(alpha) * d])
        body = (
            f'<body name="link{i}" pos="{pos[0]:.12g} {pos[1]:.12g} {pos[2]:.12g}" '
            f'quat="{_rx_quat(alpha)}" gravcomp="1">'
            f'<inertial pos="0 0 0" mass="{LINK_MASSES[i]}" diaginertia="0.02 0.02 0.01"/>'
            f'<joint name="joint{i}" axis="0 0 1" damping="0.0" armature="0.1"/>'
            f"{_sphere_geoms(f'link{i}')}{body}</body>"
        )
    actuators = "".join(
        f'<velocity name="a{i}" joint="joint{i}" kv="2000" ctrlrange="{-V_MAX[i - 1]} {V_MAX[i - 1]}"/>'
        for i in range(1, 8)
    )
    return (
        '<mujoco model="fr3"><compiler angle="radian" autolimits="true"/>'
        '<option timestep="0.001" integrator="implicitfast"><flag contact="disable"/></option>'
        '<worldbody><body name="link0" gravcomp="1">'
        f'<inertial pos="0 0 0.05" mass="{LINK_MASSES[0]}" diaginertia="0.02 0.02 0.02"/>'
        f"{_sphere_geoms('link0')}{body}</body></worldbody>"
        f"<actuator>{actuators}</actuator></mujoco>"
    )


def _spheres() -> tuple[CollisionSphere, ...]:
    return tuple(
        CollisionSphere(f"{body}_s{k}", body, (x, y, z), r, link_index)
        for link_index, body in enumerate(BODIES)
        for k, (x, y, z, r) in enumerate(SPHERES[body])
    )


def self_collision_pairs(
    spheres: tuple[CollisionSphere, ...], link_gap: int = 3
) -> tuple[tuple[int, int], ...]:
    """Pairs of spheres whose bodies are at least ``link_gap`` links apart."""
    return tuple(
        (i, j)
        for i in range(len(spheres))
        for j in range(i + 1, len(spheres))
        if abs(spheres[i].link_index - spheres[j].link_index) >= link_gap
    )


def fr3_spec() -> RobotSpec:
    """The built-in FR3 with hand."""
    spheres = _spheres()
    return RobotSpec(
        name="fr3",
        mjcf=fr3_mjcf(),
        joints=tuple(f"joint{i}" for i in range(1, 8)),
        tcp_site="tcp",
        q_min=Q_MIN,
        q_max=Q_MAX,
        v_max=V_MAX,
        q_home=Q_HOME,
        spheres=spheres,
        self_pairs=self_collision_pairs(spheres),
        table_exempt=frozenset(s.name for s in spheres if s.body in ("link0", "link1")),
        reach=1.3,
    )
