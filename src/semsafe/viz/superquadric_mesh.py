"""Triangle meshes of superquadrics, for drawing envelopes (the web viewer).

The surface of a superquadric (``semsafe.geometry.shapes.superquadric``) is parametrised by
eta in [-pi/2, pi/2] and omega in [-pi, pi):

    x = a_x c(eta)^eps1 c(omega)^eps2,  y = a_y c(eta)^eps1 s(omega)^eps2,  z = a_z s(eta)^eps1,

with c(t)^e = sign(cos t) |cos t|^e (s likewise), then rotated and moved to the world.
"""

from __future__ import annotations

import numpy as np

from semsafe.geometry.shapes.superquadric import Superquadric


def _signed_power(x: np.ndarray, e: float) -> np.ndarray:
    return np.sign(x) * np.abs(x) ** e


def superquadric_mesh(sq: Superquadric, rings: int = 16, segments: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) [m] in the world and triangles (F, 3) of the surface (module doc)."""
    e1, e2 = sq.epsilon
    eta = np.linspace(-np.pi / 2, np.pi / 2, rings + 1)
    omega = np.linspace(-np.pi, np.pi, segments, endpoint=False)
    ce, se = _signed_power(np.cos(eta), e1), _signed_power(np.sin(eta), e1)
    co, so = _signed_power(np.cos(omega), e2), _signed_power(np.sin(omega), e2)
    local = np.stack(
        [
            np.outer(ce, co) * sq.scale[0],
            np.outer(ce, so) * sq.scale[1],
            np.outer(se, np.ones_like(co)) * sq.scale[2],
        ],
        axis=-1,
    ).reshape(-1, 3)
    vertices = local @ sq.rotation.T + sq.center
    i, j = np.meshgrid(np.arange(rings), np.arange(segments), indexing="ij")
    a = i * segments + j
    b = i * segments + (j + 1) % segments
    c, d = a + segments, b + segments
    faces = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    return vertices, faces.astype(np.uint32)


def merged(meshes: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """One mesh (vertices, faces) of several."""
    vertices, faces, offset = [], [], 0
    for v, f in meshes:
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    return np.vstack(vertices), np.vstack(faces).astype(np.uint32)
