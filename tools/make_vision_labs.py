"""Write the vision tutorials and labs: notebooks/05-07_*, solutions/lab05-07_*.

    python tools/make_vision_labs.py [--check]   (writes into this repository)

Uses tools/make_labs.py's Builder so the nbgrader metadata matches the kinematics labs.
"""
import importlib.util
import os
import sys
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("make_labs", ROOT / "tools" / "make_labs.py")
ml = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ml)
Builder, RAISES = ml.Builder, ml.RAISES_HELPER

SETUP = """
import numpy as np
import cv2
import matplotlib
import matplotlib.pyplot as plt
import labkit.vision as V
from labkit.errors import InputError, CalibrationError, HardwareError
np.set_printoptions(precision=4, suppress=True)
"""


# ---------------------------------------------------------------------------------------------
def tutorial05():
    b = Builder("t05", graded=False)
    b.md("""
    # 05 · Camera calibration for the parallel SCARA

    **Robot:** seed 002's small parallel SCARA, with a USB camera looking down at its table.

    **You will see**
    - a synthetic camera and worktable with ground truth, so nothing here needs a real camera;
    - the paper's checkerboard *scale calibration* (seed 002, eq 4, Figs 8–9) and its error map;
    - a full OpenCV calibration (intrinsics + lens distortion) and how much better it maps pixels to the table;
    - saving and loading a calibration.
    """)
    b.code(SETUP)
    b.md("""
    ## The camera and the board

    `V.scara_camera()` is a pinhole camera with barrel distortion placed as in the paper: about
    0.241 mm per pixel on the table, the board centre (x = 0, y = t_y = 95 mm) near pixel (340, 212).
    The board has 10 × 10 squares of 10 mm, so 9 × 9 inner corners.
    """)
    b.code("""
    cam = V.scara_camera()
    print(cam)
    board_scene = V.calibration_scene()
    img, truth = board_scene.render(cam, seed=0)
    corners = V.find_board(img)            # findChessboardCorners + cornerSubPix, canonical order
    print(corners.shape, 'max corner error vs ground truth:',
          np.abs(corners.reshape(-1, 2) - truth.board['pixel']).max().round(3), 'px')
    plt.imshow(img[..., ::-1]); plt.plot(*corners.reshape(-1, 2).T, 'r+'); plt.title('Fig 8a: the board'); plt.show()
    """)
    b.md("""
    ## Eq 4: one scale, one offset

    Seed 002 writes x = s_c x_im − v_x and y = −s_c y_im + v_y + t_y (eq 4). `ScaleCalibration`
    fits s_c, v_x, v_y to all 81 detected corners by least squares (t_y is where the board was placed).
    """)
    b.code("""
    sc = V.ScaleCalibration.from_checkerboard(img, squares=(10, 10), square_size=0.010)
    print(sc)
    print('board centre pixel (paper: 340, 212):', sc.centre_pixel.round(2))
    print('Fig 9 max error: %.3f mm (paper: 0.9 mm)' % (sc.max_error * 1e3))
    """)
    b.code("""
    err = sc.pixel_to_table(sc.corners_px) - sc.corners_table
    plt.quiver(*sc.corners_px.T, err[:, 0], -err[:, 1], np.linalg.norm(err, axis=1) * 1e3, angles='xy')
    plt.gca().invert_yaxis(); plt.colorbar(label='error (mm)'); plt.title('Fig 9: eq 4 error at each corner')
    plt.show()
    """)
    b.md("""
    The errors grow towards the board's corners: eq 4 ignores the lens's radial distortion. The
    paper says so and points to a full calibration — which OpenCV offers.

    ## Full calibration: intrinsics + distortion

    A full calibration needs several views of the board from different angles. The synthetic
    camera can move around the board (`calibration_views`).
    """)
    b.code("""
    views = V.calibration_views(cam, 8, seed=0, distance=(0.22, 0.32))
    imgs = [board_scene.render(c, seed=k)[0] for k, c in enumerate(views)]
    cal = V.calibrate_camera(imgs)
    print(cal)
    print('true K:', cam.K[0, 0], cam.K[1, 1], cam.K[0, 2], cam.K[1, 2], ' true dist:', cam.dist)
    print('per-view RMS (px):', np.round(cal.per_view, 3))
    fig, ax = plt.subplots(1, 4, figsize=(12, 2.5))
    for a, im in zip(ax, imgs[:4]):
        a.imshow(im[..., ::-1]); a.axis('off')
    plt.show()
    """)
    b.md("""
    One view of the board lying on the table fixes the table's pose (`set_table`); then pixels map
    to table metres through the lens model — on the table (z = 0) or on any plane above it.
    """)
    b.code("""
    cal.set_table(img)
    full = np.linalg.norm(cal.pixel_to_table(truth.board['pixel']) - truth.board['world'][:, :2], axis=1)
    print('max table error: eq 4 %.3f mm, full calibration %.3f mm' % (sc.max_error * 1e3, full.max() * 1e3))
    und = cal.undistort(img)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].imshow(img[..., ::-1]); ax[0].set_title('as captured')
    ax[1].imshow(und[..., ::-1]); ax[1].set_title('undistorted')
    plt.show()
    """)
    b.md("""
    ## Saving, loading, and what goes wrong

    Calibrations are JSON files with a format name and a version. When the board is not in view,
    the error says how many corners were found and where.
    """)
    b.code("""
    import tempfile, os
    path = os.path.join(tempfile.mkdtemp(), 'camera.json')
    V.save_calibration(cal, path)
    back = V.load_calibration(path)
    print(back)
    try:
        V.ScaleCalibration.from_checkerboard(V.worktable(4, seed=0).render(cam)[0])
    except CalibrationError as exc:
        print('CalibrationError:', exc)
    """)
    return b.notebook()


def lab05():
    b = Builder("lab05", graded=True)
    b.md("""
    # Lab 05 · Camera calibration (graded)

    **Robot:** seed 002's parallel SCARA and its overhead camera (all synthetic: no camera needed).

    **Objectives** — after this lab you can
    1. implement seed 002's pixel → table transform (eq 4);
    2. fit its parameters s_c, v_x, v_y to detected checkerboard corners;
    3. evaluate it as in Fig 9 and compare it with a full OpenCV calibration;
    4. compute a reprojection error by hand.

    Points: 15 (13 autograded, 2 for the reflection). Units are SI: metres, pixels, radians.
    """)
    b.code(SETUP + "\n" + RAISES)
    b.code("""
    cam = V.scara_camera()
    board_scene = V.calibration_scene()
    img, truth = board_scene.render(cam, seed=0)
    corners_px = V.find_board(img).reshape(-1, 2)                 # (81, 2) detected corners
    corners_table = truth.board['world'][:, :2]                   # (81, 2) where they really are, m
    print(corners_px[:3], corners_table[:3])
    """)
    b.md("""
    ## Q1 (2 points) · eq 4

    Seed 002, eq 4: x = s_c x_im − v_x, y = −s_c y_im + v_y + t_y. Write `px2xy(uv, sc, v_x, v_y, t_y)`
    for `uv` of shape (..., 2) pixels, returning (..., 2) metres. (Why the minus sign in front of
    s_c y_im? Look at which way the image's rows run.)
    """)
    b.answer("px2xy", """
    def px2xy(uv, sc, v_x, v_y, t_y):
        uv = np.asarray(uv, dtype=float)
        ### BEGIN SOLUTION
        x = sc * uv[..., 0] - v_x
        y = -sc * uv[..., 1] + v_y + t_y
        return np.stack([x, y], axis=-1)
        ### END SOLUTION
    """)
    b.test("test_px2xy", 2, """
    sc = 0.241e-3
    out = px2xy([340, 212], sc, sc * 340, sc * 212, 0.095)
    assert np.allclose(out, [0.0, 0.095]), out      # the paper's board centre
    assert px2xy(np.zeros((4, 5, 2)), sc, 0, 0, 0).shape == (4, 5, 2)
    """, """
    ref = V.ScaleCalibration(0.25e-3, 0.08, 0.05, 0.1)
    uv = np.random.default_rng(1).uniform(0, 640, (7, 2))
    assert np.allclose(px2xy(uv, 0.25e-3, 0.08, 0.05, 0.1), ref.pixel_to_table(uv))
    """)
    b.md("""
    ## Q2 (3 points) · fit eq 4 to the corners

    Write `fit_scale(corners_px, corners_table, t_y)` returning `(sc, v_x, v_y)` by linear least
    squares over all corners: unknowns s_c, v_x and v_y in x_i = s_c u_i − v_x, y_i = −s_c v_i + v_y + t_y.
    (Stack both equations of every corner into one system; `np.linalg.lstsq`.)
    """)
    b.answer("fit_scale", """
    def fit_scale(corners_px, corners_table, t_y):
        uv = np.asarray(corners_px, float).reshape(-1, 2)
        xy = np.asarray(corners_table, float).reshape(-1, 2)
        ### BEGIN SOLUTION
        n = len(uv)
        A = np.zeros((2 * n, 3))
        A[:n, 0], A[:n, 1] = uv[:, 0], -1.0
        A[n:, 0], A[n:, 2] = -uv[:, 1], 1.0
        rhs = np.concatenate([xy[:, 0], xy[:, 1] - t_y])
        (sc, v_x, v_y), *_ = np.linalg.lstsq(A, rhs, rcond=None)
        return sc, v_x, v_y
        ### END SOLUTION
    """)
    b.test("test_fit_scale", 3, """
    sc, v_x, v_y = fit_scale(corners_px, corners_table, 0.095)
    print(sc * 1e3, 'mm/px;', v_x / sc, v_y / sc, 'px')
    assert 0.23e-3 < sc < 0.25e-3
    assert abs(v_x / sc - 340) < 2 and abs(v_y / sc - 212) < 2
    """, """
    ref = V.ScaleCalibration.fit(corners_px, corners_table)
    assert np.allclose(fit_scale(corners_px, corners_table, 0.095), (ref.scale, ref.v_x, ref.v_y), rtol=1e-6)
    rng = np.random.default_rng(7)
    uv = rng.uniform(0, 640, (20, 2))
    xy = np.column_stack([3e-4 * uv[:, 0] - 0.09, -3e-4 * uv[:, 1] + 0.06 + 0.12])
    assert np.allclose(fit_scale(uv, xy, 0.12), (3e-4, 0.09, 0.06))
    """)
    b.md("""
    ## Q3 (2 points) · Fig 9

    Write `max_error(pred, true)`: the largest Euclidean distance (m) between corresponding rows of
    two (N, 2) arrays — seed 002's evaluation (the paper reports 0.9 mm).
    """)
    b.answer("max_error", """
    def max_error(pred, true):
        ### BEGIN SOLUTION
        return float(np.linalg.norm(np.asarray(pred, float) - np.asarray(true, float), axis=-1).max())
        ### END SOLUTION
    """)
    b.test("test_max_error", 2, """
    ref = V.ScaleCalibration.fit(corners_px, corners_table)
    e = max_error(ref.pixel_to_table(corners_px), corners_table)
    print('eq 4 max error: %.3f mm' % (e * 1e3))
    assert 0.5e-3 < e < 1.3e-3
    """, """
    assert max_error([[0, 0], [3, 4]], [[0, 0], [0, 0]]) == 5.0
    assert max_error([[1, 1]], [[1, 1]]) == 0.0
    """)
    b.md("""
    ## Q4 (3 points) · a full calibration does better

    `V.calibrate_camera(images)` wraps `findChessboardCorners` + `cornerSubPix` + `calibrateCamera`.
    Write `full_table_error(images, table_image, truth)`: calibrate from `images`, fix the table pose
    from `table_image` (`set_table`), and return the max table error (m) at the true corner pixels
    `truth.board['pixel']` against `truth.board['world'][:, :2]`.
    """)
    b.code("""
    views = V.calibration_views(cam, 8, seed=0, distance=(0.22, 0.32))
    images = [board_scene.render(c, seed=k)[0] for k, c in enumerate(views)]
    """)
    b.answer("full_table_error", """
    def full_table_error(images, table_image, truth):
        ### BEGIN SOLUTION
        cal = V.calibrate_camera(images).set_table(table_image)
        xy = cal.pixel_to_table(truth.board['pixel'])
        return float(np.linalg.norm(xy - truth.board['world'][:, :2], axis=-1).max())
        ### END SOLUTION
    """)
    b.test("test_full_table_error", 3, """
    e_full = full_table_error(images, img, truth)
    print('full calibration: %.3f mm' % (e_full * 1e3))
    assert e_full < 0.3e-3
    """, """
    # another lens: stronger distortion; eq 4 gets worse, the full model does not
    cam2 = V.scara_camera(dist=(-0.35, 0.15, 0, 0, 0))
    img2, truth2 = board_scene.render(cam2, seed=3)
    imgs2 = [board_scene.render(c, seed=k)[0] for k, c in enumerate(V.calibration_views(cam2, 6, seed=4, distance=(0.22, 0.32)))]
    e2 = full_table_error(imgs2, img2, truth2)
    assert e2 < 0.3e-3
    assert e2 < V.ScaleCalibration.from_checkerboard(img2).max_error / 4
    """)
    b.md("""
    ## Q5 (3 points) · reprojection error by hand

    `calibrateCamera` reports an RMS reprojection error. Write `rms_reprojection(obj, img_pts, R, t, K, dist)`:
    project the board points `obj` (N, 3) m with rotation `R` (3×3), translation `t` (3,), `K` and `dist`
    (use `cv2.projectPoints`, which wants a Rodrigues vector) and return
    sqrt(mean over points of the squared pixel distance to `img_pts` (N, 2)).
    """)
    b.answer("rms_reprojection", """
    def rms_reprojection(obj, img_pts, R, t, K, dist):
        ### BEGIN SOLUTION
        rvec = cv2.Rodrigues(np.asarray(R, float))[0]
        p, _ = cv2.projectPoints(np.asarray(obj, float).reshape(-1, 3), rvec, np.asarray(t, float), K, dist)
        d = p.reshape(-1, 2) - np.asarray(img_pts, float).reshape(-1, 2)
        return float(np.sqrt(np.mean(np.sum(d ** 2, axis=1))))
        ### END SOLUTION
    """)
    b.test("test_rms_reprojection", 3, """
    cal = V.calibrate_camera(images)
    G = V.find_board(images[0])
    obj = V.board_points(G.shape[:2], 0.010).reshape(-1, 3)
    R0, t0 = cal.views[0]
    r = rms_reprojection(obj, G.reshape(-1, 2), R0, t0, cal.K, cal.dist)
    print(r, cal.per_view[0])
    assert abs(r - cal.per_view[0]) < 1e-6
    """, """
    # the exact camera reprojects the true corners with zero error
    obj = truth.board['world']
    assert rms_reprojection(obj, truth.board['pixel'], cam.R, cam.t, cam.K, cam.dist) < 1e-9
    assert abs(rms_reprojection(obj, truth.board['pixel'] + [3, 4], cam.R, cam.t, cam.K, cam.dist) - 5) < 1e-9
    """)
    b.written("reflection", 2, """
    ## Reflection (2 points)

    Eq 4 has no rotation and no distortion term, yet the paper found 0.9 mm "sufficient". For the
    SCARA's electromagnet picking 14 mm parts, when is eq 4 enough, and what would make you switch to
    the full calibration (think about the marker plane above the table, a tilted camera, the image corners)?

    *Model answer:* eq 4 is enough when the camera looks straight down, parts are much larger than the
    ~1 mm error and everything lies in the calibrated plane. A tilted camera (the scale varies across the
    image), strong distortion at the image corners, or points on another plane (the TCP marker 30 mm above
    the table, which needs its own calibration: the paper's px2xy_det) call for the full model, which
    maps any plane through K, the distortion and the table pose.
    """)
    return b.notebook()


# ---------------------------------------------------------------------------------------------
def tutorial06():
    b = Builder("t06", graded=False)
    b.md("""
    # 06 · Detection, colour marker, TCP correction and pick-and-place

    **Robot:** seed 002's parallel SCARA, electromagnet gripper, overhead camera.

    **You will see**
    - the paper's Sobel detection pipeline stage by stage (seed 002 Fig 6, Appendix Fig A.5);
    - colour thresholds from a histogram of the TCP marker (Figs 11–13) in RGB and HSV;
    - grasp rectangles (x, y, θ, h, w) and the six adjustment actions (seed 000 Fig 15);
    - the visual TCP correction (eq 5, Fig 10) against backlash and assembly errors;
    - the complete pick-and-place loop (Fig A.1) on a simulated SCARA.
    """)
    b.code(SETUP)
    b.code("""
    scene = V.worktable(6, defect_rate=0.3, seed=4, marker=(0.0, 0.0293))   # arm at home, marker out of view
    cam = V.scara_camera()
    img, truth = scene.render(cam, seed=0, noise=1.0)
    st = V.detection_stages(img, mask=scene.work_mask(cam))
    names = ['gray', 'mask', 'H', 'V', 'E', 'B', 'opened', 'filled']
    fig, ax = plt.subplots(2, 4, figsize=(14, 5.5))
    for a, n in zip(ax.ravel(), names):
        a.imshow(np.abs(st[n]) if n in 'HV' else st[n], cmap='gray'); a.set_title(n); a.axis('off')
    plt.suptitle('Fig 6: the detection pipeline'); plt.show()
    """)
    b.code("""
    blobs = V.detect_parts(img, mask=scene.work_mask(cam))
    gt = truth.part_pixels()
    for bl in blobs:
        d = np.linalg.norm(gt - bl.centroid, axis=1).min()
        print(bl, ' error vs truth %.3f px' % d)
    plt.imshow(img[..., ::-1])
    for bl in blobs:
        g = V.grasp_rectangle(bl)
        c = np.vstack([g.corners(), g.corners()[:1]])
        plt.plot(c[:, 0], c[:, 1], 'y-'); plt.plot(*bl.centroid, 'r+')
    plt.title('Fig 7 + grasp rectangles'); plt.show()
    """)
    b.md("""
    ## The colour marker

    A patch inside the pink marker gives the histogram (Fig 11b); the thresholds keep its central 99 %.
    Each band gives a mask, and their product is the marker (Fig 12–13).
    """)
    b.code("""
    scene.marker.position = (0.0, 0.07)            # move the arm over the table
    img_m, truth_m = scene.render(cam, seed=0, noise=1.0)
    u, v = np.round(truth_m.marker['pixel']).astype(int)
    patch = img_m[v - 5:v + 6, u - 5:u + 6]
    for space in ('rgb', 'hsv'):
        th = V.marker_thresholds(patch, space=space)
        m = V.detect_marker(img_m, th, space)
        print(space, th.tolist(), ' centroid', np.round(m.centroid, 2), ' truth', truth_m.marker['pixel'].round(2))
    h = V.channel_histograms(patch, space='rgb')
    for k, c in enumerate('rgb'):
        plt.plot(h[k], c)
    plt.title('Fig 11b: histogram of the marker'); plt.show()
    """)
    b.md("""
    ## Grasp rectangle adjustments (seed 000 §5.3)

    Six actions — left/right, up/down, cw/ccw — bring the gripper's rectangle onto the part's.
    """)
    b.code("""
    target = V.grasp_rectangle(blobs[0])
    gripper = V.GraspRect(320, 240, 0.0, 20, 40)
    acts = V.adjustment_actions(gripper, target, step_px=2, step_rad=np.deg2rad(5))
    print(target.as_tuple())
    print(acts)
    """)
    b.md("""
    ## Visual TCP correction (eq 5)

    The simulated SCARA has a 1° assembly offset on each motor, 0.6° backlash and a bent arm.
    Open loop it misses by ~2 mm; each correction moves the commanded angles by
    invKin(wanted) − invKin(seen). The marker is 30 mm above the table, so the full calibration maps it
    in its own plane.
    """)
    b.code("""
    board = V.calibration_scene()
    cal = V.calibrate_camera([board.render(c, seed=k)[0] for k, c in enumerate(V.calibration_views(cam, 6, seed=0, distance=(0.22, 0.32)))])
    cal.set_table(board.render(cam)[0])
    robot = V.SimScara(scene=scene, joint_offset=np.deg2rad([-1.0, 1.0]), backlash=np.deg2rad(0.6), tcp_offset=(0.0005, -0.0003))
    camera = V.SyntheticCamera(scene, cam, noise=1.0)
    th = V.marker_thresholds(patch, space='hsv')
    observe = V.marker_observer(camera, th, cal.pixel_to_table, scene.marker.height, 'hsv')
    for target in [(0.02, 0.08), (-0.03, 0.11), (0.04, 0.06)]:
        res = V.servo_to(robot, target, observe, iterations=3)
        print(target, 'observed errors (mm):', np.round(np.array(res.errors) * 1e3, 3),
              ' true final error %.3f mm' % (np.linalg.norm(robot.tcp - target) * 1e3))
    """)
    b.md("""
    ## Pick-and-place (Fig A.1)

    Detect every part, convert to robot coordinates, visit each, magnet on, move to a box, magnet off,
    and return home. The same loop drives `labkit.hardware`'s robot on the mock GPIO.
    """)
    b.code("""
    robot.home()
    plan = V.pick_and_place(robot, camera, cal.pixel_to_table, [bx.position for bx in scene.boxes],
                            mask=scene.work_mask(cam))
    print(len(plan), 'parts moved; all in a box:', all(any(bx.contains(p.position) for bx in scene.boxes) for p in scene.parts))
    after, _ = scene.render(cam, seed=1)
    plt.imshow(after[..., ::-1]); plt.title('after sorting'); plt.show()
    print(robot.log[:6], '...', robot.log[-1])
    """)
    return b.notebook()


def lab06():
    b = Builder("lab06", graded=True)
    b.md("""
    # Lab 06 · Detection, colour marker, TCP correction, pick-and-place (graded)

    **Robot:** seed 002's parallel SCARA (simulated), its overhead camera (synthetic).

    **Objectives** — after this lab you can
    1. compute the Sobel gradient magnitude of seed 002's detector (Fig A.5 lines 14–17);
    2. turn the thresholded edges into part centroids (area opening, hole filling, blobs);
    3. find the TCP marker with per-channel thresholds (Figs 11–13);
    4. apply the visual TCP correction of eq 5 with the right sign;
    5. write the pick-and-place loop of Fig A.1 against a robot protocol.

    Points: 16 (14 autograded, 2 for the reflection).
    """)
    b.code(SETUP + "\n" + RAISES)
    b.code("""
    cam = V.scara_camera()
    scene = V.worktable(6, defect_rate=0.3, seed=4, marker=(0.0, 0.0293))   # the arm at home: marker out of view
    img, truth = scene.render(cam, seed=0, noise=1.0)
    mask = scene.work_mask(cam)
    gray = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    scene.marker.position = (0.0, 0.07)                                     # the arm over the table
    img_m, truth_m = scene.render(cam, seed=0, noise=1.0)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4)); ax[0].imshow(img[..., ::-1]); ax[1].imshow(img_m[..., ::-1]); plt.show()
    """)
    b.md("""
    ## Q1 (3 points) · gradient magnitude

    Write `gradient_magnitude(gray)`: Sobel responses H (horizontal edges) and V (vertical edges) of a
    uint8 grey image with the 3×3 kernel [[1, 2, 1], [0, 0, 0], [−1, −2, −1]] and its transpose, then
    E = sqrt(H² + V²) as float (H, W). Replicate the border pixels.
    """)
    b.answer("gradient_magnitude", """
    def gradient_magnitude(gray):
        g = np.asarray(gray, dtype=np.float32)
        ### BEGIN SOLUTION
        H = cv2.Sobel(g, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE)
        Vv = cv2.Sobel(g, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE)
        return np.sqrt(H ** 2 + Vv ** 2)
        ### END SOLUTION
    """)
    b.test("test_gradient_magnitude", 3, """
    E = gradient_magnitude(gray)
    assert E.shape == gray.shape
    step = np.zeros((10, 10), np.uint8); step[:, 5:] = 100
    assert np.isclose(gradient_magnitude(step)[5, 5], 400)       # 1 + 2 + 1 times the step
    """, """
    assert np.allclose(E, V.detection_stages(img, mask)['E'], atol=1e-3)
    other, _ = V.worktable(4, seed=21).render(cam, seed=5, noise=2)
    g2 = cv2.cvtColor(other, cv2.COLOR_BGR2GRAY)
    assert np.allclose(gradient_magnitude(g2), V.detection_stages(other)['E'], atol=1e-3)
    """)
    b.md("""
    ## Q2 (3 points) · from edges to centroids

    Write `part_centroids(E, mask, threshold=25, min_area=60)` returning an (n, 2) float array of blob
    centroids (x, y) px: B = (E > threshold) & mask; drop 8-connected regions of B smaller than
    `min_area` pixels (area opening); fill the holes; then the centroid of each remaining 8-connected
    region larger than `2 * min_area`. Sort the rows by x. An empty table gives shape (0, 2).
    (`cv2.connectedComponentsWithStats`, `scipy.ndimage.binary_fill_holes` may help.)
    """)
    b.answer("part_centroids", """
    from scipy import ndimage

    def part_centroids(E, mask, threshold=25, min_area=60):
        ### BEGIN SOLUTION
        B = ((np.asarray(E) > threshold) & np.asarray(mask, bool)).astype(np.uint8)
        n, lab, stats, _ = cv2.connectedComponentsWithStats(B, connectivity=8)
        keep = stats[:, cv2.CC_STAT_AREA] >= min_area
        keep[0] = False
        filled = ndimage.binary_fill_holes(keep[lab]).astype(np.uint8)
        n, lab, stats, cents = cv2.connectedComponentsWithStats(filled, connectivity=8)
        c = cents[1:][stats[1:, cv2.CC_STAT_AREA] >= 2 * min_area]
        return c[np.argsort(c[:, 0])].reshape(-1, 2)
        ### END SOLUTION
    """)
    b.test("test_part_centroids", 3, """
    st = V.detection_stages(img, mask)
    c = part_centroids(st['E'], mask)
    print(c)
    assert c.shape == (6, 2)
    gt = truth.part_pixels()
    assert np.linalg.norm(c[:, None] - gt[None], axis=-1).min(axis=1).max() < 1.0
    """, """
    ref = np.array(sorted((b.centroid for b in V.detect_parts(img, mask)), key=lambda p: p[0]))
    assert np.allclose(c, ref, atol=1e-6)
    empty, _ = V.Scene().render(cam, seed=1, noise=1.5)
    st0 = V.detection_stages(empty)
    assert part_centroids(st0['E'], st0['mask']).shape == (0, 2)
    s2 = V.worktable(8, seed=33, defect_rate=1.0, boxes=False)
    im2, tr2 = s2.render(cam, seed=2, noise=2, blur=0.7)
    st2 = V.detection_stages(im2)
    c2 = part_centroids(st2['E'], st2['mask'])
    ref2 = np.array(sorted((b.centroid for b in V.detect_parts(im2)), key=lambda p: p[0]))
    assert c2.shape == ref2.shape and np.allclose(c2, ref2, atol=1e-6)
    """)
    b.md("""
    ## Q3 (2 points) · the colour marker

    Write `marker_centroid(image, thresholds)`: `thresholds` is (3, 2) (low, high) for the R, G and B
    bands (in that order: the image is BGR!). Mask each band with low ≤ band ≤ high, multiply the
    masks (Fig A.8 line 15) and return the centroid (x, y) of the *largest* 8-connected region, or
    `None` when no pixel matches.
    """)
    b.answer("marker_centroid", """
    def marker_centroid(image, thresholds):
        t = np.asarray(thresholds)
        ### BEGIN SOLUTION
        rgb = image[..., ::-1]
        m = np.ones(image.shape[:2], bool)
        for k in range(3):
            m &= (rgb[..., k] >= t[k, 0]) & (rgb[..., k] <= t[k, 1])
        n, lab, stats, cents = cv2.connectedComponentsWithStats(m.astype(np.uint8), connectivity=8)
        if n <= 1:
            return None
        k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        return tuple(cents[k])
        ### END SOLUTION
    """)
    b.test("test_marker_centroid", 2, """
    u, v = np.round(truth_m.marker['pixel']).astype(int)
    th = V.marker_thresholds(img_m[v - 5:v + 6, u - 5:u + 6], space='rgb')
    print(th)
    c = marker_centroid(img_m, th)
    assert np.linalg.norm(np.array(c) - truth_m.marker['pixel']) < 0.5
    """, """
    assert marker_centroid(img_m, [[0, 0], [255, 255], [0, 0]]) is None
    assert marker_centroid(img, th) is None                      # the arm at home: no marker in view
    s2 = V.worktable(3, seed=8, marker=(-0.02, 0.1))
    s2.marker.colour = (60, 200, 240)           # a yellow marker this time
    im2, tr2 = s2.render(cam, seed=3, noise=1.0)
    u, v = np.round(tr2.marker['pixel']).astype(int)
    th2 = V.marker_thresholds(im2[v - 5:v + 6, u - 5:u + 6], space='rgb')
    assert np.allclose(marker_centroid(im2, th2), V.detect_marker(im2, th2, 'rgb').centroid, atol=1e-6)
    """)
    b.md("""
    ## Q4 (3 points) · eq 5, and its sign

    Seed 002's eq 5 prints Δφ' = −(φ' − φ) with φ' = invKin(TCP') for the wanted position and
    φ = invKin(TCP) for the one the camera sees. Write `corrected_angles(model, phi_cmd, target, observed)`
    returning the *new commanded* angles (2,) that remove the error. Decide from the geometry whether
    Δφ' is added to or subtracted from the command — the hidden test runs your correction on a robot
    with assembly errors. (`model.ikine(p)` gives (φ_L, φ_R) for p = (x, y).)
    """)
    b.code("""
    from labkit.robots import ParallelScara
    model = ParallelScara()
    def make_robot():
        return V.SimScara(joint_offset=np.deg2rad([-1.0, 1.0]), tcp_offset=(0.0004, -0.0003))
    """)
    b.answer("corrected_angles", """
    def corrected_angles(model, phi_cmd, target, observed):
        ### BEGIN SOLUTION
        dphi = -(np.asarray(model.ikine(np.asarray(target, float))) - np.asarray(model.ikine(np.asarray(observed, float))))
        return np.asarray(phi_cmd, float) - dphi
        ### END SOLUTION
    """)
    b.test("test_corrected_angles", 3, """
    r = make_robot()
    target = np.array([0.02, 0.09])
    r.move_to(*target)
    e0 = np.linalg.norm(r.tcp - target)
    r.move_joints(corrected_angles(model, r.phi, target, r.tcp))
    e1 = np.linalg.norm(r.tcp - target)
    print('error %.3f mm -> %.3f mm' % (e0 * 1e3, e1 * 1e3))
    assert e1 < e0 / 5
    """, """
    for target in [(-0.03, 0.11), (0.04, 0.06), (0.0, 0.13)]:
        r = make_robot()
        r.move_to(*target)
        for _ in range(3):
            r.move_joints(corrected_angles(model, r.phi, target, r.tcp))
        assert np.linalg.norm(r.tcp - np.array(target)) < 1e-4
    phi = np.array([2.0, 1.0])
    assert np.allclose(corrected_angles(model, phi, (0.01, 0.1), (0.01, 0.1)), phi)
    """)
    b.md("""
    ## Q5 (3 points) · pick-and-place (Fig A.1)

    Write `sort_parts(robot, image, to_table, boxes, mask)`: detect the parts (`V.detect_parts(image, mask=mask)`),
    convert the centroids to table/robot metres with `to_table` ((n, 2) px → (n, 2) m), and for part i:
    `robot.move_to(x, y)`, `robot.pick()`, `robot.move_to(*boxes[i % len(boxes)])`, `robot.place()`;
    finally `robot.home()`. Return the number of parts moved. Use only those four robot verbs: the same
    code must drive `labkit.hardware`'s robot.
    """)
    b.answer("sort_parts", """
    def sort_parts(robot, image, to_table, boxes, mask):
        ### BEGIN SOLUTION
        blobs = V.detect_parts(image, mask=mask)
        if blobs:
            xy = to_table(np.array([b.centroid for b in blobs]))
            for i, (x, y) in enumerate(xy):
                robot.move_to(x, y)
                robot.pick()
                robot.move_to(*boxes[i % len(boxes)])
                robot.place()
        robot.home()
        return len(blobs)
        ### END SOLUTION
    """)
    b.test("test_sort_parts", 3, """
    board = V.calibration_scene()
    sc = V.ScaleCalibration.from_checkerboard(board.render(cam)[0])
    s = V.worktable(4, seed=12)
    robot = V.SimScara(scene=s, pick_radius=0.003)
    boxes = [bx.position for bx in s.boxes]
    n = sort_parts(robot, s.render(cam, seed=0)[0], sc.pixel_to_table, boxes, s.work_mask(cam))
    assert n == 4
    assert all(any(bx.contains(p.position) for bx in s.boxes) for p in s.parts)
    assert robot.log[-1][0] == 'home'
    """, """
    s = V.worktable(7, seed=40, defect_rate=0.5)
    robot = V.SimScara(scene=s, pick_radius=0.003)
    n = sort_parts(robot, s.render(cam, seed=1, noise=1.0)[0], sc.pixel_to_table, [bx.position for bx in s.boxes], s.work_mask(cam))
    assert n == 7 and all(any(bx.contains(p.position) for bx in s.boxes) for p in s.parts)
    verbs = [a for a, _ in robot.log]
    assert verbs.count('pick') == 7 and verbs.count('place') == 7
    empty = V.worktable(0, seed=0)
    robot = V.SimScara(scene=empty)
    assert sort_parts(robot, empty.render(cam, seed=0)[0], sc.pixel_to_table, [(0.07, 0.095)], empty.work_mask(cam)) == 0
    assert [a for a, _ in robot.log] == ['home']
    """)
    b.written("reflection", 2, """
    ## Reflection (2 points)

    The Sobel pipeline finds *edges*, then fills them. Name one scene in which it would report a wrong
    centroid or a wrong number of parts (think of touching parts, a part across the mask's edge, a
    shadow, a shiny highlight), and say which stage you would change to fix it.

    *Model answer:* two touching parts merge into one blob after hole filling (one centroid between
    them) — split them by area (twice the expected area) or with a distance transform / watershed after
    filling; a part crossing the mask edge is cut and its centroid shifts — enlarge the mask or reject
    blobs touching it; a strong shadow adds an edge ring on one side — raise the threshold or use colour.
    """)
    return b.notebook()


# ---------------------------------------------------------------------------------------------
def tutorial07():
    b = Builder("t07", graded=False)
    b.md("""
    # 07 · Localisation with one and two cameras

    **Robot:** seed 001's Panda cell: a webcam above the table (and a second one at the side).

    **You will see**
    - box centre (eq 3.8), pixel → Cartesian (eq 3.9) and camera → robot (eq 3.10);
    - the one-camera field-of-view model (eqs 4.1–4.5) reproducing Table 4.1, with the sign slip of
      eqs 4.2–4.3 and the missing camera distance (≈ 0.72 m);
    - the two-camera model (eqs 4.6–4.18) solved exactly;
    - FOV vs pinhole on synthetic scenes, and where each errs.
    """)
    b.code(SETUP + "\nfrom labkit.vision import localisation as L")
    b.code("""
    box = np.array([288, 350, 207, 274])
    c = L.box_centre(box); print('eq 3.8 centre:', c)
    pc = L.pixel_to_cartesian(c); print('eq 3.9:', pc)
    print('eq 3.10 robot frame:', L.camera_to_robot(pc))
    """)
    b.md("""
    ## Table 4.1

    The text's eq 4.2 is C_x = d (N1 − (n_min + n_max))/2 · tan(θ/N). Table 4.1's first row, a box at
    the right edge, has C_x = +0.348 m, but the printed formula gives a negative number: the table
    follows ((n_min + n_max) − N1)/2. The distance d is not given; least squares on the table finds it.
    """)
    b.code("""
    d = L.fit_camera_distance(L.TABLE_4_1_BOXES, L.TABLE_4_1_CALCULATED)
    print('fitted camera distance d = %.4f m' % d)
    ours = L.one_camera_offset(L.TABLE_4_1_BOXES, d)
    printed = L.one_camera_offset(L.TABLE_4_1_BOXES, d, convention='printed')
    for k in range(9):
        print(k + 1, L.TABLE_4_1_BOXES[k].astype(int), 'table', L.TABLE_4_1_CALCULATED[k], ' ours', ours[k].round(4), ' printed sign', printed[k].round(3))
    print('Table 4.2 error (ours vs measured): max %.4f m' % np.abs(ours - L.TABLE_4_2_MEASURED).max())
    """)
    b.md("""
    Rows 5, 8 and 9 differ from their own boxes by up to 3.5 mm in X: the table is not fully
    consistent with its pixel columns (rounding in the paper). Y agrees within 0.6 mm.

    ## FOV model vs pinhole

    Eq 4.1 says one pixel spans d·tan(θ/N): a pinhole camera with focal length 1/tan(θ/N) ≈ 588 px.
    A pinhole camera whose diagonal view is 78° has f = (N/2)/tan(θ/2) ≈ 494 px. The two agree at the
    image centre only in the limit of a narrow lens; the error grows linearly with distance from the centre.
    """)
    b.code("""
    print('FOV focal %.1f px, pinhole focal %.1f px' % (L.fov_focal(), L.pinhole_focal()))
    top = V.CameraModel.look_down((0, 0, 0.0), f=L.pinhole_focal(), principal=(320, 240))
    xs = np.linspace(-0.4, 0.4, 41)
    P = np.column_stack([xs, np.zeros_like(xs), np.full_like(xs, -0.72)])
    boxes = L.project_box(top, P, 0.0)
    fov = L.one_camera_offset(boxes, 0.72)[:, 0]
    pin = L.pinhole_locate(boxes, top.K, 0.72)[:, 0]
    plt.plot(xs, (fov - xs) * 1e3, label='FOV model (eq 4.2)')
    plt.plot(xs, (pin - xs) * 1e3, label='pinhole with calibrated K')
    plt.xlabel('true X (m)'); plt.ylabel('error (mm)'); plt.legend(); plt.show()
    """)
    b.md("""
    With a real object (a 4 cm cube) the box's centre is the projection of its top face, not of its
    centre: both models then err a little, the pinhole by the cube's half height only.

    ## Two cameras

    The top camera's depth d1 and the side camera's depth d2 depend on each other (eqs 4.12–4.13):
    d1 = H + a·d2 and d2 = D + b·d1. Substituting gives d1 = (H + aD)/(1 − ab) exactly.
    """)
    b.code("""
    H, D = 0.35, 0.6
    f = L.fov_focal()
    K = np.array([[f, 0, 320], [0, f, 240], [0, 0, 1]])
    topc = V.CameraModel(K, None, (640, 480))
    R = np.array([[0, 0, 1.0], [1.0, 0, 0], [0, 1.0, 0]])          # side camera looks along +y, portrait
    side = V.CameraModel(K, None, (640, 480), R, -R @ np.array([0, -D, H]))
    X = np.array([[-0.05, 0.12, 0.75], [0.08, -0.02, 0.66]])
    bt = L.project_box(topc, X, 0.0)
    bs = L.project_box(side, X, 0.0)[:, [2, 3, 0, 1]]
    P, info = L.two_camera_locate(bt, bs, H, D)
    print(P.round(6)); print('d1', info['d1'].round(4), 'd2', info['d2'].round(4))
    print('Table 4.3 (measured vs calculated, m):')
    print(np.hstack([L.TABLE_4_3['measured'], L.TABLE_4_3['calculated']]))
    """)
    return b.notebook()


def lab07():
    b = Builder("lab07", graded=True)
    b.md("""
    # Lab 07 · Localisation with one and two cameras (graded)

    **Robot:** seed 001's Panda cell with a top webcam (640×480, θ = 78°, N = 800) and a side camera.

    **Objectives** — after this lab you can
    1. compute a detection box's centre and Cartesian position (eqs 3.8–3.9);
    2. apply the one-camera field-of-view model (eqs 4.2–4.3) with the sign Table 4.1 uses;
    3. recover the unstated camera distance from Table 4.1;
    4. solve the coupled two-camera equations (4.12–4.13) exactly;
    5. quantify how the FOV model differs from a pinhole camera.

    Points: 15 (13 autograded, 2 for the reflection).
    """)
    b.code(SETUP + "\nfrom labkit.vision import localisation as L\n" + RAISES)
    b.md("""
    ## Q1 (2 points) · eqs 3.8 and 3.9

    Write `box_to_cartesian(box, pmax_pixel=(640, 480), pmax_cartesian=(1.07, 0.8025))`: the centre of
    box (x_min, x_max, y_min, y_max) (eq 3.8), then (P_c − P_max/2)·P_max,cart/P_max (eq 3.9). Return (2,) m.
    """)
    b.answer("box_to_cartesian", """
    def box_to_cartesian(box, pmax_pixel=(640, 480), pmax_cartesian=(1.07, 0.8025)):
        b = np.asarray(box, float)
        ### BEGIN SOLUTION
        c = 0.5 * np.array([b[0] + b[1], b[2] + b[3]])
        P = np.asarray(pmax_pixel, float)
        return (c - P / 2) * np.asarray(pmax_cartesian, float) / P
        ### END SOLUTION
    """)
    b.test("test_box_to_cartesian", 2, """
    assert np.allclose(box_to_cartesian([300, 340, 220, 260]), [0, 0])
    assert np.allclose(box_to_cartesian([600, 640, 440, 480]), [0.5015625, 0.3678125])
    """, """
    for bx in L.TABLE_4_1_BOXES:
        assert np.allclose(box_to_cartesian(bx), L.pixel_to_cartesian(L.box_centre(bx)))
    assert np.allclose(box_to_cartesian([0, 100, 0, 100], (200, 200), (2.0, 2.0)), [-0.5, -0.5])
    """)
    b.md("""
    ## Q2 (3 points) · the one-camera model and its sign slip

    Seed 001 prints eq 4.2 as C_x = d·(N1 − (n_Xmin + n_Xmax))/2·tan(θ/N) (and eq 4.3 likewise for y).
    Compute Table 4.1's first row (box (568, 640, 414, 480), d = 0.72 m) with the printed formula: the table
    says (+0.348, +0.254). Write `fov_offset(box, d, theta=np.deg2rad(78), N=800, frame=(640, 480))` returning
    (C_x, C_y) with the sign that **reproduces the table**.
    """)
    b.answer("fov_offset", """
    def fov_offset(box, d, theta=np.deg2rad(78), N=800, frame=(640, 480)):
        b = np.asarray(box, float)
        ### BEGIN SOLUTION
        t = np.tan(theta / N)
        return np.array([d * ((b[0] + b[1]) - frame[0]) / 2 * t, d * ((b[2] + b[3]) - frame[1]) / 2 * t])
        ### END SOLUTION
    """)
    b.test("test_fov_offset", 3, """
    out = fov_offset([568, 640, 414, 480], 0.72)
    print(out)
    assert np.allclose(out, [0.348, 0.254], atol=1e-3)
    """, """
    for bx in L.TABLE_4_1_BOXES:
        assert np.allclose(fov_offset(bx, 0.72), L.one_camera_offset(bx, 0.72))
    assert np.allclose(fov_offset([100, 200, 50, 90], 1.3, np.deg2rad(60), 1000, (800, 600)),
                       L.one_camera_offset([100, 200, 50, 90], 1.3, np.deg2rad(60), 1000, (800, 600)))
    """)
    b.md("""
    ## Q3 (2 points) · the camera distance nobody wrote down

    Write `fit_distance(boxes, calculated)`: the d (m) minimising Σ‖fov_offset(box_i, d) − calculated_i‖²
    (closed form: the model is linear in d). Apply it to Table 4.1.
    """)
    b.answer("fit_distance", """
    def fit_distance(boxes, calculated):
        ### BEGIN SOLUTION
        unit = np.array([L.one_camera_offset(bx, 1.0) for bx in np.asarray(boxes, float)]).ravel()
        c = np.asarray(calculated, float).ravel()
        return float(unit @ c / (unit @ unit))
        ### END SOLUTION
    """)
    b.test("test_fit_distance", 2, """
    d = fit_distance(L.TABLE_4_1_BOXES, L.TABLE_4_1_CALCULATED)
    print('d = %.4f m' % d)
    assert abs(d - 0.72) < 0.005
    """, """
    rng = np.random.default_rng(5)
    bx = np.sort(rng.uniform(0, 640, (12, 2)), axis=1)
    by = np.sort(rng.uniform(0, 480, (12, 2)), axis=1)
    boxes = np.column_stack([bx, by])
    calc = L.one_camera_offset(boxes, 1.234)
    assert abs(fit_distance(boxes, calc) - 1.234) < 1e-9
    """)
    b.md("""
    ## Q4 (4 points) · two cameras, solved exactly

    With o the centred pixel offsets ((n_min + n_max) − N)/2 and t = tan(θ/N), eqs 4.12–4.13 read
    d1 = H + (o_Z^S t)·d2 and d2 = D + (o_Y^T t)·d1. Write `two_cameras(box_top, box_side, H, D)` returning
    [d_x, d_y, d_z] (eqs 4.14–4.17): `box_top` = (X_min, X_max, Y_min, Y_max) in the top image (N1 = 640
    along X, N2 = 480 along Y); `box_side` = (X_min, X_max, Z_min, Z_max) in the side image (480 px along X,
    640 along Z, as eqs 4.8–4.9). Solve the pair exactly (no iteration); raise `InputError` when 1 − ab = 0.
    """)
    b.answer("two_cameras", """
    def two_cameras(box_top, box_side, H, D, theta=np.deg2rad(78), N=800):
        bt, bs = np.asarray(box_top, float), np.asarray(box_side, float)
        t = np.tan(theta / N)
        ### BEGIN SOLUTION
        ox, oy = ((bt[0] + bt[1]) - 640) / 2, ((bt[2] + bt[3]) - 480) / 2
        oz = ((bs[2] + bs[3]) - 640) / 2
        a, b = oz * t, oy * t
        if abs(1 - a * b) < 1e-12:
            raise InputError('degenerate camera geometry')
        d1 = (H + a * D) / (1 - a * b)
        return np.array([ox * d1 * t, oy * d1 * t, d1])
        ### END SOLUTION
    """)
    b.test("test_two_cameras", 4, """
    f = L.fov_focal()
    K = np.array([[f, 0, 320], [0, f, 240], [0, 0, 1]])
    H, D = 0.35, 0.6
    topc = V.CameraModel(K, None, (640, 480))
    R = np.array([[0, 0, 1.0], [1.0, 0, 0], [0, 1.0, 0]])
    side = V.CameraModel(K, None, (640, 480), R, -R @ np.array([0, -D, H]))
    X = np.array([-0.05, 0.12, 0.75])
    bt = L.project_box(topc, X, 0.0)
    bs = L.project_box(side, X, 0.0)[[2, 3, 0, 1]]
    P = two_cameras(bt, bs, H, D)
    print(P)
    assert np.allclose(P, X, atol=1e-9)
    """, """
    rng = np.random.default_rng(11)
    for _ in range(5):
        X = rng.uniform([-0.1, -0.1, 0.55], [0.1, 0.25, 0.95])
        H2, D2 = rng.uniform(0.2, 0.4), rng.uniform(0.4, 0.8)
        side2 = V.CameraModel(K, None, (640, 480), R, -R @ np.array([0, -D2, H2]))
        bt = L.project_box(topc, X, 0.01)
        bs = L.project_box(side2, X, 0.01)[[2, 3, 0, 1]]
        assert np.allclose(two_cameras(bt, bs, H2, D2), L.two_camera_locate(bt, bs, H2, D2)[0], atol=1e-9)
    t = np.tan(np.deg2rad(78) / 800)
    # a * b = 1: choose offsets o_Z, o_Y with o_Z * o_Y * t^2 = 1
    o = 1 / t
    expect_raises(InputError, two_cameras, [310, 330, 240 + o - 10, 240 + o + 10], [230, 250, 320 + o - 10, 320 + o + 10], 0.3, 0.5)
    """)
    b.md("""
    ## Q5 (2 points) · FOV vs pinhole

    A real pinhole camera with a diagonal view angle θ over N pixels has focal length (N/2)/tan(θ/2).
    Eq 4.1 implies the focal length 1/tan(θ/N). Write `fov_scale_error(theta, N)`: the relative error
    C_FOV/C_true − 1 that the FOV model makes on a true pinhole camera of that view angle (a number; negative
    means the FOV model underestimates distances from the centre line).
    """)
    b.answer("fov_scale_error", """
    def fov_scale_error(theta, N):
        ### BEGIN SOLUTION
        return float(((N / 2) / np.tan(theta / 2)) * np.tan(theta / N) - 1)
        ### END SOLUTION
    """)
    b.test("test_fov_scale_error", 2, """
    e = fov_scale_error(np.deg2rad(78), 800)
    print('%.2f %%' % (100 * e))
    assert -0.2 < e < -0.1
    """, """
    assert np.isclose(e, L.pinhole_focal() / L.fov_focal() - 1)
    assert abs(fov_scale_error(np.deg2rad(1), 800)) < 1e-4        # narrow lenses: the models agree
    top = V.CameraModel.look_down((0, 0, 0.0), f=L.pinhole_focal(np.deg2rad(60), 1000), size=(800, 600), principal=(400, 300))
    P = np.array([[0.2, 0.1, -1.0]])
    C = L.one_camera_offset(L.project_box(top, P, 0.0), 1.0, np.deg2rad(60), 1000, (800, 600))[0]
    assert np.isclose(C[0] / 0.2 - 1, fov_scale_error(np.deg2rad(60), 1000))
    """)
    b.written("reflection", 2, """
    ## Reflection (2 points)

    Table 4.2 shows errors of up to 13 mm, growing towards the image's edges, and the text blames the
    bounding boxes and a camera not parallel to the bench. From what you computed, give a third
    explanation, and say which measurement you would make to fix the model.

    *Model answer:* the FOV model's scale d·tan(θ/N) is a guess at the camera's focal length; any mismatch
    (and lens distortion) gives an error proportional to the distance from the centre — exactly the
    pattern of Table 4.2 (0 at the centre, largest at the corners). Calibrate the camera (K and distortion
    from a checkerboard, Lab 05) or at least measure the scale at a known distance, and measure d.
    """)
    return b.notebook()


NOTEBOOKS = {
    "notebooks/05_camera_calibration.ipynb": tutorial05,
    "solutions/lab05_calibration.ipynb": lab05,
    "notebooks/06_detection_servoing.ipynb": tutorial06,
    "solutions/lab06_detection.ipynb": lab06,
    "notebooks/07_localisation.ipynb": tutorial07,
    "solutions/lab07_localisation.ipynb": lab07,
}


def main(argv):
    return ml.write_or_check(NOTEBOOKS, argv, "make_vision_labs.py")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
