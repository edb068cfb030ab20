"""RGB-D frames of a scene file rendered with MuJoCo offscreen (EGL), as a hand-held sweep.

Cameras: ``views`` poses on an arc in front of and beside the table (azimuth sweeping
-150 ... 150 deg around the objects' centre, the robot's side left out, elevation 35 ... 60 deg
down, distance 0.75 ... 1.05 m, a little hand jitter), all looking at the objects' centre.
The arm (its collision spheres, the geometry semsafe models it by) stands at the scene's start
configuration holding the held object, visible as on a real robot (``show_robot=False`` hides
both); every frame records those joint positions (``q_robot``) so perception can remove the
robot's own pixels. The table and every object part are drawn, and MuJoCo's segmentation
buffer gives the instance masks (id k + 1 for the k-th scene object, 0 for the table, the
robot and the background).

Depth noise (``DepthNoise``): the axial noise of structured-light and time-of-flight sensors
grows with distance, sigma(z) = sigma_0 + k (z - z_0)^2 (Nguyen, Izadi and Lovell 2012:
sigma_0 = 1.2 mm, k = 1.9 mm/m^2, z_0 = 0.4 m), a fraction of pixels at depth edges (a jump
above ``edge_jump``) is missing, as are readings beyond ``max_range``; depth is then
quantised to the 1 mm of a uint16 PNG.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.world.scene import Scene

HIDDEN_GROUP = 5
SCENERY = ("table", "charuco_board")
"""Geoms drawn that are no object (instance 0): the table and a calibration board on it."""


@dataclass(frozen=True)
class DepthNoise:
    """Distance-dependent depth noise and missing pixels (module doc). ``enabled=False``: exact."""

    enabled: bool = True
    sigma_0: float = 0.0012
    k: float = 0.0019
    z_0: float = 0.4
    edge_jump: float = 0.02
    edge_dropout: float = 0.5
    max_range: float = 3.0

    def apply(self, depth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Noisy copy of ``depth`` (H, W) [m]; 0 marks a missing pixel."""
        out = depth.astype(np.float64).copy()
        out[(out <= 0) | (out > self.max_range)] = 0.0
        if not self.enabled:
            return np.round(out * 1000.0) / 1000.0
        valid = out > 0
        sigma = self.sigma_0 + self.k * (out - self.z_0) ** 2
        out[valid] += rng.normal(size=int(valid.sum())) * sigma[valid]
        jump = np.zeros_like(out, dtype=bool)
        jump[:, 1:] |= np.abs(np.diff(depth, axis=1)) > self.edge_jump
        jump[1:, :] |= np.abs(np.diff(depth, axis=0)) > self.edge_jump
        out[jump & (rng.random(out.shape) < self.edge_dropout)] = 0.0
        return np.round(np.clip(out, 0.0, None) * 1000.0) / 1000.0


def sweep_poses(views: int, rng: np.random.Generator) -> list[tuple[float, float, float]]:
    """(azimuth [deg], elevation [deg], distance [m]) of each view of the hand-held sweep."""
    t = np.linspace(0.0, 1.0, views) if views > 1 else np.array([0.5])
    azimuth = -150.0 + 300.0 * t + rng.normal(0.0, 3.0, views)
    elevation = -35.0 - 25.0 * np.abs(np.sin(3.0 * np.pi * t)) + rng.normal(0.0, 2.0, views)
    distance = 0.9 + 0.15 * np.cos(2.0 * np.pi * t) + rng.normal(0.0, 0.02, views)
    return list(zip(azimuth.tolist(), elevation.tolist(), distance.tolist(), strict=True))


def render_scene(
    scene: Scene,
    views: int = 60,
    width: int = 640,
    height: int = 480,
    noise: DepthNoise | None = None,
    seed: int = 0,
    show_robot: bool = True,
    progress: Callable[[int], None] | None = None,
) -> list[RGBDFrame]:
    """Render ``views`` RGB-D frames of ``scene`` (module doc) with instance masks and labels;
    ``progress`` is called with the number of frames rendered so far. Headless, MuJoCo must have
    been imported with ``MUJOCO_GL=egl`` (the ``semsafe`` command sets it)."""
    import mujoco

    from semsafe.sim.mujoco_scene import build_model, place_objects
    from semsafe.sim.scene_setup import SceneSetup

    rng = np.random.default_rng(seed)
    setup = SceneSetup(scene)
    model = build_model(scene, setup.kinematics)
    data = mujoco.MjData(model)
    joints = setup.robot.joints
    data.qpos[[model.joint(j).qposadr[0] for j in joints]] = setup.start_q
    place_objects(model, data, scene, 0.0)
    mujoco.mj_forward(model, data)
    centre = np.mean([p.position for o in scene.objects if o.motion.is_present(0.0) for p in o.parts], axis=0)
    poses = [(az, el, dist, centre + rng.normal(0.0, 0.01, 3)) for az, el, dist in sweep_poses(views, rng)]
    cameras = Cameras(model, scene, setup.robot.spheres, poses, width, height, noise, show_robot)
    frames = []
    for i in range(len(poses)):
        frames.append(cameras.render(data, i, setup.start_q if show_robot else None, rng, f"{i:06d}"))
        if progress is not None:
            progress(len(frames))
    cameras.close()
    return frames


FIXED_POSES = ((135.0, -45.0, 1.15, (0.5, 0.0, 0.1)), (-135.0, -45.0, 1.15, (0.5, 0.0, 0.1)))
"""(azimuth [deg], elevation [deg], distance [m], look-at point [m]) of the two fixed cameras
of a live map: across the table from the robot, one to each side, the arm in view."""


class Cameras:
    """Cameras at given poses rendering a scene's model in any state (its mocap bodies where they
    are): the hand-held sweep (``render_scene``) and the fixed cameras of a live map.

    Args:
        model: The scene's model (``mujoco_scene.build_model``); its geom groups are set so
            that the table, the objects and (``show_robot``) the robot's spheres and held
            object are drawn.
        poses: (azimuth [deg], elevation [deg], distance [m], look-at (3,) [m]) per camera, or
            its T_world_camera (4, 4) (x right, y down, z forward; a camera on the wrist).
        shadows: Whether the colour images have shadows and reflections (a tenth of the
            render time without them on a CPU; depth and masks are the same).
    """

    def __init__(
        self,
        model,
        scene: Scene,
        robot_spheres,
        poses,
        width: int = 640,
        height: int = 480,
        noise: DepthNoise | None = None,
        show_robot: bool = True,
        shadows: bool = True,
    ) -> None:
        import mujoco

        self.model, self.poses, self.width, self.height = model, list(poses), width, height
        self.noise = noise or DepthNoise()
        self.instance = np.zeros(model.ngeom, dtype=np.int32)
        robot_geoms = {sp.name for sp in robot_spheres} | {"held"}
        names = [o.name for o in scene.objects]
        for g in range(model.ngeom):
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
            if "/part" in name:
                self.instance[g] = 1 + names.index(name.split("/part")[0])
            elif name in SCENERY or (show_robot and name in robot_geoms):
                model.geom_group[g] = 0
            else:
                model.geom_group[g] = HIDDEN_GROUP
        model.vis.global_.offwidth = max(width, model.vis.global_.offwidth)
        model.vis.global_.offheight = max(height, model.vis.global_.offheight)
        model.vis.global_.ipd = 0.0  # mono rendering averages two eyes ipd apart; make them one
        self.option = mujoco.MjvOption()
        self.option.geomgroup[:] = 1
        self.option.geomgroup[HIDDEN_GROUP] = 0
        self.labels = {k + 1: name for k, name in enumerate(names)}
        self.renderer = mujoco.Renderer(model, height, width)
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = shadows

    def render(
        self,
        data,
        index: int,
        q_robot: np.ndarray | None,
        rng: np.random.Generator,
        name: str,
        time: float | None = None,
    ) -> RGBDFrame:
        """The frame of camera ``index`` of the state ``data`` (after ``mj_forward``), recording
        the robot's joint positions ``q_robot`` (None: no robot in view) and the time [s]."""
        import mujoco

        pose = self.poses[index]
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        if not isinstance(pose, np.ndarray):
            az, el, dist, lookat = pose
            camera.lookat[:] = lookat
            camera.azimuth, camera.elevation, camera.distance = az, el, dist
        r = self.renderer
        r.update_scene(data, camera, self.option)
        if isinstance(pose, np.ndarray):  # T_world_camera: both eyes' GL cameras put there
            for gl in r.scene.camera:
                gl.pos[:], gl.forward[:], gl.up[:] = pose[:3, 3], pose[:3, 2], -pose[:3, 1]
        r.disable_depth_rendering()
        r.disable_segmentation_rendering()
        color = r.render().copy()
        r.enable_depth_rendering()
        depth = r.render().copy()
        r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        seg = r.render().copy()
        r.disable_segmentation_rendering()
        gl_cam = r.scene.camera[0]
        ids = seg[..., 0]
        is_geom = (seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (
            ids >= 0
        )  # an int: an enum compares per pixel
        masks = np.where(is_geom, self.instance[np.clip(ids, 0, self.model.ngeom - 1)], 0).astype(np.int32)
        return RGBDFrame(
            name=name,
            color=color,
            depth=self.noise.apply(depth, rng).astype(np.float32),
            intrinsics=_intrinsics(gl_cam, self.width, self.height),
            T_world_camera=_camera_pose(gl_cam),
            masks=masks,
            labels=self.labels,
            q_robot=None if q_robot is None else np.array(q_robot, float),
            time=time,
        )

    def close(self) -> None:
        """Free the renderer's GL context."""
        self.renderer.close()


def _intrinsics(gl_cam, width: int, height: int) -> np.ndarray:
    """K of MuJoCo's symmetric frustum: f = H near / (top - bottom), square pixels."""
    fy = height * gl_cam.frustum_near / (gl_cam.frustum_top - gl_cam.frustum_bottom)
    return np.array([[fy, 0.0, width / 2.0], [0.0, fy, height / 2.0], [0.0, 0.0, 1.0]])


def _camera_pose(gl_cam) -> np.ndarray:
    """T_world_camera in the computer-vision frame (x right, y down, z forward). MuJoCo's
    camera axes are float32, orthonormal to ~1e-7; they are made orthonormal in float64 (Gram-
    Schmidt, forward kept) so that the pose is a rotation a quaternion (``/tf``) holds exactly."""
    forward = np.array(gl_cam.forward, float)
    forward /= np.linalg.norm(forward)
    up = np.array(gl_cam.up, float)
    up -= (up @ forward) * forward
    up /= np.linalg.norm(up)
    right = np.cross(forward, up)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = right, -up, forward
    T[:3, 3] = gl_cam.pos
    return T
