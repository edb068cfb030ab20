"""RGB-D frames in the TUM RGB-D layout (Sturm et al., IROS 2012), read and written.

    rgb.txt           "timestamp filename" per line (# comments), colour PNGs
    depth.txt         "timestamp filename", 16-bit PNGs at 5000 units per metre (0 = no reading)
    groundtruth.txt   "timestamp tx ty tz qx qy qz qw": the colour camera's optical centre in the
                      world (x right, y down, z forward), quaternion (x, y, z, w)
    intrinsics.txt    optional 3x3 K; without it the Freiburg camera the folder's name gives
                      (``freiburg1``/``2``/``3``, TUM's published colour intrinsics)

Each colour image pairs with the depth image nearest in time (within ``pair_tolerance`` [s],
each depth used once, as TUM's ``associate.py``), and its pose is the ground truth
interpolated at its stamp (slerp; exact at a stamp of its own). Colour images with no depth or
outside the ground truth's time span are skipped and counted in ``skipped``, as the TUM tools
do. semsafe's copies add ``masks/`` (16-bit instance ids, named as the colour images),
``labels.json``, ``robot.json`` and ``joints.txt`` ("timestamp q1 ... qn").
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np
from PIL import Image
from scipy.spatial.transform import Rotation

from semsafe.exceptions import FrameError
from semsafe.perception.frame_folder import load_robot_info, read_image
from semsafe.perception.rgbd_frame import RGBDFrame, depth_units
from semsafe.perception.source_options import SourceOptions
from semsafe.perception.tf_buffer import TransformBuffer

DEPTH_SCALE = 5000.0
FREIBURG_K = {  # fx, fy, cx, cy of the colour cameras (TUM RGB-D "file formats" page)
    "freiburg1": (517.3, 516.5, 318.6, 255.3),
    "freiburg2": (520.9, 521.0, 325.1, 249.7),
    "freiburg3": (535.4, 539.2, 320.1, 247.6),
}


def _table(path: Path, columns: int) -> list[list[str]]:
    """The rows of a TUM text file (comments and blank lines skipped), ``columns`` fields each."""
    if not path.exists():
        raise FrameError(str(path), f"missing {path.name} (TUM RGB-D layout)")
    rows = []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        fields = line.split()
        if not fields or fields[0].startswith("#"):
            continue
        if len(fields) != columns:
            raise FrameError(f"{path.name}:{n}", f"{len(fields)} fields, {columns} expected: {line!r}")
        rows.append(fields)
    return rows


def _stamps(rows: list[list[str]], path: Path) -> np.ndarray:
    try:
        return np.array([float(r[0]) for r in rows])
    except ValueError as exc:
        raise FrameError(path.name, f"a time stamp is not a number: {exc}") from exc


def tum_intrinsics(root: Path) -> np.ndarray:
    """K (3, 3) of the folder (module doc)."""
    if (root / "intrinsics.txt").exists():
        K = np.loadtxt(root / "intrinsics.txt", dtype=float)
        if K.shape != (3, 3):
            raise FrameError("intrinsics.txt", "must hold a 3x3 matrix")
        return K
    for name, (fx, fy, cx, cy) in FREIBURG_K.items():
        if name in root.resolve().name:
            return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
    raise FrameError(str(root), "no intrinsics.txt and no freiburg1/2/3 in the folder's name: K is unknown")


class TumSource:
    """The frames of a TUM RGB-D folder (module doc)."""

    def __init__(self, folder: str | Path, options: SourceOptions) -> None:
        root = self.root = Path(folder)
        self.options = options
        self.K = tum_intrinsics(root)
        self.rgb = _table(root / "rgb.txt", 2)
        self.depth = _table(root / "depth.txt", 2)
        truth = _table(root / "groundtruth.txt", 8)
        self.poses = TransformBuffer(tolerance=options.pair_tolerance)
        for stamp, values in zip(_stamps(truth, root / "groundtruth.txt"), truth, strict=True):
            v = np.array(values[1:], float)
            if not np.all(np.isfinite(v)):
                raise FrameError("groundtruth.txt", f"pose at {stamp} is not finite")
            self.poses.add("world", "camera", stamp, v[:3], v[3:], static=False)
        self.joints = _joints(root / "joints.txt")
        self.robot_info = load_robot_info(root)
        labels = root / "labels.json"
        self.labels = (
            {int(k): v for k, v in json.loads(labels.read_text()).items()} if labels.exists() else {}
        )
        self.description = f"TUM RGB-D folder {root} ({len(self.rgb)} colour, {len(self.depth)} depth images)"
        self.skipped = 0
        self.expected_frames = options.expected(min(len(self.rgb), len(self.depth)))

    def _pairs(self) -> Iterator[tuple[float, str, str]]:
        """(stamp, colour file, depth file), each depth image used once (module doc)."""
        t_rgb, t_depth = (
            _stamps(self.rgb, self.root / "rgb.txt"),
            _stamps(self.depth, self.root / "depth.txt"),
        )
        order = np.argsort(t_depth)
        t_depth = t_depth[order]
        used = np.zeros(len(t_depth), bool)
        for k in np.argsort(t_rgb, kind="stable"):
            j = int(np.searchsorted(t_depth, t_rgb[k]))
            near = [i for i in (j - 1, j) if 0 <= i < len(t_depth) and not used[i]]
            best = min(near, key=lambda i: abs(t_depth[i] - t_rgb[k]), default=None)
            if best is None or abs(t_depth[best] - t_rgb[k]) > self.options.pair_tolerance:
                self.skipped += 1
                continue
            used[best] = True
            yield t_rgb[k], self.rgb[k][1], self.depth[order[best]][1]

    def _frame(self, index: int, t: float, color: str, depth: str) -> RGBDFrame | None:
        name = f"{index:06d}"
        try:
            T = self.poses.lookup("world", "camera", t)
        except FrameError:
            self.skipped += 1
            return None
        raw = read_image(self.root / depth, name)
        if raw.ndim != 2 or not np.issubdtype(raw.dtype, np.integer):
            raise FrameError(name, f"{depth} must be a 16-bit depth image")
        mask = self.root / "masks" / Path(color).name
        return RGBDFrame(
            name=name,
            color=np.asarray(Image.fromarray(read_image(self.root / color, name)).convert("RGB")),
            depth=raw.astype(np.float32) / np.float32(DEPTH_SCALE),
            intrinsics=self.K,
            T_world_camera=T,
            masks=read_image(mask, name).astype(np.int32) if mask.exists() else None,
            labels=self.labels if mask.exists() else {},
            q_robot=self.joints.get(float(t)),
            time=float(t),
        )

    def __iter__(self) -> Iterator[RGBDFrame]:
        self.skipped = 0
        from semsafe.perception.wrist_camera import on_wrist

        frames = (self._frame(i, *pair) for i, pair in enumerate(self._pairs()))
        return on_wrist(self.options.kept(f for f in frames if f is not None), self.robot_info, self.options)


def _joints(path: Path) -> dict[float, np.ndarray]:
    """semsafe's ``joints.txt``: {stamp [s]: q (n,) [rad]} (empty without the file)."""
    if not path.exists():
        return {}
    rows = [line.split() for line in path.read_text().splitlines() if line.strip() and line[0] != "#"]
    try:
        return {float(r[0]): np.array(r[1:], float) for r in rows}
    except ValueError as exc:
        raise FrameError(path.name, f"must hold 'timestamp q1 ... qn' rows of numbers: {exc}") from exc


def write_tum(
    folder: str | Path, frames: Iterable[RGBDFrame], robot_info: dict | None = None, rate: float = 30.0
) -> int:
    """Write ``frames`` in the TUM layout (module doc; intrinsics.txt from the first frame),
    stamps their ``time`` or index / ``rate``. Returns the number of frames written."""
    root = Path(folder)
    for sub in ("rgb", "depth"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    rgb, depth, truth, joints, labels = [], [], [], [], {}
    for i, f in enumerate(frames):
        stamp = f"{f.time if f.time is not None else i / rate:.6f}"
        if not rgb:
            np.savetxt(root / "intrinsics.txt", f.intrinsics)
        Image.fromarray(f.color).save(root / "rgb" / f"{stamp}.png")
        Image.fromarray(depth_units(f.depth, DEPTH_SCALE)).save(root / "depth" / f"{stamp}.png")
        x, y, z, w = Rotation.from_matrix(f.T_world_camera[:3, :3]).as_quat()
        p = f.T_world_camera[:3, 3]
        rgb.append(f"{stamp} rgb/{stamp}.png")
        depth.append(f"{stamp} depth/{stamp}.png")
        truth.append(" ".join([stamp] + [repr(float(v)) for v in (*p, x, y, z, w)]))
        if f.masks is not None:
            (root / "masks").mkdir(exist_ok=True)
            Image.fromarray(f.masks.astype(np.uint16)).save(root / "masks" / f"{stamp}.png")
        if f.q_robot is not None:
            joints.append(" ".join([stamp] + [repr(float(v)) for v in f.q_robot]))
        labels.update(f.labels)
    header = "# written by semsafe\n# timestamp "
    (root / "rgb.txt").write_text(header + "filename\n" + "\n".join(rgb) + "\n")
    (root / "depth.txt").write_text(header + "filename\n" + "\n".join(depth) + "\n")
    (root / "groundtruth.txt").write_text(header + "tx ty tz qx qy qz qw\n" + "\n".join(truth) + "\n")
    if joints:
        (root / "joints.txt").write_text("\n".join(joints) + "\n")
    if labels:
        (root / "labels.json").write_text(json.dumps({str(k): v for k, v in sorted(labels.items())}))
    if robot_info is not None:
        (root / "robot.json").write_text(json.dumps(robot_info, indent=1))
    return len(rgb)
