"""Random moving tabletop scenes from a seed (``semsafe eval --random-scenes N --moving``).

``random_moving_scene(seed)`` starts from ``random_scene(seed)`` (the same objects and held
object) and adds, drawn from its own stream of the seed, what people do during an episode:

* **slide**: one object on the table slides 0.15-0.35 m, turning up to 0.5 rad, starting at
  1-3 s, at 0.05-0.2 m/s;
* **appear** (half of the scenes): another catalogue object enters at a side of the table at
  0.5-2 s, is carried in 30 cm above it (over everything on it) at 0.15-0.35 m/s and put
  down (present from when it enters);
* **hand** (half of the scenes): a hand and forearm reach in from a side at 0.15-0.35 m/s
  from 1-3 s, stay 1-2 s and withdraw as fast.

Objects move below the speed bound of a moving object (0.5 m/s) and hands below a person's
(2 m/s; ``control.certifier.speed_bounds``). At every moment every path keeps the objects on
the table's reachable part (x 0.3-0.8 m, |y| <= 0.5 m, the carried and the reaching ones
apart, which come from |y| = 0.9 m) and clear of the robot's base (``BASE_CLEARANCE``), and
the arm's start violates nothing. The ``semantic:`` block is the offline reasoner's for every
name, the hand's included. The same seed always gives the same scene, named
``random_moving_<seed>`` (the spec ``random-moving:SEED``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from semsafe.geometry.rotations import rpy_to_matrix
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.reasoning.hazard_rules import rules_context
from semsafe.sim.random_scenes import CATALOGUE, FLOATING, _acceptable, random_scene
from semsafe.world.object_motion import ObjectMotion
from semsafe.world.scene import Scene, SceneObject, SemanticSpec

REACH = ((0.3, 0.8), (-0.5, 0.5))
"""(x, y) ranges [m] every object on the table stays within."""
SIDE = 0.9
"""|y| [m] where carried objects and hands come from."""
CARRIED = 0.3
"""[m] How high above its place a carried object travels."""
SAMPLES = 0.25
"""[s] Between the times at which a path is checked."""


def _motion(parts: tuple[Primitive, ...], times, offsets, yaws=None, present=(0.0, np.inf)) -> ObjectMotion:
    pivot = np.mean([p.position for p in parts], axis=0)
    times = np.asarray(times, float)
    yaws = np.zeros(len(times)) if yaws is None else np.asarray(yaws, float)
    return ObjectMotion(times, np.asarray(offsets, float).reshape(-1, 3), yaws, pivot, present)


def _slide(rng: np.random.Generator, ob: SceneObject) -> SceneObject | None:
    """``ob`` sliding on the table (module doc), or None when no draw keeps it on the table."""
    start = ob.parts[0].position[:2]
    for _ in range(20):
        angle, distance = rng.uniform(-np.pi, np.pi), rng.uniform(0.15, 0.35)
        offset = distance * np.array([np.cos(angle), np.sin(angle), 0.0])
        if all(lo <= v <= hi for v, (lo, hi) in zip(start + offset[:2], REACH, strict=True)):
            t0 = rng.uniform(1.0, 3.0)
            t1 = t0 + distance / rng.uniform(0.05, 0.2)
            yaw = rng.uniform(-0.5, 0.5)
            return replace(ob, motion=_motion(ob.parts, [t0, t1], [np.zeros(3), offset], [0.0, yaw]))
    return None


def _carried(rng: np.random.Generator, taken: set[str]) -> SceneObject:
    """A catalogue object carried in from a side and put down (module doc), named apart from
    the ``taken`` names."""
    kinds = [k for k in CATALOGUE if k[0] not in FLOATING]
    kind, shape, ranges = kinds[int(rng.integers(len(kinds)))]
    size = tuple(float(rng.uniform(lo, hi)) for lo, hi in ranges)
    part = Primitive(shape, size, np.zeros(3), np.eye(3))
    xy = rng.uniform([REACH[0][0] + 0.05, REACH[1][0] + 0.05], [REACH[0][1] - 0.05, REACH[1][1] - 0.05])
    placed = Primitive(
        shape,
        size,
        np.array([*xy, part.half_extents[2]]),
        rpy_to_matrix([0.0, 0.0, float(rng.uniform(-np.pi, np.pi))]),
    )
    side = float(rng.choice([-1.0, 1.0]))
    away = np.array([0.0, side * SIDE - xy[1], CARRIED])
    t_in = rng.uniform(0.5, 2.0)
    t_down = t_in + np.linalg.norm(away) / rng.uniform(0.15, 0.35)
    motion = _motion((placed,), [t_in, t_down], [away, np.zeros(3)], present=(t_in, np.inf))
    name, n = kind, 2
    while name in taken:
        name, n = f"{kind} {n}", n + 1
    return SceneObject(name, (placed,), motion=motion)


def _hand(rng: np.random.Generator) -> SceneObject:
    """A hand and forearm lying along y at 14 cm, reaching in from a side and withdrawing."""
    side = float(rng.choice([-1.0, 1.0]))
    x = rng.uniform(0.4, 0.7)
    palm = Primitive("box", (0.09, 0.1, 0.03), np.array([x, side * 0.7, 0.14]), np.eye(3))
    forearm = Primitive(
        "cylinder", (0.035, 0.26), np.array([x, side * 0.88, 0.14]), rpy_to_matrix([np.pi / 2, 0.0, 0.0])
    )
    reach = rng.uniform(0.25, 0.45)
    speed = rng.uniform(0.15, 0.35)
    t0 = rng.uniform(1.0, 3.0)
    t1 = t0 + reach / speed
    t2 = t1 + rng.uniform(1.0, 2.0)
    t3 = t2 + reach / speed
    offset = np.array([0.0, -side * reach, 0.0])
    times, offsets = [t0, t1, t2, t3], [np.zeros(3), offset, offset, np.zeros(3)]
    return SceneObject("hand", (palm, forearm), motion=_motion((palm, forearm), times, offsets))


def _on_the_table(ob: SceneObject, horizon: float) -> bool:
    """Whether a sliding object's footprint centre stays in ``REACH`` at every sample time."""
    for t in np.arange(0.0, horizon + SAMPLES, SAMPLES):
        x, y = ob.parts_at(float(t))[0].position[:2]
        if not (REACH[0][0] <= x <= REACH[0][1] and REACH[1][0] <= y <= REACH[1][1]):
            return False
    return True


def _apart(objects: list[SceneObject], horizon: float) -> bool:
    """Whether no two footprints of objects on the table (not a hand, a balloon or an object
    carried above it) overlap (plus 1 cm) at any sample time."""
    for t in np.arange(0.0, horizon + SAMPLES, SAMPLES):
        where = [
            (p.position[:2], float(np.hypot(*p.half_extents[:2])))
            for o in objects
            if o.motion.is_present(float(t))
            and o.name != "hand"
            and o.name.split(" ")[0] not in FLOATING
            and o.motion.pose(float(t))[0][2] == 0.0
            for p in o.parts_at(float(t))
        ]
        for i in range(len(where)):
            for j in range(i + 1, len(where)):
                if np.linalg.norm(where[i][0] - where[j][0]) < where[i][1] + where[j][1] + 0.01:
                    return False
    return True


def random_moving_scene(seed: int) -> Scene:
    """The random moving scene of ``seed`` (module doc)."""
    static = random_scene(seed)
    rng = np.random.default_rng([seed, 1])
    for _ in range(100):
        objects = list(static.objects)
        on_table = [i for i, o in enumerate(objects) if o.name not in FLOATING]
        k = on_table[int(rng.integers(len(on_table)))] if on_table else None
        slid = _slide(rng, objects[k]) if k is not None else None
        if slid is None:
            continue
        objects[k] = slid
        if rng.random() < 0.5:
            objects.append(_carried(rng, {o.name for o in objects}))
        if rng.random() < 0.5:
            objects.append(_hand(rng))
        horizon = max(float(o.motion.times[-1]) for o in objects if len(o.motion.times))
        if not _on_the_table(slid, horizon) or not _apart(objects, horizon):
            continue
        context = rules_context(static.held.name, [o.name for o in objects], "tabletop")
        scene = replace(
            static,
            name=f"random_moving_{seed}",
            objects=tuple(objects),
            semantic=SemanticSpec(context.relations, context.caution, context.rotation),
            description="random tabletop, people moving things",
            path=f"random-moving:{seed}",
        )
        checked = np.arange(0.0, horizon + SAMPLES, 4 * SAMPLES).tolist()
        if _acceptable(scene, True, checked):
            return scene
    raise RuntimeError(f"no random moving scene for seed {seed}")
