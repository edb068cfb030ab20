"""A cloud's nearest neighbours found once, then read within any subset of it.

A union fit (``fitting.union_fit``) fits many subsets of one cloud: the halves of every
candidate split, the parts after each reassignment. Each fit needs every point's k nearest
other points within its subset. ``CloudNeighbours`` queries the whole cloud once for its
``K`` nearest others; within a subset, a point's k nearest others are the first k of that
list that belong to the subset (the list is sorted by distance), so they are the subset's own
k nearest neighbours, exactly as a k-d tree of the subset would give them (ties aside). A
point whose list holds fewer than k members (a subset thinner than the cloud around it) is
queried in a tree of the subset instead.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from semsafe.compiled import kernel


class CloudNeighbours:
    """The ``K`` nearest other points of every point of ``points`` (N, 3) [m]."""

    def __init__(self, points: np.ndarray, K: int = 24) -> None:
        self.points = points
        K = min(K, len(points) - 1)
        distances, order = cKDTree(points).query(points, K + 1)
        self.distances = np.ascontiguousarray(distances[:, 1:])
        self.order = np.ascontiguousarray(order[:, 1:], dtype=np.int64)

    def within(self, members: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(distances (m, k) [m], positions in ``members`` (m, k)) of the k nearest other
        points of each of ``members`` (m,) (indices into the cloud, distinct) among
        ``members``; k is capped at m - 1."""
        members = np.asarray(members, dtype=np.int64)
        k = min(k, len(members) - 1)
        dist, pos, short = _first_members(self.distances, self.order, members, k)
        if short.any():
            tree = cKDTree(self.points[members])
            d, p = tree.query(self.points[members[short]], k + 1)
            dist[short], pos[short] = d[:, 1:], p[:, 1:]
        return dist, pos


@kernel
def _first_members(distances, order, members, k):
    """Per member, the first k entries of its neighbour list that are members: (distances
    (m, k), positions in ``members`` (m, k), rows with fewer than k)."""
    position = np.full(order.shape[0], -1, np.int64)
    for i in range(members.size):
        position[members[i]] = i
    dist = np.zeros((members.size, k))
    pos = np.zeros((members.size, k), np.int64)
    short = np.zeros(members.size, np.bool_)
    for i in range(members.size):
        found = 0
        f = members[i]
        for j in range(order.shape[1]):
            if found == k:
                break
            p = position[order[f, j]]
            if p >= 0:
                dist[i, found] = distances[f, j]
                pos[i, found] = p
                found += 1
        short[i] = found < k
    return dist, pos, short
