"""Offscreen pictures of a scene with MuJoCo (set ``MUJOCO_GL=egl`` on a headless machine)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from semsafe.sim.mujoco_scene import build_model
from semsafe.sim.scene_setup import SceneSetup


def render_scene(
    setup: SceneSetup,
    path: str | Path,
    q: np.ndarray | None = None,
    size: tuple[int, int] = (640, 480),
    show_spheres: bool = True,
    show_regions: bool = True,
) -> None:
    """Write a PNG of the scene with the arm at ``q`` (default: the start configuration).

    ``show_regions`` draws the exact forbidden regions of the held object as translucent red
    boxes; ``show_spheres`` the collision spheres (MuJoCo geom group 3).
    """
    from PIL import Image

    model = build_model(setup.scene, setup.kinematics)
    model.vis.global_.offwidth, model.vis.global_.offheight = size
    data = mujoco.MjData(model)
    for name, value in zip(setup.robot.joints, setup.start_q if q is None else q, strict=True):
        data.qpos[model.joint(name).qposadr[0]] = value
    mujoco.mj_forward(model, data)
    camera = mujoco.MjvCamera()
    camera.lookat[:] = [0.45, 0.0, 0.25]
    camera.distance, camera.azimuth, camera.elevation = 2.0, 150.0, -25.0
    option = mujoco.MjvOption()
    option.geomgroup[3] = int(show_spheres)
    with mujoco.Renderer(model, size[1], size[0]) as renderer:
        renderer.update_scene(data, camera, option)
        if show_regions and setup.scene.held is not None:
            for _, _, boxes in setup.true_regions:
                for box in boxes:
                    _add_box(renderer.scene, box.position, box.half_extents, box.rotation)
        Image.fromarray(renderer.render()).save(path)


def _add_box(scene: mujoco.MjvScene, center: np.ndarray, half: np.ndarray, rotation: np.ndarray) -> None:
    if scene.ngeom >= scene.maxgeom:
        return
    mujoco.mjv_initGeom(
        scene.geoms[scene.ngeom],
        mujoco.mjtGeom.mjGEOM_BOX,
        half,
        center,
        rotation.reshape(9),
        np.array([0.9, 0.1, 0.1, 0.18], np.float32),
    )
    scene.ngeom += 1
