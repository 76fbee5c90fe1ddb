"""labkit._checks: every check accepts a good value and names the argument for each kind of bad input."""

import subprocess
import sys

import numpy as np
import pytest

from labkit import _checks as C
from labkit.errors import InputError


def raises(name, *match):
    """pytest.raises(InputError) whose message names ``name`` (and each of ``match``)."""
    return pytest.raises(InputError, match="(?s)" + "".join(f"(?=.*{m})" for m in (name,) + match))


# -- numbers -----------------------------------------------------------------------------------

def test_positive_accepts_and_converts():
    assert C.positive(2, "mass", "kg") == 2.0 and type(C.positive(np.float32(0.5), "m")) is float
    assert C.positive(0, "damping", allow_zero=True) == 0.0


@pytest.mark.parametrize("bad, what", [(-1.0, "> 0"), (0.0, "> 0"), (np.nan, "finite"), (np.inf, "finite"),
                                       ("fast", "number"), (None, "number"), ([1.0, 2.0], "number")])
def test_positive_refuses(bad, what):
    with raises("mass m", what, r"kg"):
        C.positive(bad, "mass m", "kg")


def test_positive_allow_zero_still_refuses_negative():
    with raises("damping", ">= 0"):
        C.positive(-0.1, "damping", allow_zero=True)


def test_finite_accepts_and_checks_shape():
    a = C.finite([1, 2, 3], "x_d", (3,))
    assert a.dtype == float and a.tolist() == [1.0, 2.0, 3.0]
    with raises("x_d", r"shape \(3,\)", r"\(2,\)"):
        C.finite([1, 2], "x_d", (3,))
    with raises("x_d", "NaN"):
        C.finite([1, np.nan, 3], "x_d")
    with raises("x_d", "NaN or inf"):
        C.finite([[1, -np.inf]], "x_d")
    with raises("x_d", "numeric"):
        C.finite(["a", "b"], "x_d")


def test_step_size():
    assert C.step_size(0.01, 2.0) == 0.01
    for bad in (0.0, -0.01, np.nan, "x"):
        with raises("dt"):
            C.step_size(bad)
    with raises("dt", "longer than the duration 0.5 s", "dt = 1.0 s"):
        C.step_size(1.0, 0.5)
    with raises("duration"):
        C.step_size(0.01, -1.0)


def test_gains_forms_and_refusals():
    assert np.array_equal(C.gains(5.0, 2, "K", "N/m"), 5.0 * np.eye(2))
    assert np.array_equal(C.gains([1.0, 2.0], 2, "K", "N/m"), np.diag([1.0, 2.0]))
    M = np.array([[2.0, 1.0], [1.0, 2.0]])  # eigenvalues 1 and 3
    assert np.array_equal(C.gains(M, 2, "K", "N/m"), M)
    with raises("K", r"\(2, 2\)", r"shape \(3,\)"):
        C.gains([1.0, 2.0, 3.0], 2, "K", "N/m")
    with raises("K", "no negative eigenvalue"):
        C.gains([[1.0, 2.0], [2.0, 1.0]], 2, "K", "N/m")  # eigenvalues -1 and 3
    with raises("K", "symmetric"):
        C.gains([[1.0, 0.5], [0.0, 1.0]], 2, "K", "N/m")
    with raises("B", "NaN"):
        C.gains(np.nan, 2, "B", "N·s/m")


def test_as_matrix():
    assert C.as_matrix([[1, 2], [3, 4]], "Z").shape == (2, 2)
    with raises("Z", "2-D", r"\(3,\)"):
        C.as_matrix([1, 2, 3], "Z")
    with raises("Z", "non-empty", r"\(0, 2\)"):
        C.as_matrix(np.zeros((0, 2)), "Z")
    with raises("Z", "NaN"):
        C.as_matrix([[1, np.inf]], "Z")
    with raises("Z", "numeric"):
        C.as_matrix([["a"]], "Z")


# -- points and poses ------------------------------------------------------------------------

def test_as_points_keeps_any_batch_shape():
    assert C.as_points([1, 2], "uv", 2).shape == (2,)
    assert C.as_points(np.zeros((4, 5, 3)), "X", 3).shape == (4, 5, 3)
    assert C.as_points(np.zeros((0, 2)), "uv", 2).shape == (0, 2)  # an empty batch maps to an empty batch
    with raises("uv", r"\(\.\.\., 2\)", r"\(3,\)"):
        C.as_points([1, 2, 3], "uv", 2)
    with raises("uv", "shape"):
        C.as_points(5.0, "uv", 2)
    with raises("uv", "NaN"):
        C.as_points([[0, 0], [np.nan, 1]], "uv", 2)
    with raises("uv", "numeric"):
        C.as_points([["a", "b"]], "uv", 2)


def test_as_point_batch_rows_and_single_flag():
    a, single = C.as_point_batch([1, 2, 3], "p", 3)
    assert single and a.shape == (1, 3)
    a, single = C.as_point_batch([[1, 2, 3], [4, 5, 6]], "p", 3)
    assert not single and a.tolist() == [[1, 2, 3], [4, 5, 6]]
    assert C.as_point_batch(np.zeros((0, 3)), "p", 3, allow_empty=True)[0].shape == (0, 3)
    with raises("p", "empty batch"):
        C.as_point_batch(np.zeros((0, 3)), "p", 3)
    with raises("p", r"\(N, 3\)", r"\(2, 2, 3\)"):
        C.as_point_batch(np.zeros((2, 2, 3)), "p", 3)  # (..., 3) is for as_points, not here
    with raises("q", r"inf \(row 1 of 2\)"):
        C.as_point_batch([[0, 0], [0, np.inf]], "q", 2)
    with raises("q", "numeric"):
        C.as_point_batch(["x", "y"], "q", 2)


def test_as_pose():
    T = np.eye(4)
    out = C.as_pose(T, "base")
    assert np.array_equal(out, T) and out is not T
    with raises("base", "4x4", r"\(3, 3\)"):
        C.as_pose(np.eye(3), "base")
    with raises("tool", "NaN or inf"):
        C.as_pose(np.full((4, 4), np.nan), "tool")
    with raises("tool", "numeric"):
        C.as_pose("identity", "tool")


def test_as_transforms():
    c, s = np.cos(0.3), np.sin(0.3)
    T = np.array([[c, -s, 0, 0.1], [s, c, 0, 0.2], [0, 0, 1, 0.3], [0, 0, 0, 1]])
    a, single = C.as_transforms(T, "pose")
    assert single and a.shape == (1, 4, 4)
    a, single = C.as_transforms(np.stack([T, np.eye(4)]), "pose")
    assert not single and a.shape == (2, 4, 4)
    with raises("pose", r"\(N, 4, 4\)", r"\(4, 3\)"):
        C.as_transforms(np.zeros((4, 3)), "pose")
    with raises("pose", "empty batch"):
        C.as_transforms(np.zeros((0, 4, 4)), "pose")
    with raises("pose", "NaN"):
        C.as_transforms(np.where(np.eye(4) > 0, np.nan, 0.0), "pose")
    mirror = np.diag([1.0, 1.0, -1.0, 1.0])  # orthonormal but det -1: not a rotation
    with raises(r"pose\[1\]", "det \\+1"):
        C.as_transforms(np.stack([T, mirror]), "pose")
    scaled = np.diag([2.0, 2.0, 2.0, 1.0])
    with raises(r"pose\[0\]", "orthonormal"):
        C.as_transforms(scaled, "pose")


# -- images and labels -------------------------------------------------------------------------

def _frame():
    return np.random.default_rng(0).integers(0, 256, (16, 20, 3), dtype=np.uint8)


def test_as_bgr_accepts_and_refuses():
    img = _frame()
    assert C.as_bgr(img) is img
    assert C.as_bgr(np.zeros((8, 8, 3), np.uint8), allow_black=True).shape == (8, 8, 3)
    with raises("frame", "numpy array", "list"):
        C.as_bgr(img.tolist(), "frame")
    with raises("frame", "uint8", "float64"):
        C.as_bgr(img / 255.0, "frame")
    with raises("frame", "single-channel", r"\(16, 20\)"):
        C.as_bgr(img[..., 0], "frame")
    with raises("frame", r"\(H, W, 3\)", "BGRA"):
        C.as_bgr(np.dstack([img, img[..., :1]]), "frame")
    with raises("frame", "too small", "4x4"):
        C.as_bgr(img[:4, :4], "frame")
    with raises("frame", "empty"):
        C.as_bgr(np.zeros((0, 0, 3), np.uint8), "frame")
    with raises("frame", "black"):
        C.as_bgr(np.zeros_like(img), "frame")


def test_as_gray_converts_with_the_luma_weights():
    img = _frame()
    g = C.as_gray(img)
    b, gr, r = (img[..., k].astype(float) for k in range(3))
    expected = 0.299 * r + 0.587 * gr + 0.114 * b  # ITU-R BT.601, what cv2.COLOR_BGR2GRAY computes
    assert g.shape == (16, 20) and g.dtype == np.uint8
    assert np.abs(g - expected).max() <= 1.0
    assert C.as_gray(g) is g  # a grey image is checked, not converted
    with raises("gray", "black"):
        C.as_gray(np.zeros((16, 20), np.uint8), "gray")
    with raises("gray", "uint8"):
        C.as_gray(np.ones((16, 20, 3)), "gray")


def test_as_mask():
    assert C.as_mask(None, (3, 4, 3)).tolist() == np.ones((3, 4), bool).tolist()
    m = C.as_mask(np.eye(3, 4), (3, 4))
    assert m.dtype == bool and m.sum() == 3
    with raises("table_mask", r"\(3, 4\)", r"\(4, 3\)"):
        C.as_mask(np.ones((4, 3)), (3, 4, 3), "table_mask")


def test_as_images():
    X = np.zeros((2, 9, 9, 3), np.uint8)
    assert C.as_images(X, size=(9, 9), channels=3) is X
    assert C.as_images(np.zeros((2, 9, 9), np.float32)).shape == (2, 9, 9, 1)  # grey gets a channel axis
    with raises("crops", "dtype", "<U1"):
        C.as_images(np.full((1, 9, 9, 3), "a"), "crops")
    with raises("crops", r"\(N, H, W, C\)", r"\(9, 3\)"):
        C.as_images(np.zeros((9, 3)), "crops")
    with raises("crops", "no images"):
        C.as_images(np.zeros((0, 9, 9, 3)), "crops")
    with raises("crops", "3 channel", "got 1"):
        C.as_images(np.zeros((2, 9, 9, 1)), "crops", channels=3)
    with raises("crops", "90x90", "9x9"):
        C.as_images(X, "crops", size=(90, 90))
    with raises("crops", "NaN or inf"):
        C.as_images(np.full((1, 9, 9, 3), np.nan), "crops")


def test_as_labels():
    assert C.as_labels([0, 1, 1], 3).tolist() == [0, 1, 1]
    assert C.as_labels(np.array([True, False]), 2).dtype == np.int64
    with raises("y_val", r"\(3,\)", r"\(2,\)"):
        C.as_labels([0, 1], 3, "y_val")
    with raises("y_val", "0 \\(good\\) and 1", "float64"):
        C.as_labels([0.0, 1.0], 2, "y_val")
    with raises("y_val", r"\[0 1 2\]"):
        C.as_labels([0, 1, 2], 3, "y_val")


def test_the_module_stays_light():
    code = "import sys, labkit._checks; print(' '.join(m for m in ('cv2', 'torch', 'scipy') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"labkit._checks pulled in: {out.stdout}"


def test_as_points_can_refuse_an_empty_batch():
    from labkit._checks import as_points
    assert as_points(np.zeros((0, 2)), "p", 2).shape == (0, 2)
    with pytest.raises(InputError, match=r"p is empty \(shape \(0, 2\)\); give at least one point"):
        as_points(np.zeros((0, 2)), "p", 2, allow_empty=False)
