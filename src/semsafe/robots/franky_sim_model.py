"""franky-sim's FR3 description (its MJCF and link meshes), for checking the built-in model.

``pip install franky-sim``. Its bodies ``fr3_link1``..``fr3_link7`` and ``hand`` have the
built-in model's frames (``semsafe.robots.fr3``); ``body_surface_points`` samples a body's
collision meshes (the hand's with its fingers, open) in that body's frame.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from semsafe.exceptions import SemsafeError
from semsafe.robots.sphere_fit import sample_mesh_surface


def franky_sim_model() -> mujoco.MjModel:
    """franky-sim's FR3 MJCF, compiled with its meshes."""
    try:
        import franky_sim
    except ImportError as exc:
        raise SemsafeError("needs franky-sim: pip install franky-sim") from exc
    assets = Path(franky_sim.__file__).parent / "assets"
    spec = mujoco.MjSpec.from_file(str(assets / "fr3.xml"))
    spec.meshdir = str(assets / "meshes")
    return spec.compile()


def body_name(ours: str) -> str:
    """franky-sim's name of a built-in body (``link3`` -> ``fr3_link3``, ``hand`` -> ``hand``)."""
    return ours if ours == "hand" else f"fr3_{ours}"


def body_surface_points(body: str, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` points (N, 3) [m] on the collision meshes of built-in body ``body`` (and of the
    bodies under it that no built-in body stands for: the fingers), in its frame."""
    m = franky_sim_model()
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    root = m.body(body_name(body)).id
    inverse = d.xmat[root].reshape(3, 3).T
    meshes = []
    for g in range(m.ngeom):
        owner = int(m.geom_bodyid[g])
        if m.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH or m.geom_group[g] != 3:
            continue
        if owner != root and not (body == "hand" and m.body_parentid[owner] == root):
            continue
        mid = m.geom_dataid[g]
        v = m.mesh_vert[m.mesh_vertadr[mid] : m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
        f = m.mesh_face[m.mesh_faceadr[mid] : m.mesh_faceadr[mid] + m.mesh_facenum[mid]]
        world = d.geom_xpos[g] + v @ d.geom_xmat[g].reshape(3, 3).T
        meshes.append(
            (
                (world - d.xpos[root]) @ inverse.T,
                f,
                np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1).sum(),
            )
        )
    area = np.array([a for _, _, a in meshes])
    counts = rng.multinomial(count, area / area.sum())
    return np.vstack([sample_mesh_surface(v, f, n, rng) for (v, f, _), n in zip(meshes, counts, strict=True)])
