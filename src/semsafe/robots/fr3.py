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
limits are the FR3 datasheet values. Link geometry is a set of collision spheres that cover the
FR3's collision meshes (``tools/fit_fr3_spheres.py``); MuJoCo shows them and the filter uses
the very same spheres.
Masses are rough and only matter for the simulated velocity loop (gravity is compensated).
"""

from __future__ import annotations

import numpy as np

from semsafe.robots.spec import SERVO_KV, CollisionSphere, RobotSpec, self_collision_pairs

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

# Collision spheres per body: (x, y, z, radius) in the body's DH frame [m], fitted to cover the
# FR3 collision meshes franky-sim ships (tools/fit_fr3_spheres.py: all of their surface).
SPHERES: dict[str, tuple[tuple[float, float, float, float], ...]] = {
    "link0": (
        (-0.097, -0.0004, 0.0699, 0.1247),
        (0.0139, 0.0, 0.0701, 0.1246),
    ),
    "link1": (
        (0.0003, -0.0008, -0.1384, 0.0794),
        (0.0002, -0.0461, -0.0835, 0.0835),
        (-0.0001, -0.065, 0.0024, 0.0872),
    ),
    "link2": (
        (0.0005, -0.1401, 0.0012, 0.0796),
        (0.0, 0.0034, 0.0645, 0.0868),
        (0.0001, -0.0844, 0.0481, 0.0847),
    ),
    "link3": (
        (0.0856, 0.056, -0.006, 0.0837),
        (0.0157, -0.0007, -0.072, 0.0882),
        (0.0082, 0.0314, -0.0054, 0.078),
    ),
    "link4": (
        (-0.0057, 0.0036, 0.0297, 0.0696),
        (-0.0078, 0.006, 0.0812, 0.0664),
        (-0.0757, 0.0663, -0.0, 0.0869),
    ),
    "link5": (
        (-0.0003, 0.0462, 0.0003, 0.0586),
        (0.0003, 0.0507, -0.223, 0.0765),
        (-0.0007, 0.0857, -0.0865, 0.0603),
        (0.0003, -0.0166, -0.2138, 0.0772),
        (-0.0, 0.0541, -0.1543, 0.0656),
        (0.0002, 0.1023, 0.003, 0.0604),
    ),
    "link6": (
        (0.0797, -0.0155, 0.003, 0.066),
        (0.0024, 0.0049, 0.0187, 0.0653),
        (0.0742, 0.0473, 0.0022, 0.0648),
    ),
    "link7": (
        (0.0354, 0.0364, 0.0776, 0.0515),
        (0.0014, 0.0005, 0.0777, 0.058),
    ),
    "hand": (
        (-0.0001, 0.0735, 0.0419, 0.0405),
        (0.0, -0.0291, 0.0339, 0.0437),
        (0.0, 0.0194, 0.0426, 0.0435),
        (-0.0, -0.0008, 0.0845, 0.0366),
        (0.0001, -0.0007, 0.0008, 0.046),
        (0.0001, -0.0686, -0.0028, 0.0434),
        (-0.0002, -0.0766, 0.0393, 0.042),
        (-0.0001, 0.0645, 0.0074, 0.0458),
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
        f'<velocity name="a{i}" joint="joint{i}" kv="{SERVO_KV:g}" '
        f'ctrlrange="{-V_MAX[i - 1]} {V_MAX[i - 1]}"/>'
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
