"""Calibration: seed 002 eq 4 from the board, full OpenCV calibration vs calling OpenCV directly, JSON, errors."""

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

import labkit.vision as V  # noqa: E402
from labkit.errors import CalibrationError, InputError  # noqa: E402


@pytest.fixture(scope="module")
def board_image():
    img, truth = V.calibration_scene().render(seed=0)
    return img, truth


def test_scale_calibration_public_api(board_image):
    img, truth = board_image
    sc = V.ScaleCalibration.from_checkerboard(img, squares=(10, 10), square_size=0.010)
    assert sc.scale == pytest.approx(0.241e-3, rel=0.02)
    assert sc.centre_pixel == pytest.approx((340, 212), abs=1.0)
    assert sc.t_y == pytest.approx(0.095)
    out = sc.pixel_to_table(np.zeros((2, 3, 2)))
    assert out.shape == (2, 3, 2)
    # Fig 9: max error between eq 4's points and the detected ones, about the paper's 0.9 mm
    assert 0.5e-3 < sc.max_error < 1.3e-3
    assert np.allclose(sc.table_to_pixel(sc.pixel_to_table([[10, 20]])), [[10, 20]])


def test_scale_fit_recovers_exact_parameters():
    rng = np.random.default_rng(0)
    uv = rng.uniform(0, 640, (30, 2))
    s, vx, vy, ty = 0.241e-3, 0.241e-3 * 340, 0.241e-3 * 212, 0.095
    xy = np.column_stack([s * uv[:, 0] - vx, -s * uv[:, 1] + vy + ty])
    sc = V.ScaleCalibration.from_corners(uv, xy)
    # the board centre is the mean of the points here, so t_y is that mean and v_y follows
    assert sc.scale == pytest.approx(s) and sc.max_error < 1e-12
    assert np.allclose(sc.pixel_to_table(uv), xy)


def test_detected_corners_match_ground_truth(board_image):
    img, truth = board_image
    G = V.find_board(img)
    assert G.shape == (9, 9, 2)
    assert np.abs(G.reshape(-1, 2) - truth.board["pixel"]).max() < 0.5
    # canonical order survives a half-turned board
    G2 = V.find_board(np.ascontiguousarray(img[::-1, ::-1]))
    assert np.allclose(G2[0, 0], [639, 479] - G[-1, -1], atol=1e-3)


@pytest.fixture(scope="module")
def views():
    cam = V.scara_camera()
    board = V.calibration_scene()
    cams = V.calibration_views(cam, 8, seed=1, distance=(0.22, 0.32))
    return cam, [board.render(c, seed=k)[0] for k, c in enumerate(cams)]


def test_full_calibration_matches_opencv_directly(views):
    cam, imgs = views
    cal = V.calibrate_camera(imgs)
    obj = np.zeros((81, 1, 3), np.float32)
    obj[:, 0, :2] = np.mgrid[0:9, 0:9].T.reshape(-1, 2) * 0.01
    ip, op = [], []
    for im in imgs:
        g = cv2.cvtColor(im, cv2.COLOR_BGR2GRAY)
        ok, c = cv2.findChessboardCorners(g, (9, 9), flags=cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
        assert ok
        c = cv2.cornerSubPix(g, c, (5, 5), (-1, -1), (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4))
        ip.append(c)
        op.append(obj)
    rms, K, dist, _, _ = cv2.calibrateCamera(op, ip, (640, 480), None, None, flags=cv2.CALIB_FIX_K3)
    assert cal.rms == pytest.approx(rms, rel=1e-3)
    assert np.allclose(cal.K, K, rtol=1e-3)
    assert cal.rms < 0.5
    assert np.allclose(cal.K[[0, 1], [0, 1]], cam.K[[0, 1], [0, 1]], rtol=0.02)


def test_table_pose_and_undistortion(views, board_image, tmp_path):
    cam, imgs = views
    img, truth = board_image
    cal = V.calibrate_camera(imgs).set_table(img)
    xy = cal.pixel_to_table(truth.board["pixel"])
    assert np.abs(xy - truth.board["world"][:, :2]).max() < 0.2e-3    # far better than eq 4's ~1 mm
    pts = np.array([[0.0, 0.08], [0.03, 0.12]])
    assert np.allclose(cal.table_to_pixel(pts), cam.project(np.column_stack([pts, [0, 0]])), atol=0.3)
    H = cal.homography()
    h = H @ [0.0, 0.095, 1.0]
    assert np.allclose(h[:2] / h[2], cal.undistort_points(cal.table_to_pixel([[0.0, 0.095]]))[0], atol=1e-6)
    und = cal.undistort(img)
    G = V.find_board(und).reshape(-1, 2)
    line = G[:9]                                                          # the first row of corners
    resid = np.polyfit(line[:, 0], line[:, 1], 1, full=True)[1][0]
    resid_raw = np.polyfit(V.find_board(img)[0, :, 0], V.find_board(img)[0, :, 1], 1, full=True)[1][0]
    assert resid < resid_raw / 10                                        # straight lines come out straight
    # save / load round trip
    p = V.save_calibration(cal, tmp_path / "cam.json")
    back = V.load_calibration(p)
    assert np.allclose(back.K, cal.K) and np.allclose(back.pixel_to_table([[100, 100]]), cal.pixel_to_table([[100, 100]]))
    sc = V.ScaleCalibration.from_checkerboard(img)
    back = V.load_calibration(V.save_calibration(sc, tmp_path / "sc.json"))
    assert np.allclose(back.pixel_to_table([[1, 2]]), sc.pixel_to_table([[1, 2]]))


def test_load_refuses_foreign_and_future_files(tmp_path):
    (tmp_path / "a.json").write_text('{"hello": 1}')
    with pytest.raises(CalibrationError, match="not a labkit calibration"):
        V.load_calibration(tmp_path / "a.json")
    (tmp_path / "b.json").write_text('{"format": "labkit.vision.calibration", "version": 99, "kind": "scale"}')
    with pytest.raises(CalibrationError, match="version 99"):
        V.load_calibration(tmp_path / "b.json")


def test_no_board_says_how_many_corners_where():
    img, _ = V.worktable(5, seed=0).render(seed=0)
    with pytest.raises(CalibrationError, match=r"found \d+ board corners and \d+ corner-like points \(within x"):
        V.ScaleCalibration.from_checkerboard(img)
    board, _ = V.calibration_scene().render(seed=0)
    with pytest.raises(CalibrationError, match="counts squares, not corners"):
        V.ScaleCalibration.from_checkerboard(board, squares=(9, 9))   # wrong count
    with pytest.raises(InputError):
        V.ScaleCalibration.from_checkerboard(board, squares=(2, 10))
    with pytest.raises(InputError, match="black"):
        V.ScaleCalibration.from_checkerboard(np.zeros_like(board))


def test_calibrate_camera_needs_three_views(views):
    _, imgs = views
    blank, _ = V.Scene().render(seed=0)
    with pytest.raises(CalibrationError, match="at least 3 views; found it in 2 of 3"):
        V.calibrate_camera([imgs[0], imgs[1], blank])
    with pytest.raises(CalibrationError, match=r"images\[2\]"):
        V.calibrate_camera([imgs[0], imgs[1], blank], skip_missing=False)
