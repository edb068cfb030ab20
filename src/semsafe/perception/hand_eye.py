"""Hand-eye calibration of a wrist camera from views of a ChArUco board (OpenCV, the
``calibration`` extra).

For each view i the robot's TCP pose A_i = T_base_tcp(q_i) is known from its joints and the
board's pose B_i = T_camera_board is measured (ChArUco corners found, ``solvePnP``). The board
is fixed, so T_base_board = A_i X B_i for every i, and X = T_tcp_camera solves A_i^-1 A_j X =
X B_i B_j^-1 (OpenCV's ``calibrateHandEye``, Park and Martin's method by default). At least 3
views with rotations about different axes are needed; 10 or more are the norm. The residual
is how much the board's pose T_base_board = A_i X B_i spreads over the views (RMS [m], [deg]).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from semsafe.exceptions import FrameError
from semsafe.extras import require
from semsafe.perception.rgbd_frame import RGBDFrame

METHODS = ("park", "tsai", "horaud", "andreff", "daniilidis")
MIN_VIEWS = 3


def _cv2():
    return require("cv2", "calibration", "calibrate")


@dataclass(frozen=True)
class CharucoBoard:
    """A ChArUco board: ``squares`` (columns, rows), square and marker sides [m], the ArUco
    dictionary's OpenCV name."""

    squares: tuple[int, int] = (7, 5)
    square: float = 0.04
    marker: float = 0.03
    dictionary: str = "DICT_5X5_100"

    def __post_init__(self) -> None:
        if min(self.squares) < 2 or not 0 < self.marker < self.square:
            raise FrameError("--board", "a board needs at least 2x2 squares and 0 < marker < square")

    def opencv(self):
        cv2 = _cv2()
        ids = getattr(cv2.aruco, self.dictionary, None)
        if ids is None:
            raise FrameError("--board", f"no ArUco dictionary {self.dictionary!r} in OpenCV")
        dictionary = cv2.aruco.getPredefinedDictionary(ids)
        return cv2.aruco.CharucoBoard(self.squares, self.square, self.marker, dictionary)

    @property
    def size(self) -> tuple[float, float]:
        """(width, height) [m] of the squares' area."""
        return self.squares[0] * self.square, self.squares[1] * self.square

    def image(self, pixels_per_square: int = 100) -> np.ndarray:
        """The board as a printable grey image (rows, columns) uint8, no margin."""
        shape = (self.squares[0] * pixels_per_square, self.squares[1] * pixels_per_square)
        return self.opencv().generateImage(shape, marginSize=0)


def board_pose(frame: RGBDFrame, board: CharucoBoard, min_corners: int = 6) -> np.ndarray | None:
    """T_camera_board (4, 4) [m] seen in ``frame``'s colour image, or None where fewer than
    ``min_corners`` ChArUco corners are found. The frame's images are undistorted (K only)."""
    cv2 = _cv2()
    cv_board = board.opencv()
    gray = cv2.cvtColor(frame.color, cv2.COLOR_RGB2GRAY)
    corners, ids, _, _ = cv2.aruco.CharucoDetector(cv_board).detectBoard(gray)
    if ids is None or len(ids) < min_corners:
        return None
    object_points, image_points = cv_board.matchImagePoints(corners, ids)
    ok, rvec, tvec = cv2.solvePnP(object_points, image_points, frame.intrinsics, np.zeros(5))
    if not ok:
        return None
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = cv2.Rodrigues(rvec)[0], tvec.ravel()
    return T


@dataclass(frozen=True)
class HandEyeResult:
    """X = T_tcp_camera (4, 4) [m], the views used and skipped, and the board's spread."""

    T_tcp_camera: np.ndarray
    views: int
    skipped: int
    spread_m: float
    spread_deg: float

    def to_document(self) -> dict:
        return {
            "T_tcp_camera": self.T_tcp_camera.tolist(),
            "views": self.views,
            "skipped_views": self.skipped,
            "board_spread_m": self.spread_m,
            "board_spread_deg": self.spread_deg,
        }


def calibrate_hand_eye(
    views: Iterable[tuple[np.ndarray, RGBDFrame]], board: CharucoBoard, method: str = "park"
) -> HandEyeResult:
    """X from (T_base_tcp (4, 4), frame) pairs (module doc); views without the board are skipped."""
    cv2 = _cv2()
    if method not in METHODS:
        raise FrameError("--method", f"unknown hand-eye method {method!r}; known: {', '.join(METHODS)}")
    tcp, cam, skipped = [], [], 0
    for T_base_tcp, frame in views:
        B = board_pose(frame, board)
        if B is None:
            skipped += 1
            continue
        tcp.append(T_base_tcp)
        cam.append(B)
    if len(tcp) < MIN_VIEWS:
        raise FrameError(
            "calibrate", f"the board was found in {len(tcp)} views; at least {MIN_VIEWS} are needed"
        )
    flag = getattr(cv2, f"CALIB_HAND_EYE_{method.upper()}")
    R, t = cv2.calibrateHandEye(
        [A[:3, :3] for A in tcp],
        [A[:3, 3] for A in tcp],
        [B[:3, :3] for B in cam],
        [B[:3, 3] for B in cam],
        method=flag,
    )
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = R, t.ravel()
    boards = np.array([A @ X @ B for A, B in zip(tcp, cam, strict=True)])
    mean_p = boards[:, :3, 3].mean(axis=0)
    mean_R = Rotation.from_matrix(boards[:, :3, :3]).mean()
    angles = (Rotation.from_matrix(boards[:, :3, :3]) * mean_R.inv()).magnitude()
    return HandEyeResult(
        T_tcp_camera=X,
        views=len(tcp),
        skipped=skipped,
        spread_m=float(np.sqrt(np.mean(np.sum((boards[:, :3, 3] - mean_p) ** 2, axis=1)))),
        spread_deg=float(np.degrees(np.sqrt(np.mean(angles**2)))),
    )
