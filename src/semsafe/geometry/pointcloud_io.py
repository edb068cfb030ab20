"""Point clouds from files: ``.ply`` (ascii, binary little/big endian), ``.pcd`` (ascii, binary),
``.xyz`` / ``.txt`` (whitespace- or comma-separated, first three columns) and ``.npy`` (N, 3).

Only the vertex positions are read (x, y, z in metres). Every failure raises
``PointCloudError`` naming the file and what is wrong; nothing is returned half-read.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from semsafe.exceptions import PointCloudError
from semsafe.geometry.fitting.cloud_units import implausible_extent

log = logging.getLogger(__name__)

FORMATS = (".ply", ".pcd", ".xyz", ".txt", ".npy")
_PLY_TYPES = {
    "char": "i1",
    "int8": "i1",
    "uchar": "u1",
    "uint8": "u1",
    "short": "i2",
    "int16": "i2",
    "ushort": "u2",
    "uint16": "u2",
    "int": "i4",
    "int32": "i4",
    "uint": "u4",
    "uint32": "u4",
    "float": "f4",
    "float32": "f4",
    "double": "f8",
    "float64": "f8",
}


MAX_COORDINATE = 1e3
"""[m] Points farther than this from the robot base are no measurement of its workspace (and
their squares overflow the fits)."""


def load_points(path: str | Path) -> np.ndarray:
    """Read a point cloud (N, 3) [m]; raises ``PointCloudError`` on any problem."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in FORMATS:
        raise PointCloudError(str(p), f"unknown point-cloud format {suffix!r}; valid: {', '.join(FORMATS)}")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise PointCloudError(str(p), f"cannot read file: {exc.strerror}") from exc
    try:
        if suffix == ".npy":
            import io

            points = np.load(io.BytesIO(data), allow_pickle=False)
        elif suffix == ".ply":
            points = _read_ply(data)
        elif suffix == ".pcd":
            points = _read_pcd(data)
        else:
            text = data.decode("utf-8").replace(",", " ")
            rows = [
                line.split()[:3] for line in text.splitlines() if line.strip() and not line.startswith("#")
            ]
            points = np.array(rows, dtype=float)
    except PointCloudError as exc:
        raise PointCloudError(str(p), exc.reason) from exc
    except (ValueError, UnicodeDecodeError, IndexError, KeyError, EOFError, TypeError) as exc:
        raise PointCloudError(str(p), f"malformed {suffix} file: {type(exc).__name__}: {exc}") from exc
    try:
        points = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise PointCloudError(str(p), f"not numbers: {exc}") from exc
    if points.ndim != 2 or points.shape[1] < 3:
        raise PointCloudError(str(p), f"expected N x 3 points, got shape {points.shape}")
    points = np.ascontiguousarray(points[:, :3])
    if not np.all(np.isfinite(points)):
        raise PointCloudError(str(p), "coordinates must be finite")
    if len(points) and np.abs(points).max() > MAX_COORDINATE:
        raise PointCloudError(
            str(p),
            f"coordinates reach {np.abs(points).max():.3g} m; clouds lie within {MAX_COORDINATE:g} m",
        )
    warning = implausible_extent(points)
    if warning:
        log.warning("%s: %s", p, warning)
    return points


def save_points(path: str | Path, points: np.ndarray) -> None:
    """Write points (N, 3) as ``.ply`` (binary little endian), ``.xyz``/``.txt`` or ``.npy``."""
    p = Path(path)
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    suffix = p.suffix.lower()
    if suffix == ".npy":
        np.save(p, pts)
    elif suffix in (".xyz", ".txt"):
        np.savetxt(p, pts, fmt="%.6f")
    elif suffix == ".ply":
        header = (
            f"ply\nformat binary_little_endian 1.0\nelement vertex {len(pts)}\n"
            "property double x\nproperty double y\nproperty double z\nend_header\n"
        )
        p.write_bytes(header.encode() + pts.astype("<f8").tobytes())
    else:
        raise PointCloudError(str(p), f"cannot write {suffix!r}; valid: .ply, .xyz, .txt, .npy")


def _read_ply(data: bytes) -> np.ndarray:
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise PointCloudError("", "not a PLY file (missing 'ply' magic or 'end_header')")
    body_start = data.index(b"\n", end) + 1
    header = data[:end].decode("ascii").splitlines()
    fmt, count, props, in_vertex = None, 0, [], False
    for line in header:
        words = line.split()
        if not words:
            continue
        if words[0] == "format":
            fmt = words[1]
        elif words[0] == "element":
            in_vertex = words[1] == "vertex"
            if in_vertex:
                count = int(words[2])
            elif not props and count == 0:
                raise PointCloudError("", "only PLY files whose first element is 'vertex' are read")
        elif words[0] == "property" and in_vertex:
            if words[1] == "list":
                raise PointCloudError("", "list properties on vertices are not supported")
            if words[1] not in _PLY_TYPES:
                raise PointCloudError(
                    "", f"unknown PLY property type {words[1]!r}; valid: {', '.join(sorted(_PLY_TYPES))}"
                )
            props.append((words[2], _PLY_TYPES[words[1]]))
    names = [n for n, _ in props]
    if not {"x", "y", "z"} <= set(names):
        raise PointCloudError("", "PLY vertices need x, y and z properties")
    if fmt == "ascii":
        rows = data[body_start:].decode("ascii").split("\n")[:count]
        table = np.array([r.split()[: len(props)] for r in rows], dtype=float)
        if table.shape != (count, len(props)):
            raise PointCloudError("", f"expected {count} vertex rows")
        cols = [names.index(c) for c in "xyz"]
        return table[:, cols]
    order = {"binary_little_endian": "<", "binary_big_endian": ">"}.get(fmt or "")
    if order is None:
        raise PointCloudError("", f"unknown PLY format {fmt!r}")
    dtype = np.dtype([(n, order + t) for n, t in props])
    if len(data) - body_start < count * dtype.itemsize:
        raise PointCloudError("", "PLY file is shorter than its header says")
    table = np.frombuffer(data, dtype=dtype, count=count, offset=body_start)
    return np.stack([table["x"], table["y"], table["z"]], axis=1).astype(float)


def _read_pcd(data: bytes) -> np.ndarray:
    header: dict[str, list[str]] = {}
    offset = 0
    while True:
        nl = data.find(b"\n", offset)
        if nl < 0:
            raise PointCloudError("", "PCD header has no DATA line")
        line = data[offset:nl].decode("ascii").strip()
        offset = nl + 1
        if not line or line.startswith("#"):
            continue
        key, *values = line.split()
        header[key.upper()] = values
        if key.upper() == "DATA":
            break
    fields = header.get("FIELDS", [])
    if not {"x", "y", "z"} <= set(fields):
        raise PointCloudError("", "PCD needs fields x, y and z")
    count = int(header.get("POINTS", header.get("WIDTH", ["0"]))[0])
    kind = header["DATA"][0]
    if kind == "ascii":
        rows = data[offset:].decode("ascii").split("\n")
        table = np.array([r.split() for r in rows if r.strip()][:count], dtype=float)
        return table[:, [fields.index(c) for c in "xyz"]]
    if kind != "binary":
        raise PointCloudError("", f"PCD DATA {kind!r} is not supported (ascii or binary)")
    sizes = [int(s) for s in header["SIZE"]]
    types = header["TYPE"]
    counts = [int(c) for c in header.get("COUNT", ["1"] * len(fields))]
    codes = {"F": "f", "I": "i", "U": "u"}
    dtype = np.dtype(
        [
            (f, f"<{codes[t]}{s}", (c,)) if c > 1 else (f, f"<{codes[t]}{s}")
            for f, s, t, c in zip(fields, sizes, types, counts, strict=True)
        ]
    )
    if len(data) - offset < count * dtype.itemsize:
        raise PointCloudError("", "PCD file is shorter than its header says")
    table = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
    return np.stack([table["x"], table["y"], table["z"]], axis=1).astype(float)
