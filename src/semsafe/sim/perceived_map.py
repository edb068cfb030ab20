"""A scene's safety map from pixels: render the simulated camera's sweep, then run the pipeline.

The scene file is only the renderer's input and, later, the ground truth; the map comes from
the frames alone (``semsafe.pipeline``), with the robot visible in them and removed by its
kinematics. Scenes that share a layout (the same objects, robot and start configuration, as
the paper's Table II rows with different held objects) are rendered, mapped and fitted once
per process (``perceived_objects`` is cached); only the reasoning and the regions depend on
the held object.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field

from semsafe.pipeline import PerceivedObjects, PipelineOptions, guard, perceive_objects
from semsafe.reasoning.backends import make_reasoner
from semsafe.robots.loader import resolve_robot
from semsafe.sim.camera import render_scene
from semsafe.world.safety_map import SafetyMap
from semsafe.world.scene import Scene


@dataclass(frozen=True)
class CameraSweep:
    """The simulated hand-held sweep: views and image size (``render_scene``)."""

    views: int = 16
    width: int = 640
    height: int = 480
    seed: int = 0


@dataclass(frozen=True)
class PerceivedSettings:
    """Camera sweep, pipeline options and reasoner backend of a perceived map."""

    camera: CameraSweep = field(default_factory=CameraSweep)
    pipeline: PipelineOptions = field(default_factory=PipelineOptions)
    backend: str = "rules"


def layout_key(scene: Scene) -> str:
    """What the frames depend on apart from the held object: objects, robot, start pose."""
    doc = {
        "objects": [
            [o.name, [[p.shape, list(p.size), p.position.tolist(), p.rotation.tolist()] for p in o.parts]]
            for o in scene.objects
        ],
        "robot": scene.robot,
        "start_q": None if scene.start_q is None else scene.start_q.tolist(),
    }
    return hashlib.sha1(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


_CACHE: dict[tuple, PerceivedObjects] = {}


def perceived_objects(scene: Scene, settings: PerceivedSettings, progress=None) -> PerceivedObjects:
    """Render, map and fit the scene's layout once per process (module doc)."""
    key = (layout_key(scene), settings.camera, repr(settings.pipeline))
    if key not in _CACHE:
        c, options = settings.camera, settings.pipeline
        quiet = progress or (lambda stage, message: None)
        frames = render_scene(scene, c.views, c.width, c.height, seed=c.seed)
        quiet("render", f"{len(frames)} frames {c.width}x{c.height} of {scene.name}")
        robot = resolve_robot(scene.robot)
        if options.labels == "names":  # a user's names: here, the true names by the oracle
            options = dataclasses.replace(options, labels="oracle")
        fitted = perceive_objects(frames, options, robot, scene.held, quiet)
        fitted.provenance |= {"camera": vars(c), "rendered_from": scene.path}
        _CACHE[key] = fitted
    return _CACHE[key]


def perceived_safety_map(scene: Scene, settings: PerceivedSettings | None = None, progress=None) -> SafetyMap:
    """The scene's safety map from rendered frames (module doc); the held object is the scene's."""
    settings = settings or PerceivedSettings()
    objects = perceived_objects(scene, settings, progress)
    quiet = progress or (lambda stage, message: None)
    safety_map = guard(
        objects,
        scene.held,
        make_reasoner(settings.backend),
        scene.workspace,
        scene.description,
        settings.pipeline,
        settings.backend,
        quiet,
    )
    # The frames may have been rendered from another scene file with the same objects (a Table II
    # row with another held object: ``rendered_from``); the map is this scene's.
    safety_map.provenance["scene_file"] = scene.path
    return safety_map
