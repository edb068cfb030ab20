"""A transform tree from ``/tf`` and ``/tf_static``: the pose of one frame in another at a time.

Each edge parent -> child holds T_parent_child (4, 4) samples in time [s]; a static edge holds
one for all times. ``lookup(target, source, t)`` is T_target_source at t: the chain from source
up to the common ancestor and down to target, every dynamic edge interpolated between its two
samples around t (translation linearly, rotation by slerp), exact at a sample's own stamp. Like
tf2, it does not extrapolate: a t more than ``tolerance`` [s] outside an edge's samples, a frame
nobody published or two frames in separate trees is a ``FrameError`` naming the frames known.
"""

from __future__ import annotations

import bisect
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
        self._times: dict[str, list[float]] = defaultdict(list)
        self._samples: dict[str, list[tuple[np.ndarray, np.ndarray]]] = defaultdict(list)
        self.latest = -np.inf
        """The latest stamp [s] of any moving edge's sample."""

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
            return
        times = self._times[child]
        k = bisect.bisect_left(times, t)
        sample = (np.asarray(translation, float), np.asarray(quaternion_xyzw, float))
        if k < len(times) and times[k] == t:
            self._samples[child][k] = sample
        else:
            times.insert(k, t)
            self._samples[child].insert(k, sample)
        self.latest = max(self.latest, t)

    def forget(self, before: float) -> None:
        """Drop the moving edges' samples older than ``before`` [s] but the last of them (a
        stream's memory stays flat; lookups at or after ``before`` are unchanged)."""
        for child, times in self._times.items():
            k = max(bisect.bisect_left(times, before) - 1, 0)
            if k:
                del times[:k], self._samples[child][:k]

    def _edge(self, child: str, t: float) -> np.ndarray:
        """T_parent_child at t."""
        if child in self._static:
            return self._static[child]
        times, samples = self._times[child], self._samples[child]
        if t < times[0] - self.tolerance or t > times[-1] + self.tolerance:
            raise FrameError(
                "/tf",
                f"no transform {self._parent[child]!r} -> {child!r} at t = {t:.3f} s: "
                f"/tf has it from {times[0]:.3f} to {times[-1]:.3f} s",
            )
        k = bisect.bisect_left(times, t)
        if k < len(times) and times[k] == t:
            return transform_matrix(*samples[k])
        if k == 0 or k == len(times):  # within the tolerance of the first or last sample
            return transform_matrix(*samples[min(k, len(times) - 1)])
        (p0, q0), (p1, q1) = samples[k - 1], samples[k]
        w = (t - times[k - 1]) / (times[k] - times[k - 1])
        T = np.eye(4)
        T[:3, :3] = Slerp([0.0, 1.0], Rotation.from_quat([q0, q1]))([w]).as_matrix()[0]
        T[:3, 3] = (1 - w) * p0 + w * p1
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
