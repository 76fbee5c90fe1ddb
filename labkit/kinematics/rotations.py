"""Rotation helpers on top of :class:`scipy.spatial.transform.Rotation`.

Conventions are explicit at every boundary:

- Euler angles: ``seq`` as in scipy — lower case ``"xyz"`` means rotations
  about the *fixed* (extrinsic) axes, upper case ``"XYZ"`` about the moving
  (intrinsic) axes. Angles in radians unless ``degrees=True``.
- Quaternions: ``order="wxyz"`` (scalar first, as in [PandaHandover] §3.3.7 and the
  Franka/ROS-free literature) or ``order="xyzw"`` (scalar last, scipy and ROS).
  The default is ``"wxyz"``; returned quaternions have a non-negative scalar part.
"""

import numpy as np


def _rotation():
    """scipy's Rotation, imported on first use: ``scipy.spatial`` costs ~0.3 s of CPU at import,
    which ``import labkit`` must not pay on a Pi Zero 2W (issue 16)."""
    from scipy.spatial.transform import Rotation  # lazy: scipy.spatial (0.5 s, 40 MB); `import labkit` stays light

    return Rotation

from labkit.errors import InputError

__all__ = [
    "euler_to_quat", "quat_to_euler", "quat_to_matrix", "matrix_to_quat",
    "euler_to_matrix", "matrix_to_euler", "rotvec_from_matrix",
    "rotx", "roty", "rotz", "transl", "make_pose",
]

_ORDERS = ("wxyz", "xyzw")


def _check_order(order):
    if order not in _ORDERS:
        raise InputError(f"quaternion order must be 'wxyz' or 'xyzw'; got {order!r}")


def _canonical(qxyzw):
    return np.where(qxyzw[..., 3:4] < 0, -qxyzw, qxyzw)


def _to_order(qxyzw, order):
    q = _canonical(qxyzw)
    return q if order == "xyzw" else np.concatenate([q[..., 3:], q[..., :3]], axis=-1)


def _from_order(q, order):
    q = np.asarray(q, dtype=float)
    if q.shape[-1] != 4:
        raise InputError(f"quaternion must have 4 components (shape (4,) or (N, 4)); got shape {q.shape}")
    if not np.isfinite(q).all():
        raise InputError("quaternion holds NaN or inf")
    norm = np.linalg.norm(q, axis=-1)
    if (norm < 1e-12).any():
        raise InputError("quaternion has zero norm; a rotation needs a non-zero quaternion")
    return q if order == "xyzw" else np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def _angles(angles, degrees):
    a = np.asarray(angles, dtype=float)
    if a.shape[-1] != 3 or not np.isfinite(a).all():
        raise InputError(f"Euler angles must be 3 finite values (shape (3,) or (N, 3)); got shape {a.shape}")
    return a


def euler_to_quat(angles, seq="xyz", degrees=False, order="wxyz"):
    """Euler angles (3,) or (N, 3) -> unit quaternion(s) (4,) or (N, 4), scalar part >= 0.

    Parameters
    ----------
    angles : array_like, shape (3,) or (N, 3)
        Euler angles, rad (degrees with ``degrees=True``).
    seq, degrees, order
        The axis sequence, the unit and the quaternion order, as in the module docstring.

    Returns
    -------
    ndarray, shape (4,) or (N, 4)

    Examples
    --------
    [PandaHandover] §3.3.7 converts (170, 80, 30) deg, fixed axes x-y-z:

    >>> from labkit import rounded
    >>> from labkit.kinematics import euler_to_quat
    >>> rounded(euler_to_quat([170, 80, 30], "xyz", degrees=True), 3)     # (w, x, y, z)
    array([ 0.23 ,  0.723,  0.252, -0.601])

    The thesis prints z = +0.601, a sign slip (recompute z = c1 c2 s3 - s1 s2 c3 with the half angles).
    """
    _check_order(order)
    q = _rotation().from_euler(seq, _angles(angles, degrees), degrees=degrees).as_quat()
    return _to_order(q, order)


def quat_to_euler(q, seq="xyz", degrees=False, order="wxyz"):
    """Quaternion(s) (4,) or (N, 4), normalised first, -> Euler angles (3,) or (N, 3).

    Parameters
    ----------
    q : array_like, shape (4,) or (N, 4)
        Quaternion(s) in ``order``.
    seq, degrees, order
        As in the module docstring.

    Returns
    -------
    ndarray, shape (3,) or (N, 3)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.kinematics import euler_to_quat, quat_to_euler
    >>> q = euler_to_quat([170, 80, 30], "xyz", degrees=True)
    >>> np.round(quat_to_euler(q, "xyz", degrees=True), 6)
    array([170.,  80.,  30.])
    """
    _check_order(order)
    return _rotation().from_quat(_from_order(q, order)).as_euler(seq, degrees=degrees)


def quat_to_matrix(q, order="wxyz"):
    """Quaternion(s) (4,) or (N, 4), normalised first, -> rotation matrix (3, 3) or (N, 3, 3).

    Parameters
    ----------
    q : array_like, shape (4,) or (N, 4)
        Quaternion(s) in ``order``.
    order : {"wxyz", "xyzw"}
        Scalar first or last.

    Returns
    -------
    ndarray, shape (3, 3) or (N, 3, 3)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.kinematics import quat_to_matrix, rotz
    >>> R = quat_to_matrix([np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)])   # (w, x, y, z)
    >>> bool(np.allclose(R, rotz(np.pi / 2)))
    True
    """
    _check_order(order)
    return _rotation().from_quat(_from_order(q, order)).as_matrix()


def matrix_to_quat(R, order="wxyz"):
    """Rotation matrix (3, 3) or (N, 3, 3) -> unit quaternion(s) (4,) or (N, 4), scalar part >= 0.

    Parameters
    ----------
    R : array_like, shape (3, 3) or (N, 3, 3)
        Rotation matrices.
    order : {"wxyz", "xyzw"}
        Scalar first or last.

    Returns
    -------
    ndarray, shape (4,) or (N, 4)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics import matrix_to_quat, rotz
    >>> rounded(matrix_to_quat(rotz(np.pi / 2)), 4)                  # (w, x, y, z)
    array([0.7071, 0.    , 0.    , 0.7071])
    """
    _check_order(order)
    R = np.asarray(R, dtype=float)
    if R.shape[-2:] != (3, 3) or not np.isfinite(R).all():
        raise InputError(f"rotation matrix must be finite with shape (3, 3) or (N, 3, 3); got {R.shape}")
    return _to_order(_rotation().from_matrix(R).as_quat(), order)


def euler_to_matrix(angles, seq="xyz", degrees=False):
    """Euler angles (3,) or (N, 3) -> rotation matrix (3, 3) or (N, 3, 3); fixed axes compose right to left.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.kinematics import euler_to_matrix, rotx, roty, rotz
    >>> R = euler_to_matrix([0.1, 0.2, 0.3], "xyz")
    >>> bool(np.allclose(R, rotz(0.3) @ roty(0.2) @ rotx(0.1)))
    True
    """
    return _rotation().from_euler(seq, _angles(angles, degrees), degrees=degrees).as_matrix()


def matrix_to_euler(R, seq="xyz", degrees=False):
    """Rotation matrix (3, 3) or (N, 3, 3) -> Euler angles (3,) or (N, 3); moving axes compose left to right.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.kinematics import matrix_to_euler, rotx, roty, rotz
    >>> np.round(matrix_to_euler(rotx(0.1) @ roty(0.2) @ rotz(0.3), "XYZ"), 6)
    array([0.1, 0.2, 0.3])
    """
    return _rotation().from_matrix(np.asarray(R, dtype=float)).as_euler(seq, degrees=degrees)


def rotvec_from_matrix(R):
    """Rotation vector (..., 3), unit axis times the angle in [0, pi] rad, of rotation matrices (..., 3, 3).

    Plain numpy (no orthonormalisation), fast enough inside an IK loop; exact near 0 and near pi,
    where the skew-symmetric part vanishes.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics import rotvec_from_matrix, rotx, roty
    >>> rounded(rotvec_from_matrix(np.stack([rotx(0.1), roty(np.pi)])), 4)   # a half turn too
    array([[0.1   , 0.    , 0.    ],
           [0.    , 3.1416, 0.    ]])
    """
    R = np.asarray(R, dtype=float)
    w = np.empty(R.shape[:-1])
    w[..., 0] = R[..., 2, 1] - R[..., 1, 2]
    w[..., 1] = R[..., 0, 2] - R[..., 2, 0]
    w[..., 2] = R[..., 1, 0] - R[..., 0, 1]
    c = np.clip((R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2] - 1) * 0.5, -1.0, 1.0)
    s = 0.5 * np.sqrt(np.einsum("...i,...i->...", w, w))
    th = np.arctan2(s, c)
    small = s <= 1e-7
    k = np.where(small, 0.5, th / (2 * np.where(small, 1.0, s)))  # small angle: rotvec = w / 2
    out = w * k[..., None]
    near_pi = small & (c < 0)
    if near_pi.any():
        Rp = R[near_pi]
        B = (Rp + np.eye(3)) / 2  # = a a^T at angle pi
        j = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
        col = B[np.arange(len(j)), :, j]
        axis = col / np.sqrt(np.maximum(col[np.arange(len(j)), j], 1e-300))[:, None]
        wp = w[near_pi]
        axis = np.where((np.einsum("ki,ki->k", axis, wp) < 0)[:, None], -axis, axis)
        out[near_pi] = axis * th[near_pi][:, None]
    return out


def _elementary(axis, theta):
    th = np.asarray(theta, dtype=float)
    c, s = np.cos(th), np.sin(th)
    R = np.zeros(th.shape + (3, 3))
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    k = 3 - i - j
    R[..., k, k] = 1
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def rotx(theta):
    """Rotation about x by ``theta`` rad: (3, 3), or (N, 3, 3) for N angles.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics import rotx
    >>> rounded(rotx(np.pi / 2) @ [0.0, 1.0, 0.0], 3)                # y turns into z
    array([0., 0., 1.])
    """
    return _elementary("x", theta)


def roty(theta):
    """Rotation about y by ``theta`` rad, as :func:`rotx`.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics import roty
    >>> rounded(roty(np.pi / 2) @ [0.0, 0.0, 1.0], 3)                # z turns into x
    array([1., 0., 0.])
    """
    return _elementary("y", theta)


def rotz(theta):
    """Rotation about z by ``theta`` rad, as :func:`rotx`.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics import rotz
    >>> rounded(rotz(np.pi / 2) @ [1.0, 0.0, 0.0], 3)                # x turns into y
    array([0., 1., 0.])
    """
    return _elementary("z", theta)


def make_pose(R=None, t=None):
    """The 4x4 transform ``[[R, t], [0, 0, 0, 1]]``; R defaults to the identity, t (m) to zero.

    Parameters
    ----------
    R : array_like, shape (3, 3), optional
        Rotation.
    t : array_like, shape (3,), optional
        Translation, m.

    Returns
    -------
    ndarray, shape (4, 4)

    Examples
    --------
    A frame 0.1 m along x, 0.2 m along y and 0.3 m up, turned a quarter turn about z, maps its own
    x axis tip to world (0.1, 1.2, 0.3):

    >>> import numpy as np
    >>> from labkit.kinematics import make_pose, rotz
    >>> np.round(make_pose(rotz(np.pi / 2), [0.1, 0.2, 0.3]) @ [1.0, 0.0, 0.0, 1.0], 3)
    array([0.1, 1.2, 0.3, 1. ])
    """
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = np.asarray(R, dtype=float)
    if t is not None:
        T[:3, 3] = np.asarray(t, dtype=float)
    return T


def transl(x, y=None, z=None):
    """Pure translation (4, 4): ``transl(x, y, z)`` or ``transl([x, y, z])``, metres.

    Parameters
    ----------
    x : float or array_like, shape (3,)
        x, or the whole vector when ``y`` and ``z`` are omitted.
    y, z : float, optional
        y and z.

    Returns
    -------
    ndarray, shape (4, 4)

    Examples
    --------
    >>> from labkit.kinematics import transl
    >>> transl([0.1, 0.2, 0.3])[:3, 3]
    array([0.1, 0.2, 0.3])
    """
    t = np.asarray(x, dtype=float) if y is None else np.array([x, y, z], dtype=float)
    return make_pose(t=t)
