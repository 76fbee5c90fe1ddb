"""Checkerboard corners: detection (``findChessboardCorners`` + ``cornerSubPix``) in a canonical order.

A board of ``squares`` = (nx, ny) squares has (nx - 1) x (ny - 1) inner corners.
Corners come back as a grid (rows, cols, 2) in pixels, row-major from the corner
nearest the image's top-left, rows running along +u (right) and columns along
+v (down), whatever order OpenCV found them in. Board coordinates of that grid:
:func:`board_points` (centred on the board, x right, y up, metres).
"""

import cv2
import numpy as np

from labkit._checks import as_gray
from labkit.errors import CalibrationError, InputError

__all__ = ["find_board", "board_points", "canonical_grid"]


def _check_squares(squares):
    try:
        nx, ny = (int(v) for v in squares)
    except (TypeError, ValueError) as exc:
        raise InputError(f"squares must be (nx, ny) squares along each side; got {squares!r}") from exc
    if nx < 3 or ny < 3:
        raise InputError(f"a board needs at least 3 x 3 squares; got {squares!r} (count squares, not corners)")
    return nx, ny


def canonical_grid(corners, pattern):
    """Reorder OpenCV's corners (N, 1, 2) with ``pattern`` (cols, rows) into a grid (rows', cols', 2).

    The grid's first row is the top one in the image and runs left to right; for a
    board seen turned by about 90 degrees the grid is transposed.
    """
    cols, rows = pattern
    G = np.asarray(corners, dtype=float).reshape(rows, cols, 2)
    along_row = G[:, -1] - G[:, 0]
    if np.abs(along_row[:, 1]).mean() > np.abs(along_row[:, 0]).mean():
        G = G.transpose(1, 0, 2)
    if (G[:, -1, 0] - G[:, 0, 0]).mean() < 0:
        G = G[:, ::-1]
    if (G[-1, :, 1] - G[0, :, 1]).mean() < 0:
        G = G[::-1]
    return np.ascontiguousarray(G)


def board_points(shape, square_size):
    """Board coordinates (rows, cols, 3) m of a corner grid, in :func:`find_board`'s order: centred, x right, y up,
    z = 0.

    Parameters
    ----------
    shape : (rows, cols)
        Corners along each side (a board of n x n squares has n - 1).
    square_size : float
        Side of one square, m.

    Returns
    -------
    ndarray, shape (rows, cols, 3)

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.vision import board_points
    >>> P = board_points((9, 9), 0.010)          # [ParallelScara]'s board: 10 x 10 squares of 10 mm
    >>> rounded(P[0, 0], 3), rounded(P[-1, -1], 3)   # top-left and bottom-right corners
    (array([-0.04,  0.04,  0.  ]), array([ 0.04, -0.04,  0.  ]))
    """
    rows, cols = shape
    j, i = np.meshgrid(np.arange(cols), np.arange(rows))
    return np.stack([(j - (cols - 1) / 2) * square_size, -(i - (rows - 1) / 2) * square_size,
                     np.zeros(i.shape)], axis=-1)


def _where(points, shape):
    if len(points) == 0:
        return "none"
    lo, hi = points.min(0), points.max(0)
    return f"within x {lo[0]:.0f}-{hi[0]:.0f} px, y {lo[1]:.0f}-{hi[1]:.0f} px of the {shape[1]}x{shape[0]} image"


def find_board(image, squares=(10, 10), refine=True):
    """Inner corners (ny - 1, nx - 1, 2) px of a checkerboard of ``squares`` (nx, ny >= 3), in the module
    docstring's order.

    A board not found raises :class:`~labkit.errors.CalibrationError` saying how many corner-like points
    were found and where, and what the detector expects.

    Parameters
    ----------
    image : ndarray, uint8, shape (H, W, 3) or (H, W)
        BGR or grey image of the board.
    squares : (nx, ny)
        Squares (not corners) along each side.
    refine : bool
        Refine the corners to subpixel accuracy (``cornerSubPix``).

    Returns
    -------
    ndarray, shape (ny - 1, nx - 1, 2)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import calibration_scene, find_board, scara_camera
    >>> image, truth = calibration_scene().render(scara_camera(), supersample=1)
    >>> G = find_board(image, squares=(10, 10))
    >>> np.round(G[4, 4]), bool(np.abs(G.reshape(-1, 2) - truth.board["pixel"]).max() < 1.0)   # Fig 8's centre; < 1 px off
    (array([340., 212.]), True)
    """
    nx, ny = _check_squares(squares)
    gray = as_gray(image)
    pattern = (nx - 1, ny - 1)
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    ok, corners = cv2.findChessboardCorners(gray, pattern, flags=flags)
    if not ok:
        partial = np.zeros((0, 2)) if corners is None else np.asarray(corners).reshape(-1, 2)
        cand = cv2.goodFeaturesToTrack(gray, maxCorners=4 * pattern[0] * pattern[1], qualityLevel=0.05, minDistance=5)
        cand = np.zeros((0, 2)) if cand is None else cand.reshape(-1, 2)
        pts = partial if len(partial) else cand
        raise CalibrationError(
            f"checkerboard of {nx}x{ny} squares not found: OpenCV needs all {pattern[0]}x{pattern[1]} = "
            f"{pattern[0] * pattern[1]} inner corners; found {len(partial)} board corners and {len(cand)} corner-like "
            f"points ({_where(pts, gray.shape)}). Check that the whole board and a white margin are in view, "
            f"in focus and evenly lit, and that `squares` counts squares, not corners.")
    if refine:
        crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
        corners = cv2.cornerSubPix(gray, corners, (5, 5), (-1, -1), crit)
    return canonical_grid(corners, pattern)
