"""A transform tree from ``/tf`` and ``/tf_static``: the pose of one frame in another at a time.

Each edge parent -> child holds T_parent_child (4, 4) samples in time [s]; a static edge holds
one for all times. ``lookup(target, source, t)`` is T_target_source at t: the chain from source
up to the common ancestor and down to target, every dynamic edge interpolated between its two
samples around t (translation linearly, rotation by slerp), exact at a sample's own stamp. Like
tf2, it does not extrapolate: a t more than ``tolerance`` [s] outside an edge's samples, a frame
nobody published or two frames in separate trees is a ``FrameError`` naming the frames known.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from semsafe.exceptions import FrameError


def transform_matrix(translation, quaternion_xyzw) -> np.ndarray:
    """T (4, 4) of a translation (3,) [m] and a unit quaternion (x, y, z, w)."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(quaternion_xyzw).as_matrix()
    T[:3, 3] = translation
    return T


class TransformBuffer:
    """The tree of frames (module doc); ``add`` edges, then ``lookup``."""

    def __init__(self, tolerance: float = 0.05) -> None:
        self.tolerance = tolerance
        self._parent: dict[str, str] = {}
        self._static: dict[str, np.ndarray] = {}
        self._samples: dict[str, list[tuple[float, np.ndarray, np.ndarray]]] = defaultdict(list)
        self._series: dict[str, tuple[np.ndarray, np.ndarray, Slerp | None, np.ndarray]] = {}

    @property
    def frames(self) -> list[str]:
        """Every frame named by an edge, sorted."""
        return sorted(set(self._parent) | set(self._parent.values()))

    def add(self, parent: str, child: str, t: float, translation, quaternion_xyzw, static: bool) -> None:
        """One T_parent_child sample at time t [s] (any t for a static edge)."""
        parent, child = parent.lstrip("/"), child.lstrip("/")
        if self._parent.get(child, parent) != parent:
            raise FrameError(
                "/tf", f"frame {child!r} has two parents, {self._parent[child]!r} and {parent!r}"
            )
        self._parent[child] = parent
        if static:
            self._static[child] = transform_matrix(translation, quaternion_xyzw)
        else:
            self._samples[child].append(
                (t, np.asarray(translation, float), np.asarray(quaternion_xyzw, float))
            )
            self._series.pop(child, None)

    def _edge(self, child: str, t: float) -> np.ndarray:
        """T_parent_child at t."""
        if child in self._static:
            return self._static[child]
        if child not in self._series:
            samples = sorted(self._samples[child], key=lambda s: s[0])
            times = np.array([s[0] for s in samples])
            times, first = np.unique(times, return_index=True)
            trans = np.array([samples[i][1] for i in first])
            quats = np.array([samples[i][2] for i in first])
            slerp = Slerp(times, Rotation.from_quat(quats)) if len(times) > 1 else None
            self._series[child] = (times, trans, slerp, quats)
        times, trans, slerp, quats = self._series[child]
        if t < times[0] - self.tolerance or t > times[-1] + self.tolerance:
            raise FrameError(
                "/tf",
                f"no transform {self._parent[child]!r} -> {child!r} at t = {t:.3f} s: "
                f"/tf has it from {times[0]:.3f} to {times[-1]:.3f} s",
            )
        k = int(np.searchsorted(times, t))
        if k < len(times) and times[k] == t:
            return transform_matrix(trans[k], quats[k])
        if slerp is None or t <= times[0] or t >= times[-1]:
            end = 0 if t <= times[0] else len(times) - 1
            return transform_matrix(trans[end], quats[end])
        w = (t - times[k - 1]) / (times[k] - times[k - 1])
        T = np.eye(4)
        T[:3, :3] = slerp([t]).as_matrix()[0]
        T[:3, 3] = (1 - w) * trans[k - 1] + w * trans[k]
        return T

    def _to_root(self, frame: str) -> list[str]:
        chain = [frame]
        while chain[-1] in self._parent:
            chain.append(self._parent[chain[-1]])
            if len(chain) > len(self._parent) + 1:
                raise FrameError("/tf", f"the transform tree has a cycle through {frame!r}")
        return chain

    def root_of(self, frame: str) -> str:
        """The top ancestor of ``frame`` (itself when it has no parent)."""
        return self._to_root(frame.lstrip("/"))[-1]

    def lookup(self, target: str, source: str, t: float) -> np.ndarray:
        """T_target_source (4, 4) at time t [s] (module doc)."""
        target, source = target.lstrip("/"), source.lstrip("/")
        known = self.frames
        for name in (target, source):
            if name not in known:
                raise FrameError(
                    "/tf", f"no frame {name!r} in /tf or /tf_static; frames: {', '.join(known) or 'none'}"
                )
        up, down = self._to_root(source), self._to_root(target)
        common = next((f for f in up if f in down), None)
        if common is None:
            raise FrameError("/tf", f"frames {source!r} and {target!r} are not connected by /tf")
        T_common_source = np.eye(4)
        for child in reversed(up[: up.index(common)]):
            T_common_source = T_common_source @ self._edge(child, t)
        if down[0] == common:
            return T_common_source
        T_common_target = np.eye(4)
        for child in reversed(down[: down.index(common)]):
            T_common_target = T_common_target @ self._edge(child, t)
        return np.linalg.solve(T_common_target, T_common_source)
