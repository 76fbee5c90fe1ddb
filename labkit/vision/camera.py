"""A pinhole camera with OpenCV's lens-distortion model and a pose above the table.

World frame = the robot's table frame: x, y on the table (metres), z up. The
camera maps a world point X_w to camera coordinates X_c = R X_w + t (OpenCV
convention: x_c right, y_c down in the image, z_c along the optical axis), then
to pixels with the intrinsics K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] and the
distortion coefficients (k1, k2, p1, p2, k3) of ``cv2.projectPoints``.
Pixels: u right, v down, the centre of the top-left pixel at (0, 0).
"""

import math

import cv2
import numpy as np

from labkit._checks import as_points
from labkit.errors import InputError
from labkit.printing import rounded

__all__ = ["CameraModel", "scara_camera", "metres_per_pixel"]

# [ParallelScara] (§3.1.4, Fig 8): 0.241 mm/px, image x = robot x, image y = -robot y,
# board centre (x = 0, y = t_y = 95 mm) seen at pixel (340, 212)
PAPER_SCALE = 0.241e-3
PAPER_CENTRE_PIXEL = (340.0, 212.0)
PAPER_BOARD_CENTRE = (0.0, 0.095)


class CameraModel:
    """Intrinsics, distortion and pose of one camera (the module docstring's conventions).

    Parameters
    ----------
    K : array_like, shape (3, 3)
        Camera matrix, px.
    dist : array_like, shape (5,), optional
        (k1, k2, p1, p2, k3); zeros by default.
    size : (width, height)
        Image size, px.
    R, t : array_like, shapes (3, 3) and (3,), optional
        World-to-camera rotation (proper) and translation (m): ``X_c = R X_w + t``; identity and zero by default.

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.vision import CameraModel
    >>> cam = CameraModel.look_down([0.0, 0.1, 0.5], f=800.0)   # 0.5 m above (0, 0.1), 640 x 480 px
    >>> rounded(cam.project([[0.0, 0.1, 0.0], [0.05, 0.1, 0.0]]), 2)   # 5 cm along x is 80 px along u
    array([[319.5, 239.5],
           [399.5, 239.5]])
    """

    def __init__(self, K, dist=None, size=(640, 480), R=None, t=None):
        self.K = np.array(K, dtype=float).reshape(3, 3)
        self.dist = np.zeros(5) if dist is None else np.array(dist, dtype=float).reshape(-1)
        if self.dist.size < 5:
            self.dist = np.concatenate([self.dist, np.zeros(5 - self.dist.size)])
        self.size = (int(size[0]), int(size[1]))
        self.R = np.eye(3) if R is None else np.array(R, dtype=float).reshape(3, 3)
        self.t = np.zeros(3) if t is None else np.array(t, dtype=float).reshape(3)
        if not np.allclose(self.R @ self.R.T, np.eye(3), atol=1e-9) or np.linalg.det(self.R) < 0:
            raise InputError("R must be a proper rotation matrix (orthonormal, det +1)")

    # -- construction ---------------------------------------------------------
    @classmethod
    def look_down(cls, position, f=800.0, size=(640, 480), principal=None, dist=None, yaw=0.0, tilt=(0.0, 0.0)):
        """A camera with its optical centre at ``position`` (3,) m looking straight down; f in px.

        With ``yaw`` and ``tilt`` zero, u runs along world +x and v along world -y (as in [ParallelScara]
        Fig 8b); ``yaw`` turns about the optical axis, ``tilt`` about the camera's x and y axes (rad).
        ``principal`` defaults to the image centre, ``dist`` to none.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import CameraModel
        >>> cam = CameraModel.look_down([0.0, 0.0, 0.4], f=800.0)
        >>> np.round(cam.project([0.0, 0.0, 0.0]), 2), round(cam.scale_at(0.0) * 1e3, 3)   # centre; 0.4 m / 800 px, mm
        (array([319.5, 239.5]), 0.5)
        """
        from scipy.spatial.transform import Rotation  # lazy: scipy.spatial (0.5 s, 40 MB)

        w, h = int(size[0]), int(size[1])
        cx, cy = ((w - 1) / 2, (h - 1) / 2) if principal is None else principal
        K = [[f, 0, cx], [0, f, cy], [0, 0, 1]]
        R0 = np.diag([1.0, -1.0, -1.0])                       # world -> camera, looking down
        Rt = Rotation.from_euler("xyz", [tilt[0], tilt[1], yaw]).as_matrix()
        R = Rt @ R0
        C = np.asarray(position, dtype=float).reshape(3)
        return cls(K, dist, size, R, -R @ C)

    @classmethod
    def look_at(cls, position, target, f=800.0, size=(640, 480), dist=None, roll=0.0):
        """A camera at ``position`` (3,) m seeing ``target`` (3,) m at the image centre, image "up" as near world +y
        as it goes.

        ``f``, ``size``, ``dist`` as :meth:`look_down`; ``roll`` (rad) turns about the optical axis.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import CameraModel
        >>> cam = CameraModel.look_at([0.2, 0.0, 0.3], [0.0, 0.1, 0.0])   # an oblique view
        >>> np.round(cam.project([0.0, 0.1, 0.0]), 2)
        array([319.5, 239.5])
        """
        C = np.asarray(position, dtype=float).reshape(3)
        z = np.asarray(target, dtype=float).reshape(3) - C
        if np.linalg.norm(z) < 1e-9:
            raise InputError("position and target coincide")
        z /= np.linalg.norm(z)
        down = np.array([0.0, -1.0, 0.0])             # image v along world -y ([ParallelScara]'s view)
        x = np.cross(down, z)
        if np.linalg.norm(x) < 1e-9:
            x = np.array([1.0, 0.0, 0.0])
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        R = np.vstack([x, y, z])                      # rows: camera axes in world coordinates
        cr, sr = np.cos(roll), np.sin(roll)
        R = np.array([[cr, sr, 0], [-sr, cr, 0], [0, 0, 1]]) @ R
        w, h = int(size[0]), int(size[1])
        K = [[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]]
        return cls(K, dist, size, R, -R @ C)

    def with_pose(self, R, t):
        """The same intrinsics and distortion at the world-to-camera pose ``R`` (3, 3), ``t`` (3,) m.

        Examples
        --------
        >>> from labkit.vision import scara_camera
        >>> cam = scara_camera()
        >>> moved = cam.with_pose(cam.R, cam.t + [0.0, 0.0, 0.1])   # 10 cm farther from the table
        >>> round(float(moved.centre[2] - cam.centre[2]), 3)
        0.1
        """
        return CameraModel(self.K, self.dist, self.size, R, t)

    def copy(self):
        """An independent copy (its arrays are not shared with this camera)."""
        return CameraModel(self.K, self.dist, self.size, self.R, self.t)

    def __repr__(self):
        return (f"CameraModel(f=({self.K[0, 0]:.1f}, {self.K[1, 1]:.1f}) px, size={self.size}, "
                f"centre={rounded(self.centre, 4).tolist()} m, dist={rounded(self.dist, 4).tolist()})")

    @property
    def centre(self):
        """Optical centre in world coordinates (3,), metres."""
        return -self.R.T @ self.t

    @property
    def world_from_camera(self):
        """The camera's pose in the world (4, 4), ``[R^T | centre]``: the inverse of ``R``, ``t``, as a 3-D view
        draws it.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit import rounded
        >>> from labkit.vision import CameraModel
        >>> T = CameraModel.look_down((0.0, 0.1, 0.5)).world_from_camera
        >>> rounded(T[:3, 3], 3).tolist(), bool(np.allclose(T[:3, :3] @ [0, 0, 1], [0, 0, -1]))   # looks down
        ([0.0, 0.1, 0.5], True)
        """
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = self.R.T, self.centre
        return T

    # -- projection -------------------------------------------------------------
    def distort(self, xn):
        """OpenCV's lens distortion (k1, k2, p1, p2, k3) applied to ideal normalised coordinates (..., 2).

        Examples
        --------
        >>> import numpy as np
        >>> from labkit import rounded
        >>> from labkit.vision import CameraModel
        >>> cam = CameraModel(np.eye(3), dist=[-0.25, 0.1, 0, 0, 0])
        >>> rounded(cam.distort(np.array([0.0, 0.5])), 5)    # barrel: r 0.5 -> 0.5 (1 - 0.25 r^2 + 0.1 r^4)
        array([0.     , 0.47188])
        """
        k1, k2, p1, p2, k3 = self.dist[:5]
        x, y = xn[..., 0], xn[..., 1]
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        return np.stack([xd, yd], axis=-1)

    def project(self, X):
        """Pixels (..., 2) that see world points (..., 3) m, distortion included (as ``cv2.projectPoints``).

        A point behind the camera raises :class:`~labkit.errors.InputError`.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import scara_camera
        >>> np.round(scara_camera().project([[0.0, 0.095, 0.0], [0.01, 0.095, 0.0]]), 1)   # 1 cm is about 41 px
        array([[340. , 212. ],
               [381.4, 212. ]])
        """
        X = as_points(X, "X", 3)
        Xc = X @ self.R.T + self.t
        if (Xc[..., 2] <= 1e-9).any():
            raise InputError("a point lies behind the camera (z_c <= 0); it cannot be projected")
        xn = Xc[..., :2] / Xc[..., 2:3]
        xd = self.distort(xn)
        u = self.K[0, 0] * xd[..., 0] + self.K[0, 1] * xd[..., 1] + self.K[0, 2]
        v = self.K[1, 1] * xd[..., 1] + self.K[1, 2]
        return np.stack([u, v], axis=-1)

    def undistort_normalised(self, uv):
        """Ideal normalised coordinates (..., 2) of pixels, distortion and K removed (``cv2.undistortPoints``).

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import scara_camera
        >>> cam = scara_camera()
        >>> xd = cam.distort(cam.undistort_normalised([[600.0, 400.0]]))
        >>> np.round(xd @ cam.K[:2, :2].T + cam.K[:2, 2], 4)   # distort + K: back to the pixel
        array([[600., 400.]])
        """
        uv = as_points(uv, "uv", 2)
        pts = uv.reshape(-1, 1, 2).astype(np.float64)
        crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-12)
        try:
            xn = cv2.undistortPointsIter(pts, self.K, self.dist, None, None, crit)
        except AttributeError:  # pragma: no cover - older OpenCV
            xn = cv2.undistortPoints(pts, self.K, self.dist)
        return xn.reshape(uv.shape)

    def backproject(self, uv, z=0.0):
        """World points (..., 3) m where the rays through pixels (..., 2) meet the plane Z = ``z`` m (one or one per
        pixel).

        Distortion is removed first, so this inverts :meth:`project` on that plane; a ray that misses the
        plane in front of the camera raises :class:`~labkit.errors.InputError`.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit import rounded
        >>> from labkit.vision import scara_camera
        >>> cam = scara_camera()
        >>> X = np.array([[0.01, 0.10, 0.0], [-0.02, 0.08, 0.03]])   # metres
        >>> rounded(cam.backproject(cam.project(X), z=X[:, 2]), 6)
        array([[ 0.01,  0.1 ,  0.  ],
               [-0.02,  0.08,  0.03]])
        """
        xn = self.undistort_normalised(uv)
        d_c = np.concatenate([xn, np.ones(xn.shape[:-1] + (1,))], axis=-1)
        d_w = d_c @ self.R                      # R^T d_c for each row
        C = self.centre
        with np.errstate(divide="ignore"):
            s = (z - C[2]) / d_w[..., 2]
        if (~np.isfinite(s)).any() or (s <= 0).any():
            raise InputError(f"some pixel rays do not meet the plane z = {z} m in front of the camera")
        return C + s[..., None] * d_w

    def pixel_to_table(self, uv, z=0.0):
        """The (x, y) m of :meth:`backproject`; :meth:`table_to_pixel` is the inverse.

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.vision import scara_camera
        >>> rounded(scara_camera().pixel_to_table([340.0, 212.0]) * 1e3, 2)   # [ParallelScara]'s board centre, mm
        array([ 0., 95.])
        """
        return self.backproject(uv, z)[..., :2]

    def table_to_pixel(self, xy, z=0.0):
        """Pixels (..., 2) that see table points ``xy`` (..., 2) m at height ``z`` m, distortion included.

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.vision import scara_camera
        >>> cam = scara_camera()
        >>> rounded(cam.table_to_pixel(cam.pixel_to_table([[100.0, 50.0]])), 3)
        array([[100.,  50.]])
        """
        xy = as_points(xy, "xy", 2)
        return self.project(np.concatenate([xy, np.full(xy.shape[:-1] + (1,), float(z))], -1))

    def plane_homography(self, z=0.0):
        """Homography H (3, 3), H[2, 2] = 1, from the plane Z = ``z`` m to ideal pixels: (u, v, 1) ~ H (x, y, 1).

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.vision import CameraModel
        >>> cam = CameraModel.look_down([0.0, 0.0, 0.4], f=800.0)   # no distortion: ideal = real pixels
        >>> h = cam.plane_homography(0.0) @ [0.05, 0.02, 1.0]
        >>> np.round(h[:2] / h[2], 2), np.round(cam.project([0.05, 0.02, 0.0]), 2)
        (array([419.5, 199.5]), array([419.5, 199.5]))
        """
        M = self.K @ np.column_stack([self.R[:, 0], self.R[:, 1], self.R[:, 2] * z + self.t])
        return M / M[2, 2]

    def scale_at(self, z=0.0):
        """Metres per pixel along u at the image centre, on the plane Z = ``z`` m.

        Examples
        --------
        >>> from labkit.vision import scara_camera
        >>> print(f"{scara_camera().scale_at(0.0) * 1e3:.3f} mm/px")   # [ParallelScara] section 3.1.4: 0.241 mm/px
        0.241 mm/px
        """
        c = np.array([[(self.size[0] - 1) / 2, (self.size[1] - 1) / 2]])
        P = self.backproject(np.vstack([c, c + [1, 0]]), z)
        return float(np.linalg.norm(P[1] - P[0]))


def scara_camera(f=800.0, dist=(-0.25, 0.10, 0.0, 0.0, 0.0), size=(640, 480), yaw=0.0, tilt=(0.0, 0.0),
                 height=None):
    """The camera above [ParallelScara]'s worktable: 0.241 mm/px, the board centre (0, 95 mm) at pixel (340, 212).

    As the paper's (§3.1.4, Fig 8), u runs along robot +x and v along robot -y. The lens height
    follows from ``f`` (px): f x 0.241 mm. The default barrel distortion makes eq 4's scale
    calibration err by up to about 1 mm at the board's corners.

    Parameters
    ----------
    f : float
        Focal length, px.
    dist : array_like, shape (5,)
        Distortion (k1, k2, p1, p2, k3).
    size, yaw, tilt
        As :meth:`CameraModel.look_down`.
    height : float, optional
        Lens height above the table, m; default ``f`` x 0.241 mm. Another height (a camera mounted
        higher or lower) changes the scale to ``height / f`` per pixel; the board centre stays at
        pixel (340, 212).

    Returns
    -------
    CameraModel

    Examples
    --------
    >>> from labkit.vision import scara_camera
    >>> print(f"{scara_camera().centre[2] * 1e3:.1f} mm above the table")
    192.8 mm above the table
    >>> from labkit.vision import metres_per_pixel
    >>> high = scara_camera(height=0.2323)                  # 1/0.83 of the paper's height
    >>> print(f"{metres_per_pixel(high.pixel_to_table, [340.0, 212.0])[0] * 1e3:.3f} mm/px")
    0.291 mm/px
    """
    w, h = size
    cx, cy = (w - 1) / 2, (h - 1) / 2
    given = height
    try:
        height = f * PAPER_SCALE if height is None else float(height)
    except (TypeError, ValueError):
        height = math.nan
    if not (np.isfinite(height) and height > 0):
        raise InputError(f"height must be a positive number of metres (the lens above the table); got {given!r}")
    scale = height / f
    du, dv = PAPER_CENTRE_PIXEL[0] - cx, PAPER_CENTRE_PIXEL[1] - cy
    pos = (PAPER_BOARD_CENTRE[0] - du * scale, PAPER_BOARD_CENTRE[1] + dv * scale, height)
    return CameraModel.look_down(pos, f=f, size=size, dist=dist, yaw=yaw, tilt=tilt)


def metres_per_pixel(pixel_to_table, uv, step=1.0):
    """The table's metres per pixel around pixels ``uv``: the square root of the Jacobian's determinant.

    Any pixel -> table map works (a :class:`CameraModel`'s ``pixel_to_table``, lab 05's scale
    calibration): the local scale is measured on it by central differences, so lens distortion
    (larger towards the corners) and a camera mounted at another height are seen as they are.

    Parameters
    ----------
    pixel_to_table : callable
        Pixels (N, 2) -> table (x, y) (N, 2) m.
    uv : array_like, shape (N, 2) or (2,)
        Pixels (u, v).
    step : float
        Half the difference step, px.

    Returns
    -------
    ndarray, shape (N,)
        Metres per pixel (the side of the table square one pixel sees).

    Examples
    --------
    >>> from labkit.vision import metres_per_pixel, scara_camera
    >>> cam = scara_camera()            # the board centre, then a corner (barrel distortion: the table looks smaller)
    >>> [f"{r * 1e3:.4f}" for r in metres_per_pixel(cam.pixel_to_table, [[340.0, 212.0], [20.0, 20.0]])]
    ['0.2412', '0.2691']
    """
    uv = np.asarray(as_points(uv, "uv", 2), float).reshape(-1, 2)
    h = float(step)
    if not (np.isfinite(h) and h > 0):
        raise InputError(f"step must be a positive number of pixels; got {step!r}")
    du, dv = np.array([h, 0.0]), np.array([0.0, h])
    f = lambda p: np.asarray(pixel_to_table(p), float).reshape(-1, 2)  # noqa: E731
    ju = (f(uv + du) - f(uv - du)) / (2 * h)
    jv = (f(uv + dv) - f(uv - dv)) / (2 * h)
    det = np.abs(ju[:, 0] * jv[:, 1] - ju[:, 1] * jv[:, 0])
    if not np.all(np.isfinite(det) & (det > 0)):
        raise InputError("pixel_to_table must map neighbouring pixels to distinct finite table points")
    return np.sqrt(det)
