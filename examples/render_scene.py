"""Render a shipped scene to a PNG (headless: MUJOCO_GL=egl python examples/render_scene.py)."""

from __future__ import annotations

import sys

from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.viz.render import render_scene
from semsafe.world.scene import load_scene

name = sys.argv[1] if len(sys.argv) > 1 else "laptop_books_cup_of_water"
out = sys.argv[2] if len(sys.argv) > 2 else f"{name}.png"
render_scene(SceneSetup(load_scene(SCENE_DIR / f"{name}.yaml")), out)
print(f"wrote {out}")
