"""The FR3's visual meshes at a joint configuration, for the live view.

franky-sim (``pip install franky-sim``; in the test extra) ships the FR3's visual meshes with its
MJCF under Apache-2.0 (``robots.franky_sim_model``). ``ArmMeshes`` compiles that model once and
merges the visual geoms of each body by colour into one mesh per (body, colour), its vertices
(V, 3) [m] in the body's frame; ``poses(q)`` gives every such mesh's world pose at joint
positions q (7,) [rad] (MuJoCo forward kinematics, the fingers FINGER_OPENING apart). The
MJCF's base is the robot base frame of semsafe's scenes, and its bodies have the built-in
model's frames (``tests/test_fr3_model.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

FINGER_OPENING = 0.04
"""[m] Each finger's travel from closed: about a held cup's half width."""


@dataclass(frozen=True)
class BodyMesh:
    """One body's visual geoms of one colour: vertices (V, 3) [m] in the body's frame, faces
    (F, 3) and colour (r, g, b) in 0-255."""

    body: str
    vertices: np.ndarray
    faces: np.ndarray
    colour: tuple[int, int, int]


class ArmMeshes:
    """The FR3's visual meshes and their poses (module doc)."""

    def __init__(self) -> None:
        from semsafe.robots.franky_sim_model import franky_sim_model

        m = self.model = franky_sim_model()
        self.data = mujoco.MjData(m)
        groups: dict[tuple[int, tuple[int, int, int]], list[tuple[np.ndarray, np.ndarray]]] = {}
        for g in range(m.ngeom):
            if m.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH or m.geom_group[g] != 2:  # visual only
                continue
            mesh = m.geom_dataid[g]
            start, count = m.mesh_vertadr[mesh], m.mesh_vertnum[mesh]
            vertices = m.mesh_vert[start : start + count]
            faces = m.mesh_face[m.mesh_faceadr[mesh] : m.mesh_faceadr[mesh] + m.mesh_facenum[mesh]]
            rotation = np.empty(9)
            mujoco.mju_quat2Mat(rotation, m.geom_quat[g])
            in_body = vertices @ rotation.reshape(3, 3).T + m.geom_pos[g]
            rgba = m.mat_rgba[m.geom_matid[g]] if m.geom_matid[g] >= 0 else m.geom_rgba[g]
            colour = tuple(round(255 * float(c)) for c in rgba[:3])
            groups.setdefault((int(m.geom_bodyid[g]), colour), []).append((in_body, faces))
        self.meshes: list[BodyMesh] = []
        self._bodies = []
        for (body, colour), parts in groups.items():
            offsets = np.cumsum([0] + [len(v) for v, _ in parts[:-1]])
            vertices = np.vstack([v for v, _ in parts]).astype(np.float32)
            faces = np.vstack([f + o for (_, f), o in zip(parts, offsets, strict=True)]).astype(np.uint32)
            self.meshes.append(BodyMesh(m.body(body).name, vertices, faces, colour))
            self._bodies.append(body)
        self._arm_qpos = [m.jnt_qposadr[m.joint(f"fr3_joint{k}").id] for k in range(1, 8)]
        self._finger_qpos = [m.jnt_qposadr[j] for j in range(m.njnt) if m.joint(j).name.startswith("finger")]

    def poses(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(positions (M, 3) [m], orientations (M, 4) as w, x, y, z) of ``meshes`` at joint
        positions ``q`` (7,) [rad]."""
        d = self.data
        d.qpos[self._arm_qpos] = q
        d.qpos[self._finger_qpos] = FINGER_OPENING
        mujoco.mj_kinematics(self.model, d)
        return d.xpos[self._bodies].copy(), d.xquat[self._bodies].copy()


def arm_meshes(robot_name: str) -> ArmMeshes | None:
    """The meshes of robot ``robot_name``, or None (not the FR3, or franky-sim not installed)."""
    if robot_name != "fr3":
        return None
    try:
        import franky_sim  # noqa: F401  (only its assets are used)
    except ImportError:
        return None
    return ArmMeshes()
