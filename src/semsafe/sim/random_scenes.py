"""Random tabletop scenes from a seed, for evaluation campaigns (``semsafe eval --random-scenes``).

``random_scene(seed)`` draws 2 to 6 objects from ``CATALOGUE`` (each kind a name and a
primitive with sizes in a range), places them on the table in the FR3's reach (x 0.35 ... 0.75 m,
y -0.45 ... 0.45 m, turned about z at random) without their footprints overlapping, and one
held object from ``HELD``. The ``semantic:`` block is what the offline reasoner infers for those
names, so the ground truth is a common-sense one. A scene whose start configuration already
violates a constraint, or with an object within ``BASE_CLEARANCE`` of the filter's margin
around the robot's base (rows no joint can change: ``control.barriers.fixed_spheres``), is
drawn again (next draw of the same seed's stream). The same seed always gives the same scene;
its name is ``random_<seed>``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from semsafe.geometry.rotations import rpy_to_matrix
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.reasoning.hazard_rules import rules_context
from semsafe.world.relations import RelationParameters
from semsafe.world.scene import HeldObject, Scene, SceneObject, SemanticSpec

CATALOGUE = (
    ("laptop", "box", ((0.28, 0.34), (0.20, 0.24), (0.015, 0.025))),
    ("books", "box", ((0.18, 0.26), (0.13, 0.18), (0.03, 0.08))),
    ("balloon", "sphere", ((0.07, 0.10),)),
    ("paper towel", "cylinder", ((0.05, 0.065), (0.2, 0.26))),
    ("cup", "cylinder", ((0.035, 0.045), (0.08, 0.11))),
    ("phone", "box", ((0.14, 0.16), (0.07, 0.08), (0.008, 0.012))),
    ("plant pot", "cylinder", ((0.06, 0.09), (0.1, 0.16))),
    ("speaker", "box", ((0.07, 0.1), (0.07, 0.1), (0.12, 0.2))),
    ("tissue box", "box", ((0.2, 0.24), (0.1, 0.12), (0.08, 0.1))),
    ("fruit bowl", "cylinder", ((0.09, 0.12), (0.06, 0.09))),
    ("candle", "cylinder", ((0.02, 0.03), (0.08, 0.14))),
    ("teddy bear", "sphere", ((0.06, 0.09),)),
)
"""(name, shape, size ranges [m]: box extents, cylinder radius and height, sphere radius)."""
HELD = (
    HeldObject("cup of water", "cylinder", (0.04, 0.10)),
    HeldObject("lit candle", "cylinder", (0.025, 0.12)),
    HeldObject("knife", "box", (0.02, 0.02, 0.2)),
    HeldObject("dry sponge", "box", (0.1, 0.07, 0.03)),
    HeldObject("mug of hot coffee", "cylinder", (0.045, 0.1)),
)
BASE_CLEARANCE = 0.03
"""[m] Room kept between an object and the robot's base beyond the filter's margin, so that a
fitted or perceived envelope (larger than the primitive) stays clear of it too."""
FLOATING = frozenset({"balloon"})
"""Kinds placed in the air (a balloon on its string) instead of on the table."""


def _place(rng: np.random.Generator, count: int) -> list[SceneObject]:
    kinds = rng.choice(len(CATALOGUE), size=count, replace=True)
    objects: list[SceneObject] = []
    footprints: list[tuple[np.ndarray, float]] = []
    seen: dict[str, int] = {}
    for k in kinds:
        name, shape, ranges = CATALOGUE[int(k)]
        size = tuple(float(rng.uniform(lo, hi)) for lo, hi in ranges)
        part = Primitive(shape, size, np.zeros(3), np.eye(3))
        radius = float(np.hypot(*part.half_extents[:2]))
        for _ in range(50):
            xy = rng.uniform([0.35, -0.45], [0.75, 0.45])
            if all(np.linalg.norm(xy - c) > radius + r + 0.03 for c, r in footprints):
                break
        else:
            continue  # no room left on this table
        z = float(rng.uniform(0.35, 0.55)) if name in FLOATING else float(part.half_extents[2])
        yaw = float(rng.uniform(-np.pi, np.pi))
        seen[name] = seen.get(name, 0) + 1
        label = name if seen[name] == 1 else f"{name} {seen[name]}"
        placed = Primitive(shape, size, np.array([*xy, z]), rpy_to_matrix([0.0, 0.0, yaw]))
        objects.append(SceneObject(label, (placed,)))
        footprints.append((xy, radius))
    return objects


def random_scene(seed: int, safe_start: bool = True) -> Scene:
    """The random scene of ``seed`` (module doc)."""
    rng = np.random.default_rng(seed)
    for _ in range(100):
        objects = _place(rng, int(rng.integers(2, 7)))
        held = HELD[int(rng.integers(len(HELD)))]
        context = rules_context(held.name, [o.name for o in objects], "tabletop")
        scene = Scene(
            name=f"random_{seed}",
            objects=tuple(objects),
            held=held,
            semantic=SemanticSpec(context.relations, context.caution, context.rotation),
            description="random tabletop",
            workspace=RelationParameters(),
            path=f"random:{seed}",
        )
        if _acceptable(scene, safe_start):
            return scene
    raise RuntimeError(f"no random scene with a safe start for seed {seed}")


def _acceptable(scene: Scene, safe_start: bool, times: Sequence[float] = (0.0,)) -> bool:
    """Clear of the robot's base (module doc) at every one of ``times`` [s] (a moving scene's
    objects present then, where they are then) and, with ``safe_start``, a start violating
    nothing."""
    from semsafe.control.barriers.fixed_spheres import fixed_overlaps
    from semsafe.sim.scene_setup import SceneSetup

    setup = SceneSetup(scene)
    kin = setup.kinematics
    grown = setup.settings.margin.cartesian + BASE_CLEARANCE
    for t in times:
        parts = [(o.name, p) for o in scene.objects if o.motion.is_present(t) for p in o.parts_at(t)]
        if fixed_overlaps(kin, parts, grown):
            return False
    if not safe_start:
        return True
    p = kin.compute(setup.start_q).p_spheres[None]
    return not setup.ground_truth().check(p, setup.start_q[None], np.zeros((1, kin.dof)), np.zeros(1)).any()


def tabletop_scene(count: int, seed: int = 0) -> Scene:
    """A benchmark scene of ``count`` small objects on a jittered grid in the FR3's reach, a cup
    of water held, ``above`` and caution on every object (``semsafe bench --objects``).

    The grid covers x 0.30 ... 0.80 m, y -0.50 ... 0.50 m, less a 0.18 m disc under the home
    TCP (so the start is not above anything); each object (a box or a cylinder, 3 to 12 cm
    tall) fits inside its cell with a 1 cm gap. The same (count, seed) gives the same scene.
    """
    if count < 1:
        raise ValueError(f"count must be at least 1, got {count}")
    rng = np.random.default_rng(seed)
    home_xy = np.array([0.34, 0.0])
    cell = 0.08
    while True:
        xs = np.arange(0.30 + cell / 2, 0.80, cell)
        ys = np.arange(-0.50 + cell / 2, 0.50, cell)
        centres = np.array([(x, y) for x in xs for y in ys])
        centres = centres[np.linalg.norm(centres - home_xy, axis=1) > 0.18 + cell / 2]
        if len(centres) >= count:
            break
        cell *= 0.9
    chosen = centres[rng.choice(len(centres), size=count, replace=False)]
    objects = []
    for k, (x, y) in enumerate(chosen):
        half = float(rng.uniform(0.3, 0.45)) * (cell - 0.01)
        height = float(rng.uniform(0.03, 0.12))
        if rng.random() < 0.5:
            part = Primitive("box", (2 * half, 2 * half, height), np.array([x, y, height / 2]),
                             rpy_to_matrix([0.0, 0.0, float(rng.uniform(-np.pi, np.pi))]))  # fmt: skip
        else:
            part = Primitive("cylinder", (half, height), np.array([x, y, height / 2]), np.eye(3))
        objects.append(SceneObject(f"object {k}", (part,)))
    names = tuple(o.name for o in objects)
    return Scene(
        name=f"tabletop_{count}_{seed}",
        objects=tuple(objects),
        held=HELD[0],
        semantic=SemanticSpec(tuple((n, "above") for n in names), names, "constrained"),
        description="benchmark tabletop",
        workspace=RelationParameters(),
        path=f"tabletop:{count}:{seed}",
    )
