"""Certify one joint-velocity command on a shipped scene and print what the filter did."""

from __future__ import annotations

import numpy as np

from semsafe import SceneSetup, load_scene
from semsafe.sim.scenes import SCENE_DIR

setup = SceneSetup(load_scene(SCENE_DIR / "laptop_books_cup_of_water.yaml"))
safety_filter = setup.make_filter("semantic", rate_hz=45.0)
q = setup.start_q
state = safety_filter.kinematics.compute(q)
# Ask for 0.5 m/s toward the laptop, with a tilt.
toward_laptop = np.array([0.5, 0.25, 0.0]) - state.p_tcp
twist = np.concatenate([0.5 * toward_laptop / np.linalg.norm(toward_laptop), [0.6, 0.0, 0.0]])
u_cmd = np.linalg.pinv(state.J_tcp) @ twist
result = safety_filter.certify(q, u_cmd)
print("status:", result.status.value)
print("u_cmd  [rad/s]:", np.round(u_cmd, 3))
print("u_cert [rad/s]:", np.round(result.u_cert, 3))
print(
    "TCP velocity commanded / certified [m/s]:",
    np.round(state.J_tcp[:3] @ u_cmd, 3),
    np.round(state.J_tcp[:3] @ result.u_cert, 3),
)
print(f"{result.rows} QP rows, {len(result.h)} barriers, smallest h = {result.h.min():.3f}")
print("active:", result.active[:5])
