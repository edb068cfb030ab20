"""The MuJoCo model of a scene: the arm under joint-velocity control, table, objects, held object.

Physics runs at 1 kHz (``timestep = 0.001``) with the implicit-fast integrator, gravity
compensation and contacts disabled: objects are static and every violation is measured
geometrically against ground truth, so the simulator's role is the arm's dynamics under its
velocity loop. The held object is a geom of the TCP's body (rigidly welded), drawn together
with its covering spheres; the arm's collision spheres are the geoms ``<body>_s<k>``.

An object that moves, appears or leaves (``world.object_motion``) is a mocap body at its pivot,
its parts its geoms; ``place_objects(model, data, scene, t)`` puts every such body where the
scene's truth has it at time t, and an absent one far below the table (out of every view).
"""

from __future__ import annotations

import mujoco
import numpy as np

from semsafe.geometry.rotations import matrix_to_quat
from semsafe.robots.kinematics import Kinematics
from semsafe.world.scene import Scene

_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
}
_COLORS = [
    (0.85, 0.35, 0.3, 1),
    (0.3, 0.55, 0.85, 1),
    (0.35, 0.7, 0.4, 1),
    (0.85, 0.7, 0.3, 1),
    (0.6, 0.4, 0.75, 1),
    (0.4, 0.75, 0.75, 1),
]


def _mj_size(shape: str, size: tuple[float, ...]) -> list[float]:
    if shape == "box":
        return [s / 2.0 for s in size]
    if shape == "cylinder":
        return [size[0], size[1] / 2.0, 0.0]
    return [size[0], 0.0, 0.0]


def build_model(scene: Scene, kinematics: Kinematics, physics_hz: float = 1000.0) -> mujoco.MjModel:
    """Compile the scene with the arm of ``kinematics`` (its MJCF and held-object spheres)."""
    return build_spec(scene, kinematics, physics_hz).compile()


def build_spec(scene: Scene, kinematics: Kinematics, physics_hz: float = 1000.0) -> mujoco.MjSpec:
    """``build_model``'s specification, before compiling (to add to it, e.g. a calibration board)."""
    spec = mujoco.MjSpec.from_string(kinematics.spec.mjcf)
    spec.option.timestep = 1.0 / physics_hz
    world = spec.worldbody
    world.add_light(pos=[0.4, -0.6, 2.0], dir=[0.0, 0.3, -1.0], diffuse=[0.8, 0.8, 0.8])
    world.add_light(pos=[-0.5, 0.5, 2.0], dir=[0.3, -0.3, -1.0], diffuse=[0.4, 0.4, 0.4])
    world.add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.7, 0.8, 0.02],
        pos=[0.35, 0.0, -0.0201],
        rgba=[0.55, 0.45, 0.35, 1],
        contype=0,
        conaffinity=0,
    )
    for i, ob in enumerate(scene.objects):
        parent, origin = world, np.zeros(3)
        if ob.motion.dynamic:
            origin = ob.motion.pivot
            parent = world.add_body(name=mocap_body(ob.name), mocap=True, pos=origin)
        for k, part in enumerate(ob.parts):
            parent.add_geom(
                name=f"{ob.name}/part{k}",
                type=_TYPES[part.shape],
                size=_mj_size(part.shape, part.size),
                pos=part.position - origin,
                quat=matrix_to_quat(part.rotation),
                rgba=_COLORS[i % len(_COLORS)],
                contype=0,
                conaffinity=0,
            )
    n_arm = len(kinematics.spec.spheres)
    if scene.held is not None:
        body_name, tcp_pos, tcp_rot = kinematics.tcp_frame()
        body = spec.body(body_name)
        body.add_geom(
            name="held",
            type=_TYPES[scene.held.shape],
            size=_mj_size(scene.held.shape, scene.held.size),
            pos=tcp_pos,
            quat=matrix_to_quat(tcp_rot),
            rgba=[0.2, 0.6, 0.95, 0.9],
            contype=0,
            conaffinity=0,
        )
        for s in kinematics.spheres[n_arm:]:
            body.add_geom(
                name=s.name,
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[s.radius, 0, 0],
                pos=list(s.pos),
                group=3,
                rgba=[0.2, 0.6, 0.95, 0.25],
                contype=0,
                conaffinity=0,
            )
    return spec


ABSENT_Z = -5.0
"""[m] Where an absent object's mocap body waits: below the table, out of every view."""


def mocap_body(name: str) -> str:
    """The mocap body of a moving object."""
    return f"moving/{name}"


def place_objects(model: mujoco.MjModel, data: mujoco.MjData, scene: Scene, t: float) -> None:
    """Put every moving object's mocap body where it is at time t [s] (module doc); call
    ``mujoco.mj_forward`` (or step) afterwards for the geoms' world poses."""
    for ob in scene.objects:
        if not ob.motion.dynamic:
            continue
        k = model.body(mocap_body(ob.name)).mocapid[0]
        offset, yaw = ob.motion.pose(t)
        position = ob.motion.pivot + offset
        if not ob.motion.is_present(t):
            position = np.array([position[0], position[1], ABSENT_Z])
        data.mocap_pos[k] = position
        data.mocap_quat[k] = [np.cos(yaw / 2.0), 0.0, 0.0, np.sin(yaw / 2.0)]


def sphere_geom_ids(model: mujoco.MjModel, kinematics: Kinematics) -> np.ndarray:
    """Geom ids (S,) of the collision spheres, in the order of ``kinematics.spheres``."""
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, s.name) for s in kinematics.spheres]
    if min(ids) < 0:
        missing = [s.name for s, i in zip(kinematics.spheres, ids, strict=True) if i < 0]
        raise RuntimeError(f"sphere geoms missing from the scene model: {missing}")
    return np.array(ids, dtype=int)
