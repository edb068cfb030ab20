"""RGB-D frame folders: semsafe's layout (read and written), Replica and ScanNet (read).

semsafe layout (``save_frames`` writes it, ``semsafe render`` produces it)::

    intrinsics.txt          3x3 K (pixels)
    color/NNNNNN.png|jpg    RGB
    depth/NNNNNN.png        uint16, depth_scale units per metre (default 1000; 0 = no reading)
    poses/NNNNNN.txt        4x4 camera-to-world (x right, y down, z forward)
    masks/NNNNNN.png        optional, uint16 instance ids (0 = background)
    labels.json             optional, {"id": "name"}
    depth_scale.txt         optional, the depth scale
    joints/NNNNNN.txt       optional, the robot's joint positions [rad] at that frame
    robot.json              optional, {"robot": "fr3", "held": {"name", "shape", "size"} | null}:
                            the robot in the frames and what it holds (for self-masking)

Replica (NICE-SLAM export): ``results/frameNNNNNN.jpg``, ``results/depthNNNNNN.png``,
``traj.txt`` (one row-major 4x4 camera-to-world per line) and ``cam_params.json``
({"camera": {"w", "h", "fx", "fy", "cx", "cy", "scale"}}). ScanNet (exported sens):
``color/N.jpg``, ``depth/N.png`` (1000 per metre), ``pose/N.txt``, ``intrinsic/
intrinsic_depth.txt`` (4x4); colour is resized to the depth image, as ScanNet records them
at different resolutions.

Every problem is a ``FrameError`` naming the frame or file: a missing pose or depth image,
a pose that is not finite (ScanNet marks lost tracking with -inf), sizes that differ.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from PIL import Image

from semsafe.exceptions import FrameError
from semsafe.perception.rgbd_frame import RGBDFrame, depth_units

LAYOUTS = ("semsafe", "replica", "scannet")


def detect_layout(folder: str | Path) -> str:
    """Which layout ``folder`` holds."""
    root = Path(folder)
    if not root.is_dir():
        raise FrameError(str(root), "not a folder")
    if (root / "traj.txt").exists() and (root / "results").is_dir():
        return "replica"
    if (root / "pose").is_dir() and (root / "intrinsic").is_dir():
        return "scannet"
    if (root / "poses").is_dir() and (root / "intrinsics.txt").exists():
        return "semsafe"
    raise FrameError(str(root), "no known frame layout (semsafe: intrinsics.txt + color/ depth/ poses/)")


def _matrix(path: Path, shape: tuple[int, int], frame: str) -> np.ndarray:
    try:
        m = np.loadtxt(path, dtype=float)
    except (OSError, ValueError) as exc:
        raise FrameError(frame, f"cannot read {path.name}: {exc}") from exc
    if shape[1] == -1:  # a vector of any length
        shape = (1, m.size)
    if m.size != shape[0] * shape[1] or m.size == 0:
        raise FrameError(frame, f"{path.name} must hold a {shape[0]}x{shape[1]} matrix, got {m.size} numbers")
    m = m.reshape(shape)
    if not np.all(np.isfinite(m)):
        raise FrameError(frame, f"{path.name} is not finite (lost tracking?)")
    return m


def read_image(path: Path, frame: str, mode: str | None = None) -> np.ndarray:
    """The image at ``path`` as an array (in PIL ``mode`` where given); unreadable: a FrameError."""
    try:
        with Image.open(path) as img:
            return np.asarray(img.convert(mode) if mode else img)
    except Image.DecompressionBombError as exc:
        raise FrameError(frame, f"{path.name} is too large an image: {exc}") from exc
    except OSError as exc:
        raise FrameError(frame, f"cannot read {path}: {exc}") from exc


def _depth_scale(path: Path) -> float:
    """The folder's depth scale (units per metre; 1000 without the file), finite and positive."""
    if not path.exists():
        return 1000.0
    try:
        scale = float(path.read_text())
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise FrameError(path.name, f"must hold one number (depth units per metre): {exc}") from exc
    if not (np.isfinite(scale) and scale > 0):
        raise FrameError(path.name, f"the depth scale must be a positive number, got {scale}")
    return scale


def _find(folder: Path, stem: str, frame: str, what: str) -> Path:
    for ext in (".png", ".jpg", ".jpeg"):
        if (folder / f"{stem}{ext}").exists():
            return folder / f"{stem}{ext}"
    raise FrameError(frame, f"missing {what} image {folder.name}/{stem}.png")


def _depth(path: Path, scale: float, frame: str) -> np.ndarray:
    raw = read_image(path, frame)
    if raw.ndim != 2 or not np.issubdtype(raw.dtype, np.integer):
        raise FrameError(frame, f"{path.name} must be a single-channel 16-bit depth image")
    return (raw.astype(np.float32) / np.float32(scale)).astype(np.float32)


def _numbered(folder: Path, pattern: str) -> list[tuple[str, int]]:
    out = []
    for p in folder.iterdir():
        m = re.fullmatch(pattern, p.name)
        if m:
            out.append((m.group(1), int(m.group(1))))
    return sorted(set(out), key=lambda item: item[1])


def iter_frames(folder: str | Path, stride: int = 1) -> Iterator[RGBDFrame]:
    """The frames of ``folder`` in order (every ``stride``-th), in any known layout."""
    root = Path(folder)
    layout = detect_layout(root)
    if layout == "replica":
        yield from _replica(root, stride)
        return
    if layout == "scannet":
        yield from _scannet(root, stride)
        return
    K = _matrix(root / "intrinsics.txt", (3, 3), "intrinsics.txt")
    scale = _depth_scale(root / "depth_scale.txt")
    labels = {}
    if (root / "labels.json").exists():
        try:
            labels = {int(k): str(v) for k, v in json.loads((root / "labels.json").read_text()).items()}
        except (ValueError, AttributeError) as exc:
            raise FrameError("labels.json", f"must map instance ids to names: {exc}") from exc
    stems = _numbered(root / "color", r"(\d+)\.(?:png|jpg|jpeg)")
    if not stems:
        raise FrameError(str(root / "color"), "no colour images")
    # A frame with depth but no colour is an error of its own, not a frame dropped silently.
    if (root / "depth").is_dir():
        stems = sorted(set(stems) | set(_numbered(root / "depth", r"(\d+)\.png")), key=lambda item: item[1])
    for stem, _ in stems[::stride]:
        pose = root / "poses" / f"{stem}.txt"
        if not pose.exists():
            raise FrameError(stem, f"missing pose poses/{stem}.txt")
        masks, q_robot = None, None
        if (root / "joints" / f"{stem}.txt").exists():
            q_robot = np.atleast_1d(_matrix(root / "joints" / f"{stem}.txt", (1, -1), stem).reshape(-1))
        if (root / "masks").is_dir():
            masks = read_image(_find(root / "masks", stem, stem, "mask"), stem).astype(np.int32)
        yield RGBDFrame(
            name=stem,
            color=read_image(_find(root / "color", stem, stem, "colour"), stem, "RGB"),
            depth=_depth(_find(root / "depth", stem, stem, "depth"), scale, stem),
            intrinsics=K,
            T_world_camera=_matrix(pose, (4, 4), stem),
            masks=masks,
            labels=labels,
            q_robot=q_robot,
        )


def load_frames(folder: str | Path, stride: int = 1) -> list[RGBDFrame]:
    """All frames of ``folder`` (``iter_frames``)."""
    return list(iter_frames(folder, stride))


def _replica(root: Path, stride: int) -> Iterator[RGBDFrame]:
    try:
        cam = json.loads((root / "cam_params.json").read_text())["camera"]
        K = np.array([[cam["fx"], 0, cam["cx"]], [0, cam["fy"], cam["cy"]], [0, 0, 1]], float)
        scale = float(cam.get("scale", 6553.5))
    except (OSError, ValueError, KeyError) as exc:
        raise FrameError("cam_params.json", f"Replica camera parameters unreadable: {exc}") from exc
    poses = np.loadtxt(root / "traj.txt", dtype=float, ndmin=2)
    stems = _numbered(root / "results", r"frame(\d+)\.(?:jpg|png)")
    for stem, index in stems[::stride]:
        if index >= len(poses):
            raise FrameError(stem, f"traj.txt has no pose for frame {index}")
        T = poses[index].reshape(4, 4)
        if not np.all(np.isfinite(T)):
            raise FrameError(stem, "pose in traj.txt is not finite")
        yield RGBDFrame(
            stem,
            read_image(_find(root / "results", f"frame{stem}", stem, "colour"), stem, "RGB"),
            _depth(_find(root / "results", f"depth{stem}", stem, "depth"), scale, stem),
            K,
            T,
        )


def _scannet(root: Path, stride: int) -> Iterator[RGBDFrame]:
    K = _matrix(root / "intrinsic" / "intrinsic_depth.txt", (4, 4), "intrinsic_depth.txt")[:3, :3]
    for stem, _ in _numbered(root / "color", r"(\d+)\.(?:jpg|png)")[::stride]:
        depth = _depth(_find(root / "depth", stem, stem, "depth"), 1000.0, stem)
        color = read_image(_find(root / "color", stem, stem, "colour"), stem, "RGB")
        if color.shape[:2] != depth.shape:
            color = np.asarray(Image.fromarray(color).resize(depth.shape[::-1], Image.BILINEAR))
        pose = root / "pose" / f"{stem}.txt"
        if not pose.exists():
            raise FrameError(stem, f"missing pose pose/{stem}.txt")
        yield RGBDFrame(stem, color, depth, K, _matrix(pose, (4, 4), stem))


def save_frames(
    folder: str | Path, frames: list[RGBDFrame], depth_scale: float = 1000.0, robot: dict | None = None
) -> None:
    """Write ``frames`` in the semsafe layout (module doc); the intrinsics of the first frame;
    ``robot`` is written as ``robot.json``."""
    root = Path(folder)
    for sub in ("color", "depth", "poses"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    np.savetxt(root / "intrinsics.txt", frames[0].intrinsics)
    (root / "depth_scale.txt").write_text(f"{depth_scale}\n")
    labels: dict[int, str] = {}
    for f in frames:
        Image.fromarray(f.color).save(root / "color" / f"{f.name}.png")
        Image.fromarray(depth_units(f.depth, depth_scale)).save(root / "depth" / f"{f.name}.png")
        np.savetxt(root / "poses" / f"{f.name}.txt", f.T_world_camera)
        if f.masks is not None:
            (root / "masks").mkdir(exist_ok=True)
            Image.fromarray(f.masks.astype(np.uint16)).save(root / "masks" / f"{f.name}.png")
        if f.q_robot is not None:
            (root / "joints").mkdir(exist_ok=True)
            np.savetxt(root / "joints" / f"{f.name}.txt", f.q_robot[None])
        labels.update(f.labels)
    if robot is not None:
        (root / "robot.json").write_text(json.dumps(robot, indent=1))
    if labels:
        (root / "labels.json").write_text(
            json.dumps({str(k): v for k, v in sorted(labels.items())}, indent=1)
        )


def load_robot_info(folder: str | Path) -> dict | None:
    """The folder's ``robot.json`` ({"robot", "held"}), or None when it has none."""
    path = Path(folder) / "robot.json"
    if not path.exists():
        return None
    try:
        info = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise FrameError("robot.json", f"unreadable: {exc}") from exc
    if not isinstance(info, dict) or not isinstance(info.get("robot", "fr3"), str):
        raise FrameError("robot.json", 'must be {"robot": NAME, "held": {"name", "shape", "size"} or null}')
    return info
