"""Camera calibration: [ParallelScara]'s checkerboard scale calibration (eq 4) and a full OpenCV calibration.

- :class:`ScaleCalibration` ([ParallelScara] §3.1.4, eq 4, Figs 8-9): one scale s_c and an
  offset, x = s_c x_im - v_x (+ t_x), y = -s_c y_im + v_y + t_y, fitted to the
  detected corners of a 10 x 10 board of 10 mm squares lying at a known place on
  the table (the paper: centred on x = 0 at t_y = 95 mm); evaluated as Fig 9 by
  the distance between the points eq 4 predicts and where the corners really are.
- :class:`CameraCalibration`: intrinsics + distortion from several board views
  (``findChessboardCorners`` + ``cornerSubPix`` + ``calibrateCamera``), RMS
  reprojection error, undistortion, and the table pose (from one view of the board
  on the table) giving pixel <-> table metres on any plane z.
- :func:`save_calibration` / :func:`load_calibration`: versioned JSON.
"""

import json
from pathlib import Path

import numpy as np

from labkit.errors import CalibrationError, InputError
from labkit.vision._checks import as_bgr, as_points
from labkit.vision.board import board_points, find_board
from labkit.vision.camera import CameraModel

__all__ = ["ScaleCalibration", "CameraCalibration", "calibrate_camera", "save_calibration", "load_calibration",
           "FORMAT_VERSION"]

FORMAT_VERSION = 1


class ScaleCalibration:
    """[ParallelScara]'s eq 4: pixel (x_im, y_im) -> table (x, y) with one scale and an offset.

    Attributes
    ----------
    scale : float
        s_c, metres per pixel (the paper: 0.241 mm/px).
    v_x, v_y : float
        s_c times the pixel column / row of the board centre, metres (paper: s_c 340, s_c 212).
    t_x, t_y : float
        Table position of the board centre, metres (paper: 0 and 95 mm).
    corners_px, corners_table : (N, 2)
        The detected corners and their true table positions (m).
    """

    def __init__(self, scale, v_x, v_y, t_y, t_x=0.0, corners_px=None, corners_table=None):
        self.scale, self.v_x, self.v_y, self.t_y, self.t_x = (float(v) for v in (scale, v_x, v_y, t_y, t_x))
        if not (np.isfinite(self.scale) and self.scale > 0):
            raise CalibrationError(f"scale must be a positive number of metres per pixel; got {scale!r}")
        self.corners_px = None if corners_px is None else np.asarray(corners_px, float).reshape(-1, 2)
        self.corners_table = None if corners_table is None else np.asarray(corners_table, float).reshape(-1, 2)

    def __repr__(self):
        return (f"ScaleCalibration(scale={self.scale * 1e3:.4f} mm/px, v_x={self.v_x * 1e3:.2f} mm, "
                f"v_y={self.v_y * 1e3:.2f} mm, t_y={self.t_y * 1e3:.1f} mm)")

    @classmethod
    def fit(cls, corners_px, corners_table):
        """Least-squares s_c, v_x, v_y from pixel corners (N, 2) and their table positions (N, 2) m.

        Solves x_i = s u_i + a, y_i = -s v_i + b for (s, a, b); then with the board
        centre (t_x, t_y) = mean of the table corners, v_x = t_x - a and v_y = b - t_y.
        """
        uv = as_points(corners_px, "corners_px").reshape(-1, 2)
        xy = as_points(corners_table, "corners_table").reshape(-1, 2)
        if len(uv) != len(xy) or len(uv) < 2:
            raise CalibrationError(f"need at least 2 matching corners; got {len(uv)} pixels, {len(xy)} positions")
        n = len(uv)
        A = np.zeros((2 * n, 3))
        A[:n, 0], A[:n, 1] = uv[:, 0], 1.0
        A[n:, 0], A[n:, 2] = -uv[:, 1], 1.0
        (s, a, b), *_ = np.linalg.lstsq(A, np.concatenate([xy[:, 0], xy[:, 1]]), rcond=None)
        t_x, t_y = xy.mean(axis=0)
        return cls(s, t_x - a, b - t_y, t_y, t_x, uv, xy)

    @classmethod
    def from_checkerboard(cls, image, squares=(10, 10), square_size=0.010, board_center=(0.0, 0.095)):
        """Eq 4 fitted to a board of ``squares`` squares of ``square_size`` m centred at ``board_center`` (m).

        The board is taken to lie square to the image (eq 4 has no rotation).
        Raises :class:`CalibrationError` when the board is not found.
        """
        if not (np.isfinite(square_size) and square_size > 0):
            raise InputError(f"square_size must be a positive length in metres; got {square_size!r}")
        G = find_board(image, squares)
        B = board_points(G.shape[:2], square_size)[..., :2] + np.asarray(board_center, float)
        return cls.fit(G.reshape(-1, 2), B.reshape(-1, 2))

    def pixel_to_table(self, uv):
        """Eq 4: pixels (..., 2) -> table (..., 2) metres."""
        uv = as_points(uv, "uv")
        x = self.scale * uv[..., 0] - self.v_x + self.t_x
        y = -self.scale * uv[..., 1] + self.v_y + self.t_y
        return np.stack([x, y], axis=-1)

    def table_to_pixel(self, xy):
        """Inverse of eq 4: table (..., 2) m -> pixels (..., 2)."""
        xy = as_points(xy, "xy")
        u = (xy[..., 0] + self.v_x - self.t_x) / self.scale
        v = (self.v_y + self.t_y - xy[..., 1]) / self.scale
        return np.stack([u, v], axis=-1)

    @property
    def centre_pixel(self):
        """Pixel of the board centre, (v_x / s_c, v_y / s_c) (the paper's (340, 212))."""
        return np.array([self.v_x / self.scale, self.v_y / self.scale])

    def errors(self):
        """Fig 9: distance (N,) m between eq 4's prediction for each detected corner and its true position."""
        if self.corners_px is None:
            raise CalibrationError("this calibration holds no corners to evaluate")
        return np.linalg.norm(self.pixel_to_table(self.corners_px) - self.corners_table, axis=-1)

    @property
    def max_error(self):
        """Largest Fig 9 error, metres (the paper reports 0.9 mm)."""
        return float(self.errors().max())

    def to_dict(self):
        return {"kind": "scale", "scale": self.scale, "v_x": self.v_x, "v_y": self.v_y, "t_x": self.t_x,
                "t_y": self.t_y}


class CameraCalibration:
    """Intrinsics K (3, 3), distortion (5,), image size; optionally the table pose R, t (table -> camera).

    ``rms`` is calibrateCamera's RMS reprojection error (px); ``per_view`` the RMS of each view.
    """

    def __init__(self, K, dist, size, rms=float("nan"), R=None, t=None, per_view=None):
        self.K = np.asarray(K, float).reshape(3, 3)
        self.dist = np.asarray(dist, float).reshape(-1)[:5]
        self.size = (int(size[0]), int(size[1]))
        self.rms = float(rms)
        self.R = None if R is None else np.asarray(R, float).reshape(3, 3)
        self.t = None if t is None else np.asarray(t, float).reshape(3)
        self.per_view = None if per_view is None else np.asarray(per_view, float)

    def __repr__(self):
        table = "set" if self.R is not None else "not set"
        return (f"CameraCalibration(fx={self.K[0, 0]:.1f}, fy={self.K[1, 1]:.1f}, cx={self.K[0, 2]:.1f}, "
                f"cy={self.K[1, 2]:.1f} px, dist={np.round(self.dist, 4).tolist()}, rms={self.rms:.3f} px, "
                f"table {table})")

    def undistort(self, image):
        """The image as an ideal pinhole camera with the same K would see it (``cv2.undistort``)."""
        import cv2

        return cv2.undistort(as_bgr(image, allow_black=True), self.K, self.dist)

    def undistort_points(self, uv):
        """Distorted pixels (..., 2) -> ideal pixels (..., 2) (same K, no distortion)."""
        m = CameraModel(self.K, self.dist, self.size)
        xn = m.undistort_normalised(uv)
        return xn @ self.K[:2, :2].T + self.K[:2, 2]

    def set_table(self, image, squares=(10, 10), square_size=0.010, board_center=(0.0, 0.095), board_angle=0.0):
        """Fix the table frame from one view of the board lying on the table at ``board_center`` (m).

        Returns self. After this, :meth:`pixel_to_table` and :meth:`table_to_pixel` work.
        """
        import cv2

        G = find_board(image, squares)
        obj = board_points(G.shape[:2], square_size).reshape(-1, 3)
        c, s = np.cos(board_angle), np.sin(board_angle)
        Rb = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        world = obj @ Rb.T + [board_center[0], board_center[1], 0.0]
        ok, rvec, tvec = cv2.solvePnP(world.astype(np.float64), G.reshape(-1, 1, 2), self.K, self.dist,
                                      flags=cv2.SOLVEPNP_ITERATIVE)
        if not ok:
            raise CalibrationError("solvePnP could not find the board's pose on the table")
        self.R = cv2.Rodrigues(rvec)[0]
        self.t = tvec.reshape(3)
        return self

    def camera_model(self):
        """A :class:`CameraModel` with these intrinsics and the table pose (identity pose if not set)."""
        return CameraModel(self.K, self.dist, self.size, self.R, self.t)

    def _need_table(self):
        if self.R is None:
            raise CalibrationError("the table pose is not set; call set_table(image_of_board_on_table) first")

    def pixel_to_table(self, uv, z=0.0):
        """Pixels (..., 2) -> table (..., 2) metres on the plane at height ``z`` m (lens distortion removed)."""
        self._need_table()
        return self.camera_model().pixel_to_plane(uv, z)[..., :2]

    def table_to_pixel(self, xy, z=0.0):
        """Table (..., 2) metres at height ``z`` -> pixels (..., 2), distortion included."""
        self._need_table()
        xy = as_points(xy, "xy")
        return self.camera_model().project(np.concatenate([xy, np.full(xy.shape[:-1] + (1,), float(z))], -1))

    def homography(self, z=0.0):
        """3x3 H: table (x, y, 1) metres at height z -> undistorted pixels (homogeneous)."""
        self._need_table()
        return self.camera_model().plane_homography(z)

    def to_dict(self):
        d = {"kind": "camera", "K": self.K.tolist(), "dist": self.dist.tolist(), "size": list(self.size),
             "rms": self.rms}
        if self.R is not None:
            d["R"], d["t"] = self.R.tolist(), self.t.tolist()
        return d


def calibrate_camera(images, squares=(10, 10), square_size=0.010, flags=None, skip_missing=True):
    """Full calibration from several board views (``cv2.calibrateCamera``).

    Parameters
    ----------
    images : sequence of BGR uint8 images
        At least 3 views of the board from different angles.
    flags : int, optional
        calibrateCamera flags; default ``cv2.CALIB_FIX_K3`` (k3 over-fits unless the board reaches the corners).
    skip_missing : bool
        Skip views where the board is not found (at least 3 must remain);
        otherwise raise the view's :class:`CalibrationError`.

    Returns
    -------
    CameraCalibration, with ``.used`` the indices of the views used.
    """
    import cv2

    images = list(images)
    if not images:
        raise InputError("calibrate_camera needs a list of images; got none")
    obj_pts, img_pts, used, errors = [], [], [], []
    size = None
    for k, img in enumerate(images):
        as_bgr(img, f"images[{k}]")
        sz = (img.shape[1], img.shape[0])
        if size is None:
            size = sz
        elif sz != size:
            raise InputError(f"images[{k}] is {sz[0]}x{sz[1]} px; the first image is {size[0]}x{size[1]}")
        try:
            G = find_board(img, squares)
        except CalibrationError as exc:
            if not skip_missing:
                raise CalibrationError(f"images[{k}]: {exc}") from exc
            errors.append(f"images[{k}]")
            continue
        obj_pts.append(board_points(G.shape[:2], square_size).reshape(-1, 1, 3).astype(np.float32))
        img_pts.append(G.reshape(-1, 1, 2).astype(np.float32))
        used.append(k)
    if len(used) < 3:
        raise CalibrationError(f"need the board in at least 3 views; found it in {len(used)} of {len(images)} "
                               f"(missing: {', '.join(errors) or 'none'})")
    flags = cv2.CALIB_FIX_K3 if flags is None else flags
    rms, K, dist, rvecs, tvecs = cv2.calibrateCamera(obj_pts, img_pts, size, None, None, flags=flags)
    per_view = []
    for o, i, r, t in zip(obj_pts, img_pts, rvecs, tvecs):
        p, _ = cv2.projectPoints(o, r, t, K, dist)
        per_view.append(np.sqrt(np.mean(np.sum((p - i) ** 2, axis=-1))))
    cal = CameraCalibration(K, dist.reshape(-1)[:5], size, rms, per_view=per_view)
    cal.used = used
    cal.views = [(cv2.Rodrigues(r)[0], t.reshape(3)) for r, t in zip(rvecs, tvecs)]
    return cal


def save_calibration(calibration, path):
    """Write a :class:`ScaleCalibration` or :class:`CameraCalibration` as versioned JSON."""
    if not hasattr(calibration, "to_dict"):
        raise InputError(f"cannot save a {type(calibration).__name__}; expected a labkit calibration")
    d = {"format": "labkit.vision.calibration", "version": FORMAT_VERSION, **calibration.to_dict()}
    Path(path).write_text(json.dumps(d, indent=2))
    return Path(path)


def load_calibration(path):
    """Read a calibration written by :func:`save_calibration`; refuses other files and newer versions."""
    try:
        d = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise CalibrationError(f"cannot read calibration {path}: {exc}") from exc
    if not isinstance(d, dict) or d.get("format") != "labkit.vision.calibration":
        raise CalibrationError(f"{path} is not a labkit calibration file (no 'format': 'labkit.vision.calibration')")
    if int(d.get("version", 0)) > FORMAT_VERSION or int(d.get("version", 0)) < 1:
        raise CalibrationError(f"{path} has calibration format version {d.get('version')}; "
                               f"this labkit reads versions 1-{FORMAT_VERSION}")
    try:
        if d["kind"] == "scale":
            return ScaleCalibration(d["scale"], d["v_x"], d["v_y"], d["t_y"], d.get("t_x", 0.0))
        if d["kind"] == "camera":
            return CameraCalibration(d["K"], d["dist"], d["size"], d.get("rms", float("nan")), d.get("R"), d.get("t"))
    except (KeyError, TypeError, ValueError) as exc:
        raise CalibrationError(f"{path}: incomplete calibration ({exc})") from exc
    raise CalibrationError(f"{path}: unknown calibration kind {d.get('kind')!r}")
