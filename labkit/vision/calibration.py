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

import cv2
import numpy as np

from labkit._checks import as_bgr, as_points, positive
from labkit.errors import CalibrationError, InputError
from labkit.printing import rounded
from labkit.vision.board import board_points, find_board
from labkit.vision.camera import CameraModel

__all__ = ["ScaleCalibration", "CameraCalibration", "calibrate_camera", "save_calibration", "load_calibration",
           "FORMAT_VERSION"]

FORMAT_VERSION = 1


class ScaleCalibration:
    """[ParallelScara]'s eq 4, pixel (x_im, y_im) -> table (x, y) m: x = s_c x_im - v_x + t_x, y = -s_c y_im + v_y +
    t_y.

    Usually made by :meth:`from_checkerboard` or :meth:`from_corners`.

    Parameters
    ----------
    scale : float
        s_c, metres per pixel (the paper: 0.241 mm/px).
    v_x, v_y : float
        s_c times the pixel column / row of the board centre, m (paper: s_c 340, s_c 212).
    t_y, t_x : float
        Table y and x of the board centre, m (paper: 95 mm, 0).
    corners_px, corners_table : array_like, shape (N, 2), optional
        The detected corners (px) and their true table positions (m), kept for :meth:`errors`.

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.vision import ScaleCalibration
    >>> s = 0.241e-3                                   # the paper's numbers, §3.1.4
    >>> sc = ScaleCalibration(s, v_x=s * 340, v_y=s * 212, t_y=0.095)
    >>> rounded(sc.pixel_to_table([[340, 212], [440, 112]]) * 1e3, 2)   # mm; image y runs along -y
    array([[  0. ,  95. ],
           [ 24.1, 119.1]])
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
    def from_corners(cls, corners_px, corners_table):
        """Eq 4 fitted by least squares to corners (N, 2) px and their table positions (N, 2) m, N >= 2.

        Solves x_i = s u_i + a, y_i = -s v_i + b for (s, a, b); the board centre (t_x, t_y) is the mean
        of the table corners, v_x = t_x - a and v_y = b - t_y.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import ScaleCalibration
        >>> uv = np.array([[319.25, 191.25], [360.75, 191.25], [319.25, 232.75], [360.75, 232.75]])  # px
        >>> xy = np.array([[-0.005, 0.1], [0.005, 0.1], [-0.005, 0.09], [0.005, 0.09]])           # m
        >>> sc = ScaleCalibration.from_corners(uv, xy)
        >>> print(f"{sc.scale * 1e3:.3f} mm/px, board centre at pixel {np.round(sc.centre_pixel, 3)}")
        0.241 mm/px, board centre at pixel [340. 212.]
        """
        uv = as_points(corners_px, "corners_px", 2).reshape(-1, 2)
        xy = as_points(corners_table, "corners_table", 2).reshape(-1, 2)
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
        """Eq 4 fitted to the corners of a checkerboard lying square to the image (eq 4 has no rotation) at
        ``board_center`` m.

        The defaults are the paper's board: 10 x 10 squares of 10 mm centred on (0, 95 mm).

        Examples
        --------
        >>> from labkit.vision import ScaleCalibration, calibration_scene, scara_camera
        >>> image, truth = calibration_scene().render(scara_camera(), supersample=1)
        >>> sc = ScaleCalibration.from_checkerboard(image)
        >>> print(f"s_c = {sc.scale * 1e3:.2f} mm/px, Fig 9 max error {sc.max_error * 1e3:.1f} mm")
        s_c = 0.24 mm/px, Fig 9 max error 0.9 mm
        """
        square_size = positive(square_size, "square_size", "m")
        G = find_board(image, squares)
        B = board_points(G.shape[:2], square_size)[..., :2] + np.asarray(board_center, float)
        return cls.from_corners(G.reshape(-1, 2), B.reshape(-1, 2))

    def pixel_to_table(self, uv):
        """Eq 4: table (x, y) (..., 2) m seen at pixels (..., 2) (x_im right, y_im down)."""
        uv = as_points(uv, "uv", 2)
        x = self.scale * uv[..., 0] - self.v_x + self.t_x
        y = -self.scale * uv[..., 1] + self.v_y + self.t_y
        return np.stack([x, y], axis=-1)

    def table_to_pixel(self, xy):
        """The inverse of eq 4: pixels (..., 2) that see table points (..., 2) m.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import ScaleCalibration
        >>> sc = ScaleCalibration(0.241e-3, v_x=0.241e-3 * 340, v_y=0.241e-3 * 212, t_y=0.095)
        >>> np.round(sc.table_to_pixel(sc.pixel_to_table([[10.0, 20.0]])), 6)   # a round trip
        array([[10., 20.]])
        """
        xy = as_points(xy, "xy", 2)
        u = (xy[..., 0] + self.v_x - self.t_x) / self.scale
        v = (self.v_y + self.t_y - xy[..., 1]) / self.scale
        return np.stack([u, v], axis=-1)

    @property
    def centre_pixel(self):
        """Pixel of the board centre, (v_x / s_c, v_y / s_c) (the paper's (340, 212))."""
        return np.array([self.v_x / self.scale, self.v_y / self.scale])

    def errors(self):
        """Fig 9: distances (N,) m between eq 4's prediction for each fitted corner and its true position.

        A calibration that holds no corners (loaded from a file) raises :class:`~labkit.errors.CalibrationError`.

        Examples
        --------
        >>> from labkit.vision import ScaleCalibration, calibration_scene, scara_camera
        >>> image, _ = calibration_scene().render(scara_camera(), supersample=1)   # a lens with barrel distortion
        >>> e = ScaleCalibration.from_checkerboard(image).errors()
        >>> print(e.shape, f"mean {e.mean() * 1e3:.2f} mm, max {e.max() * 1e3:.2f} mm")   # largest at the corners
        (81,) mean 0.19 mm, max 0.90 mm
        """
        if self.corners_px is None:
            raise CalibrationError("this calibration holds no corners to evaluate")
        return np.linalg.norm(self.pixel_to_table(self.corners_px) - self.corners_table, axis=-1)

    @property
    def max_error(self):
        """Largest Fig 9 error, metres (the paper reports 0.9 mm)."""
        return float(self.errors().max())

    def to_dict(self):
        """The parameters as a JSON-ready dict (what :func:`save_calibration` writes)."""
        return {"kind": "scale", "scale": self.scale, "v_x": self.v_x, "v_y": self.v_y, "t_x": self.t_x,
                "t_y": self.t_y}


class CameraCalibration:
    """A full camera calibration: intrinsics, distortion and, once :meth:`set_table` ran, the table's pose.

    Usually made by :func:`calibrate_camera`. With the table set, :meth:`pixel_to_table` and
    :meth:`table_to_pixel` map pixels and the table (distortion included) on any plane z.

    Parameters
    ----------
    K : array_like, shape (3, 3)
        Camera matrix, px.
    dist : array_like, shape (5,)
        Distortion (k1, k2, p1, p2, k3).
    size : (width, height)
        Image size, px.
    rms : float
        ``cv2.calibrateCamera``'s RMS reprojection error, px (NaN if unknown).
    R, t : array_like, shapes (3, 3) and (3,), optional
        Table-to-camera pose (X_c = R X_table + t, m); None until the table is set.
    per_view : array_like, shape (n_views,), optional
        RMS reprojection error of each calibration view, px.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import CameraCalibration, scara_camera
    >>> cam = scara_camera()                      # a known camera, as if calibrated perfectly
    >>> cal = CameraCalibration(cam.K, cam.dist, cam.size, R=cam.R, t=cam.t)
    >>> uv = cam.project([0.01, 0.1, 0.03])             # a marker 30 mm above the table
    >>> np.round(cal.pixel_to_table(uv, z=0.03), 6), np.round(cal.pixel_to_table(uv), 4)   # at its height; on the table
    (array([0.01, 0.1 ]), array([0.0128, 0.1021]))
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
                f"cy={self.K[1, 2]:.1f} px, dist={rounded(self.dist, 4).tolist()}, rms={self.rms:.3f} px, "
                f"table {table})")

    def undistort(self, image):
        """The BGR image (H, W, 3) as an ideal pinhole camera with the same K sees it (``cv2.undistort``): straight
        lines come out straight.

        Examples
        --------
        >>> from labkit.vision import CameraCalibration, calibration_scene, scara_camera
        >>> cam = scara_camera()
        >>> image, _ = calibration_scene().render(cam, supersample=1)
        >>> CameraCalibration(cam.K, cam.dist, cam.size).undistort(image).shape
        (480, 640, 3)
        """
        return cv2.undistort(as_bgr(image, allow_black=True), self.K, self.dist)

    def undistort_points(self, uv):
        """Where an ideal camera with the same K sees this camera's pixels (..., 2).

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import CameraCalibration, scara_camera
        >>> cam = scara_camera()                      # barrel distortion pulls the image corners inwards
        >>> np.round(CameraCalibration(cam.K, cam.dist, cam.size).undistort_points([[319.5, 239.5], [0.0, 0.0]]), 1)
        array([[319.5, 239.5],
               [-21.4, -16.1]])
        """
        m = CameraModel(self.K, self.dist, self.size)
        xn = m.undistort_normalised(uv)
        return xn @ self.K[:2, :2].T + self.K[:2, 2]

    def set_table(self, image, squares=(10, 10), square_size=0.010, board_center=(0.0, 0.095), board_angle=0.0):
        """Fix the table frame from one view of the board lying on the table (``cv2.solvePnP``); returns self.

        The board's parameters are :meth:`ScaleCalibration.from_checkerboard`'s, ``board_angle`` its turn
        about the vertical (rad). A board not found or not solved raises :class:`~labkit.errors.CalibrationError`.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import CameraCalibration, calibration_scene, scara_camera
        >>> cam = scara_camera()
        >>> image, truth = calibration_scene().render(cam, supersample=1)
        >>> cal = CameraCalibration(cam.K, cam.dist, cam.size).set_table(image)
        >>> err = cal.pixel_to_table(truth.board["pixel"]) - truth.board["world"][:, :2]
        >>> print(f"max error {np.abs(err).max() * 1e3:.2f} mm")   # eq 4 on the same image: 0.9 mm
        max error 0.15 mm
        """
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
        """A :class:`CameraModel` with these intrinsics at the table pose (identity if not set): world frame = table
        frame."""
        return CameraModel(self.K, self.dist, self.size, self.R, self.t)

    def _need_table(self):
        if self.R is None:
            raise CalibrationError("the table pose is not set; call set_table(image_of_board_on_table) first")

    def pixel_to_table(self, uv, z=0.0):
        """:meth:`CameraModel.pixel_to_table` of :meth:`camera_model`, once the table is set (the class's example)."""
        self._need_table()
        return self.camera_model().pixel_to_table(uv, z)

    def table_to_pixel(self, xy, z=0.0):
        """:meth:`CameraModel.table_to_pixel` of :meth:`camera_model`, once the table is set.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import CameraCalibration, scara_camera
        >>> cam = scara_camera()
        >>> cal = CameraCalibration(cam.K, cam.dist, cam.size, R=cam.R, t=cam.t)
        >>> np.round(cal.table_to_pixel([0.0, 0.095]), 1)      # the board centre ([ParallelScara] Fig 8)
        array([340., 212.])
        """
        self._need_table()
        return self.camera_model().table_to_pixel(xy, z)

    def homography(self, z=0.0):
        """Homography (3, 3) from the table plane at height ``z`` m to ideal pixels (:meth:`undistort_points`), once
        the table is set.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import CameraCalibration, scara_camera
        >>> cam = scara_camera()
        >>> cal = CameraCalibration(cam.K, cam.dist, cam.size, R=cam.R, t=cam.t)
        >>> h = cal.homography() @ [0.04, 0.05, 1.0]
        >>> bool(np.allclose(h[:2] / h[2], cal.undistort_points(cal.table_to_pixel([0.04, 0.05])), atol=1e-6))
        True
        """
        self._need_table()
        return self.camera_model().plane_homography(z)

    def to_dict(self):
        """The parameters as a JSON-ready dict (what :func:`save_calibration` writes)."""
        d = {"kind": "camera", "K": self.K.tolist(), "dist": self.dist.tolist(), "size": list(self.size),
             "rms": self.rms}
        if self.R is not None:
            d["R"], d["t"] = self.R.tolist(), self.t.tolist()
        return d


def calibrate_camera(images, squares=(10, 10), square_size=0.010, flags=None, skip_missing=True):
    """Full calibration from several board views of one size (``cv2.calibrateCamera``).

    Parameters
    ----------
    images : sequence of BGR uint8 images
        At least 3 views of the board from different angles.
    squares, square_size
        The board, as :meth:`ScaleCalibration.from_checkerboard`.
    flags : int, optional
        calibrateCamera flags; default ``cv2.CALIB_FIX_K3`` (k3 over-fits unless the board reaches the corners).
    skip_missing : bool
        Skip views where the board is not found (3 must remain); otherwise raise that view's error.

    Returns
    -------
    CameraCalibration
        With ``.used`` the indices of the views used and ``.views`` their board poses (R, t).

    Examples
    --------
    >>> from labkit.vision import calibrate_camera, calibration_scene, calibration_views, scara_camera
    >>> lens = scara_camera(f=400.0, size=(320, 240))     # a small camera keeps the example fast
    >>> images = [calibration_scene().render(v, supersample=1)[0] for v in calibration_views(lens, n=4)]
    >>> cal = calibrate_camera(images)
    >>> print(cal.used, f"rms {cal.rms:.2f} px, fx {cal.K[0, 0]:.0f} px (true 400)")
    [0, 1, 2, 3] rms 0.35 px, fx 403 px (true 400)
    """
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
    """Write a :class:`ScaleCalibration` or :class:`CameraCalibration` as versioned JSON; returns the path.

    Parameters
    ----------
    calibration : ScaleCalibration or CameraCalibration
        What to save.
    path : str or Path
        The JSON file.

    Returns
    -------
    Path

    Examples
    --------
    >>> from labkit.vision import ScaleCalibration, load_calibration, save_calibration
    >>> sc = ScaleCalibration(0.241e-3, v_x=0.082, v_y=0.051, t_y=0.095)
    >>> load_calibration(save_calibration(sc, "scale.json"))
    ScaleCalibration(scale=0.2410 mm/px, v_x=82.00 mm, v_y=51.00 mm, t_y=95.0 mm)
    """
    if not hasattr(calibration, "to_dict"):
        raise InputError(f"cannot save a {type(calibration).__name__}; expected a labkit calibration")
    d = {"format": "labkit.vision.calibration", "version": FORMAT_VERSION, **calibration.to_dict()}
    Path(path).write_text(json.dumps(d, indent=2))
    return Path(path)


def load_calibration(path):
    """A calibration written by :func:`save_calibration`, without the corners or views it was fitted to.

    Other files, newer versions and missing fields raise :class:`~labkit.errors.CalibrationError`.

    Parameters
    ----------
    path : str or Path
        The JSON file.

    Returns
    -------
    ScaleCalibration or CameraCalibration

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import CameraCalibration, load_calibration, save_calibration, scara_camera
    >>> cam = scara_camera()
    >>> back = load_calibration(save_calibration(CameraCalibration(cam.K, cam.dist, cam.size, rms=0.2), "camera.json"))
    >>> bool(np.allclose(back.K, cam.K)), back.rms
    (True, 0.2)
    """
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
