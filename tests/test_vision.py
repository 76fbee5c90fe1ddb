"""labkit.vision: detection, colour marker, grasp rectangles, localisation, servoing, pick-and-place, sources.

Oracles: the synthetic scene's ground truth, OpenCV/scipy computed independently, seed 001's tables.
"""

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")
from scipy import ndimage  # noqa: E402

import labkit.vision as V  # noqa: E402
import labkit.cells as C  # noqa: E402
from labkit.errors import HardwareError, InputError  # noqa: E402
from labkit.vision import localisation as L  # noqa: E402


@pytest.fixture(scope="module")
def clean():
    scene = V.worktable(6, defect_rate=0.5, seed=3, boxes=False)
    img, truth = scene.render(seed=0)
    return scene, img, truth


def _match(blobs, gt):
    c = np.array([b.centroid for b in blobs])
    d = np.linalg.norm(c[:, None] - gt[None], axis=-1)
    return d.min(axis=0)


# -- scene -----------------------------------------------------------------------------------
def test_render_is_deterministic_and_bgr_uint8(clean):
    scene, img, truth = clean
    img2, _ = scene.render(seed=0)
    assert img.dtype == np.uint8 and img.shape == (480, 640, 3)
    assert np.array_equal(img, img2)
    assert not np.array_equal(img, scene.render(seed=1, noise=2.0)[0])


def test_camera_projection_matches_opencv():
    cam = V.scara_camera(tilt=(0.05, -0.03), yaw=0.1)
    X = np.random.default_rng(0).uniform([-0.05, 0.05, 0], [0.05, 0.14, 0.03], (50, 3))
    rvec = cv2.Rodrigues(cam.R)[0]
    ref, _ = cv2.projectPoints(X, rvec, cam.t, cam.K, cam.dist)
    assert np.allclose(cam.project(X), ref.reshape(-1, 2), atol=1e-9)
    back = cam.backproject(cam.project(X), z=X[:, 2])
    assert np.allclose(back, X, atol=1e-9)


def test_paper_view_scale():
    cam = V.scara_camera()
    assert cam.scale_at(0) == pytest.approx(0.241e-3, rel=1e-3)
    assert np.allclose(cam.project([0, 0.095, 0]), (340, 212), atol=0.05)   # distortion moves it a little


def test_part_crop_is_seeded_and_defects_show():
    a = V.render_part("disc", seed=5)
    assert a.shape == (90, 90, 3) and a.dtype == np.uint8
    assert np.array_equal(a, V.render_part("disc", seed=5))
    assert not np.array_equal(a, V.render_part("disc", seed=6))
    good = V.render_part("bracket", seed=1, variation=0)
    bad = V.render_part("bracket", defect="spot", seed=1, variation=0)
    assert np.abs(good.astype(int) - bad).max() > 40
    with pytest.raises(InputError):
        V.render_part("gear")


# -- detection ---------------------------------------------------------------------------------
def test_detect_parts_centroids_within_half_pixel(clean):
    _, img, truth = clean
    blobs = V.detect_parts(img)
    assert len(blobs) == len(truth.parts)
    assert _match(blobs, truth.part_pixels()).max() <= 0.5


def test_detect_parts_with_noise_and_blur():
    scene = V.worktable(8, defect_rate=0.5, seed=11, boxes=False)
    img, truth = scene.render(seed=4, noise=2.0, blur=0.7, light_gradient=(0.2, -0.1))
    blobs = V.detect_parts(img)
    assert len(blobs) == 8
    assert _match(blobs, truth.part_pixels()).max() <= 1.0


def test_stages_match_an_independent_scipy_pipeline(clean):
    _, img, _ = clean
    st = V.detection_stages(img, min_area=60)
    g = img[..., ::-1].astype(float) @ [0.299, 0.587, 0.114]
    k = np.array([[1, 2, 1], [0, 0, 0], [-1, -2, -1]], float)
    H = -ndimage.correlate(st["gray"].astype(float), k, mode="nearest")     # OpenCV's sign: d/dy, d/dx
    V_ = -ndimage.correlate(st["gray"].astype(float), k.T, mode="nearest")
    assert np.abs(st["gray"] - g).max() <= 1
    assert np.allclose(st["H"], H) and np.allclose(st["V"], V_)
    assert np.allclose(st["E"], np.hypot(H, V_), atol=1e-3)
    B = (np.hypot(H, V_) > 25) & st["mask"]
    lab, n = ndimage.label(B, structure=np.ones((3, 3)))
    sizes = ndimage.sum(B, lab, range(1, n + 1))
    opened = np.isin(lab, 1 + np.nonzero(sizes >= 60)[0])
    assert np.array_equal(st["opened"], opened)
    assert np.array_equal(st["filled"], ndimage.binary_fill_holes(opened))


def test_blob_properties(clean):
    img = np.full((120, 160, 3), 60, np.uint8)
    cv2.rectangle(img, (40, 50), (99, 69), (200, 200, 200), -1)   # 60 x 20 px
    b = V.detect_parts(img)[0]
    assert b.centroid == pytest.approx((69.5, 59.5), abs=0.01)
    assert abs(np.sin(b.orientation)) < 0.02
    x, y, w, h = b.bbox
    assert x <= 40 and y <= 50 and x + w >= 100 and y + h >= 70
    assert b.area >= 60 * 20
    g = V.grasp_rectangle(b)
    assert (g.w, g.h) == pytest.approx((b.bbox[2], b.bbox[3]), abs=1.5)


@pytest.mark.parametrize("bad, msg", [
    (np.zeros((480, 640, 3), np.uint8), "black"),
    (np.zeros((0, 0, 3), np.uint8), "empty"),
    (np.ones((48, 64, 3), np.float32), "uint8"),
    (np.ones((48, 64), np.uint8), "single-channel"),
    (np.ones((48, 64, 4), np.uint8), "BGRA"),
    ([[1, 2], [3, 4]], "numpy array"),
])
def test_detect_parts_bad_input(bad, msg):
    with pytest.raises(InputError, match=msg):
        V.detect_parts(bad)


def test_empty_table_gives_no_blobs():
    img, _ = V.Scene().render(seed=0, noise=1.5)
    assert V.detect_parts(img) == []


# -- colour marker ---------------------------------------------------------------------------------
@pytest.mark.parametrize("space", ["rgb", "hsv"])
def test_marker_from_histogram_thresholds(space):
    scene = V.worktable(5, seed=7, marker=(0.01, 0.09))
    img, truth = scene.render(seed=1, noise=1.5)
    u, v = np.round(truth.marker["pixel"]).astype(int)
    th = V.marker_thresholds(img[v - 5:v + 6, u - 5:u + 6], space=space)
    blob = V.detect_marker(img, th, space)
    assert np.linalg.norm(np.array(blob.centroid) - truth.marker["pixel"]) < 0.3
    hist = V.channel_histograms(img, V.colour_mask(img, th, space), space)
    assert hist.sum(axis=1)[0] == blob.area or hist.sum(axis=1)[0] >= blob.area


def test_hue_thresholds_wrap_through_red():
    img = np.zeros((20, 20, 3), np.uint8)
    img[:, :10] = (30, 20, 230)   # hue ~ 177
    img[:, 10:] = (20, 40, 230)   # hue ~ 3
    th = V.marker_thresholds(img, space="hsv")
    assert th[0, 0] > th[0, 1]
    assert V.colour_mask(img, th, "hsv").all()
    assert not V.colour_mask(np.full((10, 10, 3), (200, 100, 20), np.uint8), th, "hsv").any()


# -- grasp rectangles --------------------------------------------------------------------------------
def test_adjustments_reach_the_target():
    gr = V.GraspRect(100, 100, 0.3, 10, 30)
    tg = V.GraspRect(130.5, 80, -0.2, 10, 30)
    acts = V.adjustment_actions(gr, tg)
    assert [a for a, _ in acts] == ["right", "up", "ccw"]
    x, y, th = V.apply_actions(gr, acts)
    assert (x, y, th) == pytest.approx((130.5, 80, -0.2))
    steps = V.adjustment_actions(gr, tg, step_px=2, step_rad=0.05)
    assert steps == [("right", 15), ("up", 10), ("ccw", 10)]
    # a rectangle turned by almost pi needs only a small turn
    assert V.adjustment_actions((0, 0, 1.5), (0, 0, -1.5)) == [("cw", pytest.approx(np.pi - 3.0))]
    assert V.adjustment_actions(tg, tg) == []


def test_grasp_rectangle_of_a_bracket():
    scene = V.Scene([V.Part("bracket", (0.0, 0.09), 0.5, 0.018, seed=1)])
    img, truth = scene.render(seed=0)
    g = V.grasp_rectangle(V.detect_parts(img)[0])
    # image y points down, the world y up: a part turned +0.5 rad appears at theta = -0.5
    assert g.theta == pytest.approx(-0.5, abs=0.03)
    # the edge ring of the Sobel pipeline makes the blob about 2 px larger on every side
    assert g.w == pytest.approx(0.018 / 0.241e-3 + 4, abs=2.5) and g.h == pytest.approx(0.009 / 0.241e-3 + 4, abs=2.5)


# -- localisation (seed 001) ----------------------------------------------------------------------------
def test_table_4_1_reproduced_with_fitted_distance():
    d = L.fit_camera_distance(L.TABLE_4_1_BOXES, L.TABLE_4_1_CALCULATED)
    assert d == pytest.approx(0.72, abs=0.005)
    C = L.one_camera_offset(L.TABLE_4_1_BOXES, d)
    assert np.abs(C[:, 1] - L.TABLE_4_1_CALCULATED[:, 1]).max() < 1e-3
    assert np.abs(C - L.TABLE_4_1_CALCULATED).max() < 4e-3          # rows 5, 8, 9 disagree with their boxes
    printed = L.one_camera_offset(L.TABLE_4_1_BOXES, d, convention="printed")
    assert np.allclose(printed, -C)
    err = np.abs(C - L.TABLE_4_2_MEASURED)                            # Table 4.2: max error ~ 0.013 m
    assert err.max() == pytest.approx(0.013, abs=0.003)


def test_eqs_3_8_to_3_10():
    c = L.box_centre([[100, 140, 200, 260]])
    assert np.allclose(c, [[120, 230]])
    assert np.allclose(L.pixel_to_camera([320, 240]), [0, 0])
    assert np.allclose(L.pixel_to_camera([640, 480]), [0.535, 0.40125])
    assert np.allclose(L.camera_to_robot([0.1, 0.2]), [0.45, -0.34, 0.5])
    with pytest.raises(InputError):
        L.box_centre([10, 5, 0, 1])


def test_fov_model_is_a_pinhole_with_another_focal_length():
    cam = V.CameraModel.look_down((0, 0, 0.72), f=L.fov_focal(), principal=(320, 240))
    P = np.array([[0.2, -0.1, 0.0], [-0.3, 0.2, 0.0]])
    box = L.project_box(cam, P, 0.01)
    C = L.one_camera_offset(box, d=0.72 - 0.01 * 0 , frame=(640, 480))
    # the box centre of a cube projects a little off its centre; 3 mm is the perspective of the cube's height
    assert np.abs(C - P[:, :2] * [1, -1]).max() < 4e-3
    # with the true pinhole focal length, the FOV model errs in proportion to the offset
    cam2 = V.CameraModel.look_down((0, 0, 0.72), f=L.pinhole_focal(), principal=(320, 240))
    C2 = L.one_camera_offset(L.project_box(cam2, P, 0.0), 0.72)
    ratio = L.pinhole_focal() / L.fov_focal()
    assert np.allclose(C2, P[:, :2] * [1, -1] * ratio, atol=1e-6)
    pin = L.pinhole_locate(L.project_box(cam2, P, 0.0), cam2.K, 0.72)
    assert np.allclose(pin[:, :2], P[:, :2] * [1, -1], atol=1e-9)


def test_two_camera_model_solves_the_coupled_distances_exactly():
    f = L.fov_focal()
    top = V.CameraModel.look_down((0, 0, 0), f=f)                        # camera frame = world, looking down -z
    rng = np.random.default_rng(2)
    H, D = 0.35, 0.6
    for _ in range(5):
        X = rng.uniform(-0.1, 0.1)
        Y = rng.uniform(-0.1, 0.2)
        Z = rng.uniform(0.6, 0.9)
        # top camera (axes x, y, depth z); side camera at (0, -D, H) looking along +y, portrait:
        # its image's long axis (N1 = 640 px) runs along +z, the short one (480) along +x
        t = np.tan(L.THETA / L.N_DIAGONAL)
        bt = [320 + X / (Z * t) - 5, 320 + X / (Z * t) + 5, 240 + Y / (Z * t) - 5, 240 + Y / (Z * t) + 5]
        d2 = Y + D
        bs = [240 + X / (d2 * t) - 4, 240 + X / (d2 * t) + 4, 320 + (Z - H) / (d2 * t) - 4, 320 + (Z - H) / (d2 * t) + 4]
        P, info = L.two_camera_locate(bt, bs, H, D)
        assert np.allclose(P, [X, Y, Z], atol=1e-12)
        assert info["d2"] == pytest.approx(d2) and info["x_side"] == pytest.approx(X)
    _ = top


# -- servoing and pick-and-place ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def calibrated():
    cam = V.scara_camera()
    board = V.calibration_scene()
    views = V.calibration_views(cam, 6, seed=0, distance=(0.22, 0.32))
    cal = V.calibrate_camera([board.render(c, seed=k)[0] for k, c in enumerate(views)])
    cal.set_table(board.render(cam)[0])
    return cam, cal


def test_servo_brings_tcp_within_1mm_in_3_iterations(calibrated):
    cam, cal = calibrated
    scene = V.worktable(4, seed=5, marker=(0.0, 0.06))
    robot = C.SimScara(scene=scene, joint_offset=np.deg2rad([-1.0, 1.0]), backlash=np.deg2rad(0.6),
                       tcp_offset=(0.0005, -0.0003))
    camera = V.SyntheticCamera(scene, cam, noise=1.0)
    robot.move_to(0.0, 0.1)
    img = camera.read()
    u, v = np.round(camera.last_truth.marker["pixel"]).astype(int)
    th = V.marker_thresholds(img[v - 5:v + 6, u - 5:u + 6], space="hsv")
    observe = C.marker_observer(camera, th, cal.pixel_to_table, scene.marker.height, "hsv")
    for target in [(0.02, 0.08), (-0.03, 0.11), (0.04, 0.06)]:
        robot.move_to(0.0, 0.1)
        res = C.servo_to(robot, target, observe, iterations=3)
        assert res.errors[0] > 1e-3                               # open loop misses by more than 1 mm
        assert np.linalg.norm(robot.tcp - target) < 1e-3          # true error after <= 3 corrections
        assert res.iterations <= 3


def test_eq5_sign():
    from labkit.robots import ParallelScara
    m = ParallelScara()
    d = C.tcp_correction(m, (0.0, 0.1), (0.001, 0.1))
    assert np.allclose(d, -(m.ikine_geometric([0.0, 0.1]) - m.ikine_geometric([0.001, 0.1])))


def test_pick_and_place_sorts_every_part(calibrated):
    cam, cal = calibrated
    scene = V.worktable(6, seed=9, defect_rate=0.3)
    robot = C.SimScara(scene=scene)
    camera = V.SyntheticCamera(scene, cam)
    boxes = [b.position for b in scene.boxes]
    plan = C.pick_and_place(robot, camera, cal.pixel_to_table, boxes, mask=scene.work_mask(cam),
                            choose_box=lambda i, b: i % 2)
    assert len(plan) == 6
    assert all(any(b.contains(p.position) for b in scene.boxes) for p in scene.parts)
    verbs = [a for a, _ in robot.log]
    assert verbs[-1] == "home" and verbs.count("pick") == 6 and verbs.count("place") == 6
    assert V.detect_parts(camera.read(), mask=scene.work_mask(cam)) == []


def test_pick_and_place_with_scale_calibration_and_hardware_robot_if_present(calibrated):
    cam, _ = calibrated
    sc = V.ScaleCalibration.from_checkerboard(V.calibration_scene().render(cam)[0])
    scene = V.worktable(4, seed=1)
    plan = C.plan_pick_and_place(scene.render(cam)[0], sc.pixel_to_table, [(0.07, 0.095)],
                                 mask=scene.work_mask(cam))
    truth = np.array([p.position for p in scene.parts])
    got = np.array([s["robot"] for s in plan])
    assert np.linalg.norm(got[:, None] - truth[None], axis=-1).min(axis=0).max() < 1.2e-3   # eq 4: ~1 mm
    try:
        from labkit.hardware import load_robot
    except ImportError:
        pytest.skip("labkit.hardware.load_robot not available yet")
    from pathlib import Path
    cfg = Path(__file__).resolve().parents[1] / "hardware" / "parallel_scara.toml"
    if not cfg.exists():
        pytest.skip("hardware/parallel_scara.toml not present")
    robot = load_robot(str(cfg), backend="mock")
    try:
        done = C.pick_and_place(robot, V.SyntheticCamera(scene, cam), sc.pixel_to_table, [(0.07, 0.095)],
                                mask=scene.work_mask(cam))
        assert len(done) == 4
        assert np.allclose(np.asarray(robot.position)[:2], robot.model.home_p, atol=2e-3)   # back home
    finally:
        getattr(robot, "close", lambda: None)()


def test_sim_robot_refuses_unreachable_moves():
    from labkit.errors import UnreachableError
    r = C.SimScara()
    with pytest.raises(UnreachableError):
        r.move_to(0.5, 0.5)
    with pytest.raises(HardwareError):
        r.move_joints([10.0, 0.0])


# -- sources ----------------------------------------------------------------------------------------------
def test_missing_camera_suggests_the_synthetic_one():
    with pytest.raises(HardwareError, match="SyntheticCamera"):
        V.open_camera("/dev/video99")
    with pytest.raises(HardwareError, match="SyntheticCamera"):
        V.open_camera("/nonexistent/folder/clip.mp4")


def test_image_folder_and_video_file(tmp_path):
    cam = V.SyntheticCamera(V.worktable(3, seed=0), seed=0)
    frames = [cam.read() for _ in range(3)]
    for k, f in enumerate(frames):
        cv2.imwrite(str(tmp_path / f"frame{k}.png"), f)
    with V.open_camera(tmp_path) as src:
        got = list(src)
    assert len(got) == 3 and all(np.array_equal(a, b) for a, b in zip(got, frames))
    vid = tmp_path / "clip.avi"
    w = cv2.VideoWriter(str(vid), cv2.VideoWriter_fourcc(*"MJPG"), 10, (640, 480))
    if not w.isOpened():
        pytest.skip("no video writer backend")
    for f in frames:
        w.write(f)
    w.release()
    with V.open_camera(vid) as src:
        got = list(src)
    assert len(got) == 3 and np.abs(got[0].astype(int) - frames[0]).mean() < 3
