"""RobotSpec: what the filter needs to know about an arm besides its MJCF.

The spec names the controlled joints, the tool centre point (TCP) site, joint position and
velocity limits, and the collision spheres that both the simulator and the filter use. A
sphere lives on a body at a fixed offset; the held object is attached at the TCP as extra
spheres on the TCP's body (see ``held_object_spheres``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from semsafe.exceptions import RobotModelError

SERVO_KV = 2000.0
"""Velocity-servo gain kv [N m s/rad] of every simulated joint (the built-in FR3's and a loaded
arm's actuators): stiff, integrated implicitly at 1 kHz."""


@dataclass(frozen=True)
class CollisionSphere:
    """A sphere of ``radius`` [m] at ``pos`` [m] in the frame of body ``body``."""

    name: str
    body: str
    pos: tuple[float, float, float]
    radius: float
    link_index: int = 0
    """Position of the body along the kinematic chain (0 = base); used for pair selection."""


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


@dataclass(frozen=True)
class RobotSpec:
    """Everything about an arm that is not in its MJCF.

    Attributes:
        name: Robot name, e.g. ``fr3``.
        mjcf: MJCF document text of the arm alone (no scene).
        joints: Names of the controlled hinge joints, in order (n,).
        tcp_site: Name of the TCP site.
        q_min, q_max: Joint position limits (n,) [rad].
        v_max: Joint velocity limits (n,) [rad/s].
        q_home: A configuration inside the limits, the default start (n,) [rad].
        spheres: Collision spheres of the arm.
        self_pairs: Index pairs into ``spheres`` that may not overlap.
        table_exempt: Names of spheres that rest on the table by construction (the base).
        reach: Upper bound [m] of the distance between any joint axis and any sphere
            centre or held-object point; used in the discrete-time margin.
        self_link_gap: Spheres on bodies at least this many links apart may collide; nearer
            bodies are joined by a joint and overlap by design (held spheres count as the
            last link).
    """

    name: str
    mjcf: str
    joints: tuple[str, ...]
    tcp_site: str
    q_min: np.ndarray
    q_max: np.ndarray
    v_max: np.ndarray
    q_home: np.ndarray
    spheres: tuple[CollisionSphere, ...]
    self_pairs: tuple[tuple[int, int], ...]
    table_exempt: frozenset[str] = field(default_factory=frozenset)
    reach: float = 1.3
    self_link_gap: int = 3

    def __post_init__(self) -> None:
        n = len(self.joints)
        for name in ("q_min", "q_max", "v_max", "q_home"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (n,) or not np.all(np.isfinite(arr)):
                raise RobotModelError(f"{name} must be {n} finite values, got {arr.tolist()}")
            object.__setattr__(self, name, arr)
        if np.any(self.q_min >= self.q_max):
            raise RobotModelError("q_min must be below q_max for every joint")
        if np.any(self.v_max <= 0):
            raise RobotModelError("v_max must be positive")
        if np.any(self.q_home < self.q_min) or np.any(self.q_home > self.q_max):
            raise RobotModelError("q_home must lie within the joint limits")
        names = [s.name for s in self.spheres]
        if len(set(names)) != len(names):
            raise RobotModelError("collision sphere names must be unique")
        for i, j in self.self_pairs:
            if not (0 <= i < len(names) and 0 <= j < len(names)) or i == j:
                raise RobotModelError(f"self-collision pair ({i}, {j}) names no two spheres")
        unknown = set(self.table_exempt) - set(names)
        if unknown:
            raise RobotModelError(f"table_exempt names unknown spheres: {sorted(unknown)}")

    @property
    def dof(self) -> int:
        """Number of controlled joints."""
        return len(self.joints)


def held_object_spheres(
    shape: str,
    size: tuple[float, ...],
    tcp_body: str,
    tcp_pos: np.ndarray,
    tcp_rot: np.ndarray,
    link_index: int,
) -> tuple[CollisionSphere, ...]:
    """Spheres covering a held object whose centre sits at the TCP, axis along the TCP z.

    A cylinder (radius r, height L) is covered by ``n = ceil(L / (2 r))`` spheres centred on
    its axis at the middles of n equal slices of length ``l = L / n``, each of radius
    ``sqrt(r^2 + (l/2)^2)``: every slice fits in its sphere. A box (extents) is covered the
    same way along its longest local axis with the half diagonal of each slice. A sphere is
    itself. The offsets are expressed in the TCP body's frame.
    """
    if shape == "sphere":
        centres_tcp = np.zeros((1, 3))
        radii = np.array([size[0]])
    else:
        if shape == "cylinder":
            r, length = size
            axis = 2
            n = max(1, int(np.ceil(length / (2.0 * r) - 1e-9)))
            radii = np.full(n, np.hypot(r, length / n / 2.0))
        elif shape == "box":
            ext = np.asarray(size, float)
            axis = int(np.argmax(ext))
            length = ext[axis]
            others = np.delete(ext, axis)
            n = max(1, int(np.ceil(length / max(others.max(), 1e-6) - 1e-9)))
            radii = np.full(n, 0.5 * np.sqrt(np.sum(others**2) + (length / n) ** 2))
        else:
            raise RobotModelError(f"held object shape must be box, cylinder or sphere, got {shape!r}")
        offsets = (np.arange(n) + 0.5) / n * length - length / 2.0
        centres_tcp = np.zeros((n, 3))
        centres_tcp[:, axis] = offsets
    centres_body = tcp_pos + centres_tcp @ np.asarray(tcp_rot).T
    return tuple(
        CollisionSphere(f"held_{k}", tcp_body, tuple(c), float(rad), link_index)
        for k, (c, rad) in enumerate(zip(centres_body, radii, strict=True))
    )
