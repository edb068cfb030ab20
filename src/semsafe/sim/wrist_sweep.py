"""A simulated camera on the robot's wrist: the arm moves, the camera sees from its hand.

The camera is mounted at ``WRIST_MOUNT`` = T_tcp_camera (6 cm beside the TCP, 5 cm back toward
the flange, looking along the TCP's z tilted by 12 deg): the truth that ``semsafe calibrate``
must recover. Each view is a camera pose T_world_camera looking at a point of the table; the
arm reaches it by inverse kinematics from its home (``reach_pose``: T_world_tcp = T_world_camera
X^-1); a pose out of reach is drawn again. Two sweeps:

- ``desk``: look-at points across the table (y -0.6-0.6 m), every other one on the table top
  (x 0.2-0.75 m, z up to 0.15 m) or above its far half (x 0.55-0.8 m, z 0.3-0.6 m), the
  camera 0.55-0.75 m above the table, for perceiving a scene;
- ``board``: views of a ChArUco board lying on the table at (0.5, 0, 0), from 0.35-0.5 m, tilted
  20-45 deg and turned about the optical axis (hand-eye calibration needs rotations about
  several axes).

Every frame records the joints it was taken at (``q_robot``), so its pose is also the TCP pose
times the mount, as a wrist camera's is on a real robot.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from semsafe.exceptions import InvalidInputError
from semsafe.perception.hand_eye import CharucoBoard
from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.perception.tf_buffer import transform_matrix
from semsafe.world.scene import Scene

WRIST_MOUNT = transform_matrix(
    [0.06, 0.0, -0.05], Rotation.from_euler("zy", [90.0, 12.0], degrees=True).as_quat()
)
"""T_tcp_camera of the simulated wrist camera (module doc)."""
BOARD_CENTRE = np.array([0.5, 0.0, 0.0])
ATTEMPTS = 8


def look_at(eye: np.ndarray, target: np.ndarray, roll_deg: float = 0.0) -> np.ndarray:
    """T_world_camera (4, 4) of a camera at ``eye`` (3,) [m] looking at ``target`` (x right,
    y down, z forward; image rows level with the table at zero roll), turned by ``roll_deg``
    about its optical axis."""
    z = np.asarray(target, float) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x = x / np.linalg.norm(x) if np.linalg.norm(x) > 1e-6 else np.array([0.0, -1.0, 0.0])
    R = np.column_stack([x, np.cross(z, x), z]) @ Rotation.from_euler("z", roll_deg, degrees=True).as_matrix()
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, eye
    return T


def camera_target(kind: str, t: float, rng: np.random.Generator, high: bool = False) -> np.ndarray:
    """A camera pose T_world_camera at the fraction ``t`` in [0, 1] of the ``desk`` or ``board``
    sweep (module doc), drawn with ``rng``; ``high``: a desk view of what stands or floats up to
    0.6 m above the table, not of the table top."""
    if kind == "desk":
        x, z = (
            (0.55 + 0.25 * rng.random(), 0.3 + 0.3 * rng.random())
            if high
            else (0.2 + 0.55 * rng.random(), 0.15 * rng.random())
        )
        target = np.array([x, -0.6 + 1.2 * t, z])
        eye = np.array([0.1 + 0.15 * rng.random(), 0.5 * target[1], 0.55 + 0.2 * rng.random()])
        return look_at(eye, target, rng.normal(0.0, 5.0))
    azimuth = np.radians(180.0 + 140.0 * (t - 0.5) + rng.normal(0.0, 5.0))
    tilt = np.radians(20.0 + 25.0 * rng.random())
    r = 0.35 + 0.15 * rng.random()
    direction = [np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), np.cos(tilt)]
    return look_at(BOARD_CENTRE + r * np.array(direction), BOARD_CENTRE, rng.uniform(-30.0, 30.0))


def add_board(spec, board: CharucoBoard, pixels_per_square: int = 80) -> None:
    """Lay ``board`` on the table centred at ``BOARD_CENTRE`` (a 2 mm textured plate)."""
    import mujoco

    gray = board.image(pixels_per_square)
    rgb = np.repeat(gray[:, :, None], 3, axis=2)
    texture = spec.add_texture(name="charuco", type=mujoco.mjtTexture.mjTEXTURE_2D)
    texture.width, texture.height, texture.nchannel = rgb.shape[1], rgb.shape[0], 3
    texture.data = rgb.tobytes()
    material = spec.add_material(name="charuco")
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "charuco"
    w, h = board.size
    spec.worldbody.add_geom(
        name="charuco_board", type=mujoco.mjtGeom.mjGEOM_BOX, size=[w / 2, h / 2, 0.001],
        pos=BOARD_CENTRE + np.array([0.0, 0.0, 0.001]), material="charuco", contype=0, conaffinity=0,
    )  # fmt: skip


def render_wrist_sweep(
    scene: Scene,
    kind: str = "desk",
    views: int = 12,
    width: int = 640,
    height: int = 480,
    noise=None,
    seed: int = 0,
    board: CharucoBoard | None = None,
    mount: np.ndarray = WRIST_MOUNT,
) -> list[RGBDFrame]:
    """``views`` frames of the wrist camera (module doc), the arm in view, a ChArUco ``board``
    on the table where given. Raises ``InvalidInputError`` when the arm reaches none of the
    poses drawn for a view."""
    import mujoco

    from semsafe.control.runtime.diff_ik import reach_pose
    from semsafe.perception.wrist_camera import tcp_transform
    from semsafe.sim.camera import Cameras
    from semsafe.sim.mujoco_scene import build_spec, place_objects
    from semsafe.sim.scene_setup import SceneSetup

    rng = np.random.default_rng(seed)
    setup = SceneSetup(scene)
    kin = setup.kinematics
    configurations, poses = [], []
    mount_inv = np.linalg.inv(mount)
    for i in range(views):
        for _ in range(ATTEMPTS):  # a pose drawn again where the arm cannot reach it
            T_tcp = camera_target(kind, i / max(views - 1, 1), rng, high=i % 2 == 1) @ mount_inv
            try:
                q = reach_pose(kin, T_tcp[:3, 3], T_tcp[:3, :3], setup.robot.q_home)
            except InvalidInputError:
                continue
            configurations.append(q)
            poses.append(tcp_transform(kin.compute(q)) @ mount)
            break
        else:
            raise InvalidInputError(f"the arm reaches none of {ATTEMPTS} poses drawn for wrist view {i}")
    spec = build_spec(scene, kin)
    if board is not None:
        add_board(spec, board)
    model = spec.compile()
    data = mujoco.MjData(model)
    qadr = [model.joint(j).qposadr[0] for j in setup.robot.joints]
    cameras = Cameras(model, scene, setup.robot.spheres, poses, width, height, noise)
    frames = []
    for i, q in enumerate(configurations):
        data.qpos[qadr] = q
        place_objects(model, data, scene, 0.0)
        mujoco.mj_forward(model, data)
        frames.append(cameras.render(data, i, q, rng, f"{i:06d}"))
    cameras.close()
    return frames
