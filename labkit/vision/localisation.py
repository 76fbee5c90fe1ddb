"""[PandaHandover]'s camera localisation: pixel centre (eq 3.8), pixel -> camera (eq 3.9), camera -> robot (eq 3.10),
the one-camera field-of-view model (eqs 4.1-4.5) and the two-camera model (eqs 4.6-4.18), with a pinhole
model to compare against.

Boxes are (x_min, x_max, y_min, y_max) pixels, the column order of [PandaHandover] Table 4.1;
``theta`` is the diagonal view angle (rad) over the image diagonal of ``N`` px (the paper: 78 deg,
800 px), ``d`` the camera's distance (m). Two slips of the text are corrected here:

- eqs 4.2-4.3 print ``(N1 - (n_min + n_max)) / 2``; Table 4.1's signs (a box at the right
  edge gives +0.348 m) follow ``((n_min + n_max) - N1) / 2``, the offset of the box centre
  from the image centre along the image axes. ``convention="printed"`` gives the text's sign.
- the camera distance d behind Table 4.1 is not stated; :func:`fit_camera_distance` finds
  about 0.72 m from the table's own boxes and results.

The "field-of-view" model (eq 4.1) is a pinhole camera of another focal length
(:func:`fov_focal`, :func:`pinhole_focal`).
"""

import numpy as np

from labkit._checks import as_points
from labkit.errors import InputError

__all__ = ["box_centre", "pixel_to_camera", "camera_to_robot", "fov_length", "fov_focal", "pinhole_focal",
           "one_camera_offset", "one_camera_locate", "fit_camera_distance", "two_camera_locate", "pinhole_locate",
           "project_box", "TABLE_4_1_BOXES", "TABLE_4_1_CALCULATED", "TABLE_4_2_MEASURED", "TABLE_4_3",
           "THETA", "N_DIAGONAL", "FRAME"]

# [PandaHandover] §4.5: N1 = 640, N2 = 480, N = 800, theta = 78 degrees
THETA = np.deg2rad(78.0)
N_DIAGONAL = 800
FRAME = (640, 480)

# [PandaHandover] Table 4.1: (X_min, X_max, Y_min, Y_max) px and calculated (X, Y) m
TABLE_4_1_BOXES = np.array([[568, 640, 414, 480], [567, 640, 207, 273], [568, 640, 0, 67], [288, 351, 0, 68],
                            [0, 76, 0, 65], [0, 74, 207, 273], [0, 75, 416, 480], [287, 350, 412, 480],
                            [288, 350, 207, 274]], dtype=float)
TABLE_4_1_CALCULATED = np.array([[0.348, 0.254], [0.347, 0.0], [0.348, -0.253], [0.0, -0.252], [-0.349, -0.254],
                                 [-0.347, 0.0], [-0.347, 0.255], [0.001, 0.252], [0.001, 0.0]])
# [PandaHandover] Table 4.2: measured (X, Y) m
TABLE_4_2_MEASURED = np.array([[0.355, 0.242], [0.355, 0.0], [0.355, -0.242], [0.0, -0.242], [-0.355, -0.242],
                               [-0.355, 0.0], [-0.355, 0.242], [0.0, 0.242], [0.0, 0.0]])
# [PandaHandover] Table 4.3: measured and calculated [x, y, z] cm w.r.t. the top camera (converted to metres)
TABLE_4_3 = {
    "measured": np.array([[-9.5, 23.2, 93.3], [7.5, 32.1, 93.5], [0.0, 24.1, 93.5], [0.8, 29.8, 74.4],
                          [-9.0, 1.9, 74.4], [8.5, 1.2, 74.6]]) / 100,
    "calculated": np.array([[-9.3, 21.2, 91.9], [8.0, 34.0, 92.4], [0.0, 24.7, 92.1], [0.3, 28.9, 74.2],
                            [-8.7, 1.1, 74.1], [8.0, 1.0, 74.2]]) / 100,
}


def _boxes(box):
    b = as_points(box, "box", 4)
    if (b[..., 1] < b[..., 0]).any() or (b[..., 3] < b[..., 2]).any():
        raise InputError("each box must be (x_min, x_max, y_min, y_max) with min <= max")
    return b


def box_centre(box):
    """Eq 3.8: the centres (..., 2) px (u, v) of boxes (..., 4) (x_min, x_max, y_min, y_max) px.

    Parameters
    ----------
    box : array_like, shape (4,) or (..., 4)
        The boxes; min > max raises :class:`~labkit.errors.InputError`.

    Returns
    -------
    ndarray, shape (..., 2)

    Examples
    --------
    >>> from labkit.vision import box_centre
    >>> box_centre([[568, 640, 414, 480], [567, 640, 207, 273]])   # [PandaHandover] Table 4.1, rows 1-2
    array([[604. , 447. ],
           [603.5, 240. ]])
    """
    b = _boxes(box)
    return 0.5 * np.stack([b[..., 0] + b[..., 1], b[..., 2] + b[..., 3]], axis=-1)


def pixel_to_camera(p, pmax_pixel=FRAME, pmax_cartesian=(1.07, 0.8025)):
    """Eq 3.9: pixels (..., 2) -> P_c (..., 2) m, the table under the camera in the camera's axes.

    ``P_c = (p - pmax_pixel / 2) * pmax_cartesian / pmax_pixel``: a linear map for a camera looking
    straight down on a table whose visible area is known (the paper's: 1.07 x 0.8025 m at 640 x 480
    px). The origin lies under the image centre, the axes along u and v -- not the table frame of
    the calibrations' ``pixel_to_table``; :func:`camera_to_robot` (eq 3.10) goes on to the robot.

    Parameters
    ----------
    p : array_like, shape (2,) or (..., 2)
        Pixels (u, v), e.g. a :func:`box_centre`.
    pmax_pixel, pmax_cartesian : (2,) array_like
        Image size P_max (px) and the table area it covers (m), along u and v.

    Returns
    -------
    ndarray, shape (..., 2)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import pixel_to_camera
    >>> np.round(pixel_to_camera([[320, 240], [640, 480]]), 5)   # the centre; a corner: half the view
    array([[0.     , 0.     ],
           [0.535  , 0.40125]])
    """
    p = as_points(p, "p", 2)
    P = np.asarray(pmax_pixel, float)
    return (p - P / 2) * np.asarray(pmax_cartesian, float) / P


def camera_to_robot(pc, TA=(-1.0, -1.0, 0.0), TB=(0.55, -0.14, 0.5)):
    """Eq 3.10: P_m = P_c . T_A + T_B element-wise, (..., 3) m; a P_c of (..., 2) gets z = 0.

    Parameters
    ----------
    pc : array_like, shape (..., 2) or (..., 3)
        P_c, metres (e.g. from :func:`pixel_to_camera`).
    TA, TB : (3,) array_like
        The paper's (-1, -1, 0) mirrors the camera's XY plane onto the robot's; (0.55, -0.14, 0.5) m places it.

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> from labkit.vision import box_centre, camera_to_robot, pixel_to_camera
    >>> camera_to_robot(pixel_to_camera(box_centre([300, 340, 220, 260])))   # eqs 3.8-3.10: centred -> T_B
    array([ 0.55, -0.14,  0.5 ])
    """
    pc = np.asarray(pc, dtype=float)
    if pc.ndim and pc.shape[-1] == 2:
        pc = np.concatenate([pc, np.zeros(pc.shape[:-1] + (1,))], axis=-1)
    pc = as_points(pc, "pc", 3)
    return pc * np.asarray(TA, float) + np.asarray(TB, float)


def fov_length(n, d, theta=THETA, N=N_DIAGONAL):
    """Eq 4.1: real length l = n d tan(theta / N), m, of ``n`` pixels (any shape) at distance ``d`` m.

    Examples
    --------
    >>> from labkit.vision import fov_length
    >>> print(f"{float(fov_length(100, 0.72)) * 1e3:.1f} mm")   # 100 px at 0.72 m
    122.5 mm
    """
    return np.asarray(n, float) * d * np.tan(theta / N)


def fov_focal(theta=THETA, N=N_DIAGONAL):
    """The focal length (px) eq 4.1 implies: 1 / tan(theta / N).

    Examples
    --------
    >>> from labkit.vision import fov_focal, pinhole_focal
    >>> print(f"eq 4.1: {fov_focal():.1f} px, a true pinhole: {pinhole_focal():.1f} px")   # 78 deg over 800 px
    eq 4.1: 587.6 px, a true pinhole: 494.0 px
    """
    return 1.0 / np.tan(theta / N)


def pinhole_focal(theta=THETA, N=N_DIAGONAL):
    """Focal length (px) of a pinhole camera with that view angle: (N/2) / tan(theta/2).

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import pinhole_focal
    >>> print(f"{pinhole_focal(np.deg2rad(90.0), 800):.1f} px")   # 90 degrees: f = half the diagonal
    400.0 px
    """
    return (N / 2) / np.tan(theta / 2)


def _offsets(lo, hi, n_frame, convention):
    if convention == "table":
        return ((lo + hi) - n_frame) / 2
    if convention == "printed":
        return (n_frame - (lo + hi)) / 2
    raise InputError(f"convention must be 'table' or 'printed'; got {convention!r}")


def one_camera_offset(box, d, theta=THETA, N=N_DIAGONAL, frame=FRAME, convention="table"):
    """Eqs 4.2-4.3: (C_x, C_y) (..., 2) m from the camera's centre line to the box centre.

    ``C = d ((n_min + n_max) - N_k) / 2 tan(theta / N)``, the sign of Table 4.1 (``convention="printed"``: the text's).

    Parameters
    ----------
    box : array_like, shape (4,) or (..., 4)
        Boxes, px.
    d : float
        Distance from the camera to the object's plane, m.
    theta, N : float, int
        View angle and image diagonal.
    frame : (N1, N2)
        Image size, px.
    convention : {"table", "printed"}
        Sign of the offset.

    Returns
    -------
    ndarray, shape (..., 2)

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.vision import one_camera_offset
    >>> from labkit.vision.localisation import TABLE_4_1_BOXES
    >>> rounded(one_camera_offset(TABLE_4_1_BOXES[:3], d=0.72), 3)   # Table 4.1: (0.348, 0.254), (0.347, 0) ...
    array([[ 0.348,  0.254],
           [ 0.347,  0.   ],
           [ 0.348, -0.253]])
    """
    b = _boxes(box)
    t = np.tan(theta / N)
    cx = d * _offsets(b[..., 0], b[..., 1], frame[0], convention) * t
    cy = d * _offsets(b[..., 2], b[..., 3], frame[1], convention) * t
    return np.stack([cx, cy], axis=-1)


def one_camera_locate(box, d, camera_position=(0.0, 0.0, 0.0), cz=None, theta=THETA, N=N_DIAGONAL, frame=FRAME,
                      convention="table"):
    """Eqs 4.4-4.5: P_O^M = [C_x, C_y, C_z] + P_M^C, (..., 3) m.

    Parameters
    ----------
    box, d, theta, N, frame, convention
        As :func:`one_camera_offset`.
    camera_position : (3,) array_like
        P_M^C, the camera in the manipulator's frame (axes parallel to the camera's), m.
    cz : float, optional
        The object's known offset C_z from the camera along its axis, m; ``d`` by default.

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import one_camera_locate
    >>> box = [568, 640, 414, 480]                 # [PandaHandover] Table 4.1, first row
    >>> np.round(one_camera_locate(box, d=0.72, camera_position=(0.5, 0.0, 0.9), cz=-0.7), 3)
    array([0.848, 0.254, 0.2  ])
    """
    C = one_camera_offset(box, d, theta, N, frame, convention)
    cz = d if cz is None else cz
    P = np.concatenate([C, np.full(C.shape[:-1] + (1,), float(cz))], axis=-1)
    return P + np.asarray(camera_position, float)


def fit_camera_distance(boxes, calculated, theta=THETA, N=N_DIAGONAL, frame=FRAME, convention="table"):
    """Least-squares camera distance d, m, that turns ``boxes`` (n, 4) px into ``calculated`` (n, 2) m by eqs 4.2-4.3.

    Parameters
    ----------
    boxes, calculated : array_like
        The boxes and the offsets (C_x, C_y) they gave; not all boxes centred.
    theta, N, frame, convention
        As :func:`one_camera_offset`.

    Returns
    -------
    float

    Examples
    --------
    >>> from labkit.vision import fit_camera_distance
    >>> from labkit.vision.localisation import TABLE_4_1_BOXES, TABLE_4_1_CALCULATED
    >>> print(f"d = {fit_camera_distance(TABLE_4_1_BOXES, TABLE_4_1_CALCULATED):.3f} m")   # not given in the paper
    d = 0.721 m
    """
    unit = one_camera_offset(boxes, 1.0, theta, N, frame, convention).reshape(-1)
    c = np.asarray(calculated, float).reshape(-1)
    if unit.shape != c.shape:
        raise InputError(f"boxes give {unit.size // 2} points, calculated has {c.size // 2}")
    den = float(unit @ unit)
    if den == 0:
        raise InputError("every box is centred in the image; the distance cannot be fitted")
    return float(unit @ c / den)


def two_camera_locate(box_top, box_side, H, D, theta=THETA, N=N_DIAGONAL, frame_top=FRAME, frame_side=(480, 640),
                      camera_position=None, convention="table"):
    """Eqs 4.6-4.18: object position from a top and a side camera, the coupled distances solved exactly.

    Eqs 4.12-4.13 are linear in d1 and d2: with a = o_Z^S tan(theta/N) and b = o_Y^T tan(theta/N)
    (o the pixel offsets), d1 = (H + a D) / (1 - a b) and d2 = D + b d1, no iteration
    (:class:`~labkit.errors.InputError` when 1 - a b is near 0).

    Parameters
    ----------
    box_top : (..., 4)
        (X_min, X_max, Y_min, Y_max) px in the top camera (axes along X and Y).
    box_side : (..., 4)
        (X_min, X_max, Z_min, Z_max) px in the side camera.
    H, D : float
        The side camera's centre line lies H along the top camera's axis (Z) from it and D before it
        along Y (eqs 4.10-4.11), m.
    theta, N, convention
        As :func:`one_camera_offset`, for both cameras.
    frame_top, frame_side : (int, int)
        Image sizes, px: the top camera's (N1, N2); the side camera's X pixels (the paper's N2 in
        eq 4.8) and Z pixels (N1 in eq 4.9).
    camera_position : (3,), optional
        P_C^M, the top camera in the manipulator's frame (eq 4.18); without it P_O^C is returned.

    Returns
    -------
    P : (..., 3) m
        [d_x, d_y, d_z] (eqs 4.14-4.17), plus P_C^M when given.
    info : dict
        ``d1``, ``d2`` (the distances to the top and side camera) and ``x_side`` (C_X^S, eq 4.8, a
        second estimate of X).

    Examples
    --------
    >>> from labkit.vision import two_camera_locate
    >>> P, info = two_camera_locate([300, 340, 220, 260], [220, 260, 300, 340], H=0.9, D=0.6)
    >>> P, float(info["d1"]), float(info["d2"])     # centred in both views: on the top camera's axis, H away
    (array([0. , 0. , 0.9]), 0.9, 0.6)
    """
    bt, bs = _boxes(box_top), _boxes(box_side)
    t = np.tan(theta / N)
    ox_t = _offsets(bt[..., 0], bt[..., 1], frame_top[0], convention)
    oy_t = _offsets(bt[..., 2], bt[..., 3], frame_top[1], convention)
    ox_s = _offsets(bs[..., 0], bs[..., 1], frame_side[0], convention)
    oz_s = _offsets(bs[..., 2], bs[..., 3], frame_side[1], convention)
    a, b = oz_s * t, oy_t * t
    den = 1 - a * b
    if (np.abs(den) < 1e-9).any():
        raise InputError("the two-camera equations are singular here (1 - a b = 0): the views are degenerate")
    d1 = (H + a * D) / den                    # eq 4.12 with 4.13 substituted
    d2 = D + b * d1                           # eq 4.13
    P = np.stack([ox_t * d1 * t, oy_t * d1 * t, d1], axis=-1)   # eqs 4.14-4.17
    if camera_position is not None:
        P = P + np.asarray(camera_position, float)             # eq 4.18
    return P, {"d1": d1, "d2": d2, "x_side": ox_s * d2 * t}


def pinhole_locate(box, K, depth):
    """Pinhole back-projection of the box centre at ``depth`` m along the optical axis: (X, Y, Z) (..., 3) m, camera
    frame.

    X = (u - c_x) Z / f_x, Y = (v - c_y) Z / f_y, Z = depth; no distortion (undistort the box first).

    Parameters
    ----------
    box : array_like, shape (4,) or (..., 4)
        Boxes, px.
    K : array_like, shape (3, 3)
        Camera matrix, px.
    depth : float or array_like, shape (...)
        Z of the object, m.

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.vision import CameraModel, pinhole_locate, project_box
    >>> cam = CameraModel.look_down([0.0, 0.0, 1.0], f=500.0)
    >>> box = project_box(cam, [0.1, 0.0, 0.0], half_size=0.02)   # a 4 cm cube 10 cm along x
    >>> rounded(pinhole_locate(box, cam.K, depth=1.0), 3)        # camera frame: x along u
    array([0.1, 0. , 1. ])
    """
    c = box_centre(box)
    K = np.asarray(K, float)
    Z = np.broadcast_to(np.asarray(depth, float), c.shape[:-1])
    X = (c[..., 0] - K[0, 2]) * Z / K[0, 0]
    Y = (c[..., 1] - K[1, 2]) * Z / K[1, 1]
    return np.stack([X, Y, Z], axis=-1)


def project_box(camera, centre, half_size):
    """The box (..., 4) px a perfect detector draws around a cube of ``half_size`` m at ``centre`` (..., 3) m.

    Parameters
    ----------
    camera : CameraModel
        The camera.
    centre : array_like, shape (3,) or (..., 3)
        Cube centres, world frame, m.
    half_size : float
        Half the cube's side, m.

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import CameraModel, project_box
    >>> cam = CameraModel.look_down([0.0, 0.0, 1.0], f=500.0)
    >>> np.round(project_box(cam, [0.1, 0.0, 0.0], half_size=0.02), 1)   # the near top face looks bigger
    array([358.7, 380.7, 229.3, 249.7])
    """
    c = as_points(centre, "centre", 3)
    s = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float) * half_size
    uv = camera.project(c[..., None, :] + s)
    return np.stack([uv[..., 0].min(-1), uv[..., 0].max(-1), uv[..., 1].min(-1), uv[..., 1].max(-1)], axis=-1)
