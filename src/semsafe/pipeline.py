"""From camera frames to a safety map: the chain of the paper, read top to bottom.

    frames ──robot pixels out──▶ segment + fuse ──▶ labels ──▶ unique names   (map_objects)
           ──▶ envelopes per object (unions of superquadrics)                 (fit_objects)
           ──▶ semantic context of the held object ──▶ region envelopes        (guard)
           ──▶ SafetyMap, which ``control.certifier.map_filter.filter_from_map`` turns into the filter

``perceive`` runs all of it. Every stage reports its time to ``progress(stage, message)`` and
into the map's provenance. The held object is given (name, shape, size): the robot knows what
it holds; the scene is only seen.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field, replace

from semsafe.exceptions import SemsafeError, UnknownNameError
from semsafe.geometry.fitting.cloud_envelope import fit_cloud
from semsafe.geometry.fitting.union_fit import load_kernels
from semsafe.geometry.fitting.viewpoint import Viewpoint
from semsafe.geometry.shapes.fitted_part import FittedPart
from semsafe.perception.detection_labels import OracleLabelled, Unlabelled
from semsafe.perception.fusion import FusionParameters, build_map
from semsafe.perception.object_map import ObjectMap
from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.perception.robot_mask import ROBOT_MARGIN, without_robot
from semsafe.perception.segmentation import make_segmenter
from semsafe.reasoning.backends import Reasoner, make_reasoner
from semsafe.reasoning.object_properties import is_alive
from semsafe.robots.fr3 import fr3_spec
from semsafe.robots.kinematics import kinematics_holding
from semsafe.robots.spec import RobotSpec
from semsafe.world.names import UNNAMED, unique_names
from semsafe.world.relation_envelopes import relation_envelopes
from semsafe.world.relations import RelationParameters
from semsafe.world.safety_map import GuardedObject, RegionEnvelope, SafetyMap
from semsafe.world.scene import HeldObject

LABELLERS = ("oracle", "names", "clip", "none")
Progress = Callable[[str, str], None]


@dataclass(frozen=True)
class PipelineOptions:
    """How the chain runs.

    Attributes:
        segmenter: ``tabletop`` (no weights), ``oracle`` (rendered masks) or ``sam``.
        labels: ``oracle`` (majority of the rendered instance masks), ``names`` (the
            segmenter's own labels, renamed by ``names``: {map name or label: name}), ``clip``
            (``clip_checkpoint``) or ``none`` (every object unnamed).
        fit_points: Points per object the envelopes are fitted to (a seeded subsample).
        max_parts: Largest number of superquadrics per object and per region.
        robot_margin: [m] How far beyond its spheres a point is the robot's (``robot_mask``).
        table_z: [m] Height of the support surface in the robot base frame; an object whose
            cloud ends just above it gets its unseen foot filled in (``cloud_envelope.grounded``).
    """

    segmenter: str = "tabletop"
    labels: str = "oracle"
    names: dict[str, str] = field(default_factory=dict)
    clip_checkpoint: str | None = None
    clip_model: str = "ViT-B-32"
    sam_checkpoint: str | None = None
    fit_points: int = 2000
    max_parts: int = 4
    robot_margin: float = ROBOT_MARGIN
    table_z: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.labels not in LABELLERS:
            raise UnknownNameError("labeller", self.labels, LABELLERS)
        if self.labels == "clip" and not self.clip_checkpoint:
            raise SemsafeError("--labels clip needs --clip-checkpoint FILE (weights are never downloaded)")


@dataclass
class PerceivedObjects:
    """The scene's objects with envelopes, before any held object is considered."""

    objects: tuple[GuardedObject, ...]
    provenance: dict


def _quiet(stage: str, message: str) -> None:
    pass


def map_objects(
    frames: Iterable[RGBDFrame],
    options: PipelineOptions,
    robot: RobotSpec | None = None,
    held_in_frames: HeldObject | None = None,
    progress: Progress = _quiet,
    on_frame: Callable[[int], None] | None = None,
) -> tuple[ObjectMap, dict]:
    """Frames -> object map with unique names; the robot's pixels (and those of the object it
    held in the frames) removed first; ``on_frame`` gets the count of frames fused so far.
    ``frames`` may be a stream (a ``FrameSource``): each is fused and let go. Returns the map
    and its provenance."""
    object_map, provenance, _ = _map_frames(frames, options, robot, held_in_frames, progress, on_frame)
    return object_map, provenance


def _map_frames(frames, options, robot, held_in_frames, progress, on_frame):
    """``map_objects``, and the frames' cameras (``Viewpoint``s: positions and image bounds)."""
    t0 = time.perf_counter()
    kin, _ = kinematics_holding(
        robot or fr3_spec(),
        held_in_frames.shape if held_in_frames else None,
        held_in_frames.size if held_in_frames else (),
    )
    viewpoints, with_joints = [], []

    def masked(frame: RGBDFrame) -> RGBDFrame:
        viewpoints.append(Viewpoint.of_frame(frame))
        with_joints.append(frame.q_robot is not None)
        return without_robot(frame, kin, options.robot_margin)

    segmenter = make_segmenter(options.segmenter, options.sam_checkpoint)
    params, labeller = FusionParameters(), None
    if options.labels == "oracle":
        segmenter = OracleLabelled(segmenter)
    elif options.labels == "clip":
        from semsafe.perception.clip_labels import CROPS_PER_OBJECT, ClipLabeller

        labeller = ClipLabeller.from_checkpoint(options.clip_checkpoint, options.clip_model)
        params = FusionParameters(crops_per_object=CROPS_PER_OBJECT)
    elif options.labels == "none":
        segmenter = Unlabelled(segmenter)
    # names: the user's names replace the segmenter's labels (or object_k) after fusion
    without_table: list[str] = []
    object_map, fps = build_map(map(masked, frames), segmenter, params, on_frame, without_table)
    if labeller is not None:
        labeller.label(object_map)
    if options.labels == "names":
        object_map.rename(options.names)
    names, warnings = unique_names([o.label for o in object_map.objects])
    if without_table:
        warnings.append(
            f"{len(without_table)} of {len(viewpoints)} frames showed no table plane and were left out "
            f"(first: {without_table[0]})"
        )
    for o, name in zip(object_map.objects, names, strict=True):
        o.name = name
    for w in warnings:
        progress("map", f"warning: {w}")
    seconds = time.perf_counter() - t0
    progress("map", f"{len(object_map.objects)} objects from {len(viewpoints)} frames in {seconds:.1f} s")
    provenance = {
        "frames": len(viewpoints),
        "segmenter": options.segmenter,
        "labeller": options.labels,
        "robot_pixels_removed": any(with_joints),
        "frames_per_second": round(fps, 2),
        "warnings": warnings,
        "seconds": {"map": round(seconds, 3)},
    }
    return object_map, provenance, viewpoints


def fit_objects(
    object_map: ObjectMap,
    viewpoints: list[Viewpoint] | None,
    options: PipelineOptions,
    label_source: str,
    progress: Progress = _quiet,
) -> PerceivedObjects:
    """Envelopes (a union of superquadrics) of every map object (``fit_cloud``): fitted to at
    most ``fit_points`` of its points with its foot on the table filled in, told the cameras'
    positions and image bounds ``viewpoints``, and grown to hold the whole cloud and the foot. The
    provenance has every object's fit time and coverage."""
    t0 = time.perf_counter()
    load_kernels()
    objects, fits = [], {}
    for o in object_map.objects:
        cloud = fit_cloud(
            o.points, options.max_parts, options.seed, viewpoints, options.fit_points, options.table_z
        )
        fits[o.name] = cloud.summary()
        votes = sum(o.label_votes.values())
        confidence = o.label_votes.get(o.label, 0) / votes if votes else 0.0
        source = label_source if o.label != UNNAMED else "none"
        parts = tuple(FittedPart(e) for e in cloud.envelopes)
        objects.append(GuardedObject(o.name, o.label, source, confidence, parts, o.points, len(o.points)))
    seconds = time.perf_counter() - t0
    n_parts = sum(len(o.parts) for o in objects)
    progress("fit", f"{n_parts} superquadrics for {len(objects)} objects in {seconds:.1f} s")
    return PerceivedObjects(
        tuple(objects),
        {
            "seconds": {"fit": round(seconds, 3)},
            "fit": {
                "points": options.fit_points,
                "max_parts": options.max_parts,
                "seed": options.seed,
                "objects": fits,
            },
        },
    )


def guard(
    perceived: PerceivedObjects,
    held: HeldObject | None,
    reasoner: Reasoner,
    workspace: RelationParameters | None = None,
    scene_description: str = "",
    options: PipelineOptions | None = None,
    backend: str = "rules",
    progress: Progress = _quiet,
) -> SafetyMap:
    """The semantic context of ``held`` among the objects and its regions' envelopes."""
    options = options or PipelineOptions()
    workspace = workspace or RelationParameters()
    t0 = time.perf_counter()
    names = [o.name for o in perceived.objects]
    context = reasoner(held.name if held else "nothing", names, scene_description)
    t_reason = time.perf_counter() - t0
    for name in context.unknown:
        progress("reason", f"warning: unknown object {name!r}: constrained conservatively")
    progress(
        "reason",
        f"{len(context.relations)} unsafe relations, {len(context.caution)} caution, rotation "
        f"{context.rotation} ({backend}, status {context.status}) in {t_reason:.2f} s",
    )
    t1 = time.perf_counter()
    by_name = {o.name: o.parts for o in perceived.objects}
    regions = tuple(
        RegionEnvelope(obj, rel, tuple(relation_envelopes(by_name[obj], rel, workspace)))
        for obj, rel in context.relations
    )
    t_regions = time.perf_counter() - t1
    progress(
        "regions",
        f"{sum(len(r.parts) for r in regions)} superquadrics for {len(regions)} regions in {t_regions:.1f} s",
    )
    seconds = {
        **perceived.provenance.get("seconds", {}),
        "reason": round(t_reason, 3),
        "regions": round(t_regions, 3),
    }
    provenance = {
        **perceived.provenance,
        "reasoner": {"backend": backend, "status": context.status},
        "seconds": seconds,
    }
    objects = tuple(replace(o, alive=is_alive(o.label)) for o in perceived.objects)
    return SafetyMap(objects, held, context, regions, workspace, provenance)


def perceive_objects(
    frames: Iterable[RGBDFrame],
    options: PipelineOptions,
    robot: RobotSpec | None = None,
    held_in_frames: HeldObject | None = None,
    progress: Progress = _quiet,
) -> PerceivedObjects:
    """Frames -> objects with envelopes (``map_objects``, then ``fit_objects`` told the
    cameras' positions), with the provenance of both stages."""
    object_map, provenance, viewpoints = _map_frames(frames, options, robot, held_in_frames, progress, None)
    perceived = fit_objects(
        object_map, viewpoints if len(viewpoints) else None, options, options.labels, progress
    )
    perceived.provenance = {
        **provenance,
        **perceived.provenance,
        "seconds": {**provenance["seconds"], **perceived.provenance["seconds"]},
        "options": {k: v for k, v in asdict(options).items() if k != "names"},
    }
    return perceived


def perceive(
    frames: Iterable[RGBDFrame],
    held: HeldObject | None,
    options: PipelineOptions | None = None,
    reasoner: Reasoner | None = None,
    backend: str = "rules",
    workspace: RelationParameters | None = None,
    scene_description: str = "",
    robot: RobotSpec | None = None,
    held_in_frames: HeldObject | None = None,
    progress: Progress = _quiet,
) -> SafetyMap:
    """The whole chain (module doc): frames -> SafetyMap. ``held_in_frames`` is what the robot
    held when the frames were taken (default: ``held``), for removing its pixels."""
    options = options or PipelineOptions()
    perceived = perceive_objects(frames, options, robot, held_in_frames or held, progress)
    reasoner = reasoner or make_reasoner(backend)
    return guard(perceived, held, reasoner, workspace, scene_description, options, backend, progress)
