"""ROS image messages to and from arrays: ``sensor_msgs/Image`` and ``CompressedImage``.

Colour comes as ``rgb8``, ``bgr8``, ``rgba8``, ``bgra8`` or ``mono8`` (raw) or as JPEG/PNG
(compressed) and becomes (H, W, 3) uint8 RGB. Depth comes as ``16UC1``/``mono16``
[mm] or ``32FC1`` [m] (raw), or as image_transport's ``compressedDepth`` PNG (a 12-byte header,
then a 16-bit PNG [mm]), and becomes (H, W) float32 [m], 0 or NaN where there is no reading.
Any other encoding is a ``FrameError`` naming it and the ones read.
"""

from __future__ import annotations

import io

import numpy as np
from PIL import Image

from semsafe.exceptions import FrameError

COLOR_ENCODINGS = ("rgb8", "bgr8", "rgba8", "bgra8", "mono8")
DEPTH_ENCODINGS = ("16UC1", "mono16", "32FC1")
MM_PER_M = np.float32(1000.0)


def _pixels(msg, frame: str) -> np.ndarray:
    """The raw message's data as an (H, W, C) array of its encoding's type, rows unpadded."""
    enc = msg.encoding
    dtype, channels = {
        "rgb8": ("u1", 3),
        "bgr8": ("u1", 3),
        "rgba8": ("u1", 4),
        "bgra8": ("u1", 4),
        "mono8": ("u1", 1),
        "16UC1": ("u2", 1),
        "mono16": ("u2", 1),
        "32FC1": ("f4", 1),
    }.get(enc, (None, 0))
    if dtype is None:
        raise FrameError(
            frame, f"image encoding {enc!r} is not read; known: {COLOR_ENCODINGS + DEPTH_ENCODINGS}"
        )
    dt = np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<")
    row = msg.width * channels * dt.itemsize
    data = np.asarray(msg.data, dtype=np.uint8)
    if msg.step < row or data.size < msg.step * msg.height:
        raise FrameError(frame, f"image data holds {data.size} bytes, {msg.height} rows of {row} expected")
    rows = data[: msg.step * msg.height].reshape(msg.height, msg.step)[:, :row]
    return (
        np.ascontiguousarray(rows)
        .view(dt)
        .reshape(msg.height, msg.width, channels)
        .astype(dt.newbyteorder("="))
    )


def color_from_message(msg, frame: str) -> np.ndarray:
    """(H, W, 3) uint8 RGB of a raw or compressed colour message."""
    if hasattr(msg, "format"):  # CompressedImage
        try:
            with Image.open(io.BytesIO(np.asarray(msg.data, np.uint8).tobytes())) as img:
                return np.asarray(img.convert("RGB"))
        except OSError as exc:
            raise FrameError(frame, f"compressed colour ({msg.format!r}) unreadable: {exc}") from exc
    if msg.encoding not in COLOR_ENCODINGS:
        raise FrameError(frame, f"colour encoding {msg.encoding!r} is not read; known: {COLOR_ENCODINGS}")
    px = _pixels(msg, frame)
    if msg.encoding == "mono8":
        return np.repeat(px, 3, axis=2)
    rgb = px[:, :, :3]
    return np.ascontiguousarray(rgb[:, :, ::-1] if msg.encoding.startswith("bgr") else rgb)


def depth_from_message(msg, frame: str) -> np.ndarray:
    """(H, W) float32 depth [m] of a raw or ``compressedDepth`` message."""
    if hasattr(msg, "format"):
        raw = np.asarray(msg.data, np.uint8).tobytes()
        if "compressedDepth" not in msg.format or ("16UC1" not in msg.format and "mono16" not in msg.format):
            raise FrameError(
                frame, f"compressed depth {msg.format!r} is not read; known: 16UC1 compressedDepth png"
            )
        try:
            with Image.open(io.BytesIO(raw[12:])) as img:
                mm = np.asarray(img)
        except OSError as exc:
            raise FrameError(frame, f"compressedDepth PNG unreadable: {exc}") from exc
        return mm.astype(np.float32) / MM_PER_M
    if msg.encoding not in DEPTH_ENCODINGS:
        raise FrameError(frame, f"depth encoding {msg.encoding!r} is not read; known: {DEPTH_ENCODINGS}")
    px = _pixels(msg, frame)[:, :, 0]
    return px.astype(np.float32) if msg.encoding == "32FC1" else px.astype(np.float32) / MM_PER_M


def ids_from_message(msg, frame: str) -> np.ndarray:
    """(H, W) int32 instance ids of a ``16UC1``/``mono16`` message (semsafe's mask topic)."""
    if getattr(msg, "encoding", None) not in ("16UC1", "mono16"):
        raise FrameError(frame, "instance masks must be 16UC1 images")
    return _pixels(msg, frame)[:, :, 0].astype(np.int32)


def image_fields(array: np.ndarray, encoding: str) -> dict:
    """The ``sensor_msgs/Image`` fields (height, width, encoding, is_bigendian, step, data) of
    an (H, W[, C]) array in ``encoding`` (rgb8, 16UC1 or 32FC1), little-endian."""
    a = np.ascontiguousarray(
        array, dtype={"rgb8": "<u1", "16UC1": "<u2", "mono16": "<u2", "32FC1": "<f4"}[encoding]
    )
    h, w = a.shape[:2]
    return {
        "height": h,
        "width": w,
        "encoding": encoding,
        "is_bigendian": 0,
        "step": a.nbytes // h,
        "data": a.reshape(-1).view(np.uint8),
    }
