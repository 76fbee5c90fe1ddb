"""A pinhole camera with OpenCV's lens-distortion model and a pose above the table.

World frame = the robot's table frame: x, y on the table (metres), z up. The
camera maps a world point X_w to camera coordinates X_c = R X_w + t (OpenCV
convention: x_c right, y_c down in the image, z_c along the optical axis), then
to pixels with the intrinsics K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] and the
distortion coefficients (k1, k2, p1, p2, k3) of ``cv2.projectPoints``.
Pixels: u right, v down, the centre of the top-left pixel at (0, 0).
"""

import numpy as np

from labkit.errors import InputError
from labkit.vision._checks import as_points

__all__ = ["CameraModel", "scara_camera"]

# [ParallelScara] (§3.1.4, Fig 8): 0.241 mm/px, image x = robot x, image y = -robot y,
# board centre (x = 0, y = t_y = 95 mm) seen at pixel (340, 212)
PAPER_SCALE = 0.241e-3
PAPER_CENTRE_PIXEL = (340.0, 212.0)
PAPER_BOARD_CENTRE = (0.0, 0.095)


class CameraModel:
    """Intrinsics, distortion and pose of one camera.

    Parameters
    ----------
    K : array_like, shape (3, 3)
        Camera matrix in pixels.
    dist : array_like, shape (5,), optional
        (k1, k2, p1, p2, k3), OpenCV's order; zeros by default.
    size : (width, height)
        Image size in pixels.
    R, t : array_like, shapes (3, 3) and (3,)
        World-to-camera rotation and translation (metres): X_c = R X_w + t.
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
        """A camera at ``position`` (x, y, z) m looking straight down at the table.

        The image's u axis runs along world +x and v along world -y (as in [ParallelScara]
        Fig 8b) when ``yaw`` (rad, about the optical axis) and ``tilt`` (rad, about
        the camera's x and y axes) are zero. ``f`` is the focal length in pixels.
        """
        from scipy.spatial.transform import Rotation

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
        """A camera at ``position`` (3,) m aimed at ``target`` (3,) m; image "up" as close to world +y as it goes.

        ``roll`` (rad) turns the camera about its optical axis.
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
        """Same intrinsics and distortion, another pose."""
        return CameraModel(self.K, self.dist, self.size, R, t)

    def copy(self):
        return CameraModel(self.K, self.dist, self.size, self.R, self.t)

    def __repr__(self):
        return (f"CameraModel(f=({self.K[0, 0]:.1f}, {self.K[1, 1]:.1f}) px, size={self.size}, "
                f"centre={np.round(self.centre, 4).tolist()} m, dist={np.round(self.dist, 4).tolist()})")

    @property
    def centre(self):
        """Optical centre in world coordinates (3,), metres."""
        return -self.R.T @ self.t

    # -- projection -------------------------------------------------------------
    def distort(self, xn):
        """Normalised image coordinates (..., 2) -> distorted normalised coordinates (OpenCV's model)."""
        k1, k2, p1, p2, k3 = self.dist[:5]
        x, y = xn[..., 0], xn[..., 1]
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        return np.stack([xd, yd], axis=-1)

    def project(self, X):
        """Pixels (..., 2) of world points ``X`` (..., 3) metres (same as ``cv2.projectPoints``).

        Raises :class:`InputError` for a point behind the camera.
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
        """Pixels (..., 2) -> ideal normalised coordinates (..., 2) (``cv2.undistortPoints``)."""
        import cv2

        uv = as_points(uv, "uv", 2)
        pts = uv.reshape(-1, 1, 2).astype(np.float64)
        crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-12)
        try:
            xn = cv2.undistortPointsIter(pts, self.K, self.dist, None, None, crit)
        except AttributeError:  # pragma: no cover - older OpenCV
            xn = cv2.undistortPoints(pts, self.K, self.dist)
        return xn.reshape(uv.shape)

    def pixel_to_plane(self, uv, z=0.0):
        """World points (..., 3) where the rays through pixels ``uv`` (..., 2) meet the plane Z = ``z`` (m)."""
        xn = self.undistort_normalised(uv)
        d_c = np.concatenate([xn, np.ones(xn.shape[:-1] + (1,))], axis=-1)
        d_w = d_c @ self.R                      # R^T d_c for each row
        C = self.centre
        with np.errstate(divide="ignore"):
            s = (z - C[2]) / d_w[..., 2]
        if (~np.isfinite(s)).any() or (s <= 0).any():
            raise InputError(f"some pixel rays do not meet the plane z = {z} m in front of the camera")
        return C + s[..., None] * d_w

    def plane_homography(self, z=0.0):
        """3x3 homography from plane coordinates (x, y) at height ``z`` to ideal (undistorted) pixels."""
        M = self.K @ np.column_stack([self.R[:, 0], self.R[:, 1], self.R[:, 2] * z + self.t])
        return M / M[2, 2]

    def scale_at(self, z=0.0):
        """Approximate size of one pixel on the plane Z = ``z`` at the image centre, metres."""
        c = np.array([[(self.size[0] - 1) / 2, (self.size[1] - 1) / 2]])
        P = self.pixel_to_plane(np.vstack([c, c + [1, 0]]), z)
        return float(np.linalg.norm(P[1] - P[0]))


def scara_camera(f=800.0, dist=(-0.25, 0.10, 0.0, 0.0, 0.0), size=(640, 480), yaw=0.0, tilt=(0.0, 0.0)):
    """The camera above [ParallelScara]'s worktable.

    Chosen so that, like the paper's (§3.1.4, Fig 8), it sees the table at about
    0.241 mm/px with the board centre (x = 0, y = 95 mm) at pixel (340, 212),
    image u along robot +x and v along robot -y; the default barrel distortion
    makes eq 4's scale calibration err by up to about 1 mm at the board's corners.
    """
    w, h = size
    cx, cy = (w - 1) / 2, (h - 1) / 2
    height = f * PAPER_SCALE
    du, dv = PAPER_CENTRE_PIXEL[0] - cx, PAPER_CENTRE_PIXEL[1] - cy
    pos = (PAPER_BOARD_CENTRE[0] - du * PAPER_SCALE, PAPER_BOARD_CENTRE[1] + dv * PAPER_SCALE, height)
    return CameraModel.look_down(pos, f=f, size=size, dist=dist, yaw=yaw, tilt=tilt)
