"""Vision benchmark: detection speed and accuracy, calibration vs OpenCV, localisation models.

    python benchmarks/vision.py [--quick]

Prints two tables. The first, per camera shift (none; gamma 0.7 / 1.4; gain 0.7 / 1.3; Gaussian
blur 1.5 px; sensor noise 2-14 grey levels per channel) on fresh seeded worktables (6 parts each,
the table mask of the sorting cell): parts missed, spurious blobs (in all, and in the worst frame),
centroid error against the scene's ground truth and frames/s (the fastest batch of 10 frames), for
labkit's detect_parts (with its noise pre-filter) beside [ParallelScara]'s pipeline without it
(``noise=0``), both measured in this run.
Goals: 0 missed and <= 1 spurious per frame up to noise 10, >= 200 frames/s, <= 0.5 px on clean renders.

The second, one row per measure:
- detection frames/s on 640x480: labkit's full [ParallelScara] pipeline (detect_parts: grey, mask, noise
  pre-filter, Sobel H/V, magnitude, threshold 25, area opening, hole filling, blobs) vs a bare
  cv2.threshold + connectedComponentsWithStats on the grey image;
- centroid error vs the synthetic scene's ground truth (clean renders; noisy + blurred renders);
- calibration RMS reprojection error: labkit.vision.calibrate_camera vs calling OpenCV directly
  (findChessboardCorners + cornerSubPix + calibrateCamera), and the table error of eq 4 vs the full model;
- localisation error on synthetic scenes: [PandaHandover]'s one-camera FOV model, the two-camera model,
  and a pinhole model with the calibrated K.
Goals: full pipeline >= 200 frames/s, centroid error <= 0.5 px on clean renders.
"""

import sys
import time

import cv2
import numpy as np

import labkit.vision as V
from labkit.vision import localisation as L


def fps(fn, frames, seconds=1.5, batch=10):
    """Frames/s of ``fn`` over ``frames`` (one image or a list): batches of ``batch`` calls for ``seconds``,
    the fastest batch counted (best of, as timeit does: on a shared machine the others time the neighbours)."""
    frames = frames if isinstance(frames, list) else [frames]
    fn(frames[0])
    best, t_end, k = np.inf, time.perf_counter() + seconds, 0
    while time.perf_counter() < t_end or not np.isfinite(best):
        t0 = time.perf_counter()
        for _ in range(batch):
            fn(frames[k % len(frames)])
            k += 1
        best = min(best, time.perf_counter() - t0)
    return batch / best


def bare(img):
    g = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    _, b = cv2.threshold(g, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    return cv2.connectedComponentsWithStats(b, connectivity=8)


SHIFTS = [("none", 0), ("gamma", 0.7), ("gamma", 1.4), ("gain", 0.7), ("gain", 1.3), ("blur", 1.5)] + \
    [("noise", s) for s in (2, 4, 6, 8, 10, 12, 14)]


def shifted(img, kind, value, seed):
    """``img`` as another camera gives it: gamma, gain, defocus blur (px) or sensor noise (grey levels per channel)."""
    f = img.astype(np.float32)
    if kind == "gamma":
        f = 255 * (f / 255) ** value
    elif kind == "gain":
        f = f * value
    elif kind == "blur":
        f = cv2.GaussianBlur(f, (0, 0), value)
    elif kind == "noise":
        f = f + np.random.default_rng(seed).normal(0, value, f.shape).astype(np.float32)
    return np.clip(np.round(f), 0, 255).astype(np.uint8)


def shift_rows(n_scenes, seconds):
    """Per shift and pipeline: missed, spurious (all, worst frame), mean/max centroid error px, frames/s."""
    frames = []
    for s in range(n_scenes):
        scene = V.worktable(6, defect_rate=0.5, seed=52_000 + s)
        img, truth = scene.render(seed=s)
        frames.append((img, truth.part_pixels(), scene.work_mask()))
    pipelines = {"labkit (pre-filter)": {}, "paper (noise=0)": {"noise": 0}}
    rows = []
    for kind, value in SHIFTS:
        shot = [(shifted(img, kind, value, k), gt, m) for k, (img, gt, m) in enumerate(frames)]
        for name, kw in pipelines.items():
            missed, spurious, worst, errs = 0, 0, 0, []
            for img, gt, m in shot:
                c = np.array([b.centroid for b in V.detect_parts(img, m, **kw)]).reshape(-1, 2)
                d = np.linalg.norm(c[:, None] - gt[None], axis=-1) if len(c) else np.full((0, len(gt)), np.inf)
                near = d.min(axis=0, initial=np.inf)
                missed += int((near > 3).sum())
                errs.extend(near[near <= 3])
                extra = int((d.min(axis=1) > 3).sum()) if len(c) else 0
                spurious, worst = spurious + extra, max(worst, extra)
            rate = fps(lambda f, kw=kw: V.detect_parts(*f, **kw), [(img, m) for img, _, m in shot], seconds)
            e = np.array(errs)
            rows.append((f"{kind} {value}" if kind != "none" else "none", name, missed, f"{spurious} ({worst})",
                         f"{e.mean():.3f} / {e.max():.3f}" if e.size else "-", f"{rate:.0f}"))
    return rows, 6 * n_scenes


def print_table(head, rows):
    widths = [max(len(str(r[i])) for r in [head, *rows]) for i in range(len(head))]
    print("  ".join(str(c).ljust(w) for c, w in zip(head, widths)))
    print("  ".join("-" * w for w in widths))
    for r in rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))


def centroid_errors(n_scenes, noise, blur, bare_detector=False):
    errs, missed = [], 0
    for s in range(n_scenes):
        scene = V.worktable(6, defect_rate=0.5, seed=100 + s, boxes=False)
        img, truth = scene.render(seed=s, noise=noise, blur=blur)
        gt = truth.part_pixels()
        if bare_detector:
            n, _, stats, cents = bare(img)
            c = cents[1:][stats[1:, 4] > 100]
        else:
            c = np.array([b.centroid for b in V.detect_parts(img)])
        if len(c) == 0:
            missed += len(gt)
            continue
        d = np.linalg.norm(c[:, None] - gt[None], axis=-1).min(axis=0)
        missed += int((d > 3).sum())
        errs.extend(d[d <= 3])
    return np.array(errs), missed


def calibration_rows(n_views):
    cam = V.scara_camera()
    board = V.calibration_scene()
    imgs = [board.render(c, seed=k)[0] for k, c in enumerate(V.calibration_views(cam, n_views, seed=0,
                                                                                  distance=(0.22, 0.32)))]
    t0 = time.perf_counter()
    cal = V.calibrate_camera(imgs)
    t_lab = time.perf_counter() - t0
    obj = np.zeros((81, 1, 3), np.float32)
    obj[:, 0, :2] = np.mgrid[0:9, 0:9].T.reshape(-1, 2) * 0.01
    t0 = time.perf_counter()
    ip = []
    for im in imgs:
        g = cv2.cvtColor(im, cv2.COLOR_BGR2GRAY)
        ok, c = cv2.findChessboardCorners(g, (9, 9), flags=cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
        ip.append(cv2.cornerSubPix(g, c, (5, 5), (-1, -1), (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)))
    rms, K, dist, _, _ = cv2.calibrateCamera([obj] * len(ip), ip, (640, 480), None, None, flags=cv2.CALIB_FIX_K3)
    t_cv = time.perf_counter() - t0
    top, truth = board.render(cam)
    cal.set_table(top)
    sc = V.ScaleCalibration.from_checkerboard(top)
    e_full = np.linalg.norm(cal.pixel_to_table(truth.board["pixel"]) - truth.board["world"][:, :2], axis=-1).max()
    return cal.rms, rms, t_lab, t_cv, sc.max_error, e_full, abs(cal.K[0, 0] - cam.K[0, 0]) / cam.K[0, 0]


def localisation_rows(n=200, seed=0):
    rng = np.random.default_rng(seed)
    f_true = L.pinhole_focal()                       # a real camera with a 78 degree diagonal view
    top = V.CameraModel.look_down((0, 0, 0.0), f=f_true, principal=(320, 240))
    d = 0.72
    P = np.column_stack([rng.uniform(-0.35, 0.35, n), rng.uniform(-0.25, 0.25, n), np.full(n, -d)])
    box = L.project_box(top, P + [0, 0, 0.02], 0.02)     # a 4 cm cube standing on the table
    truth_cam = P[:, :2] * [1, -1]                   # camera axes: x along world x, y along -y
    one = L.one_camera_offset(box, d)
    pin = L.pinhole_locate(box, top.K, d)[:, :2]
    e_one = np.linalg.norm(one - truth_cam, axis=-1)
    e_pin = np.linalg.norm(pin - truth_cam, axis=-1)
    # two cameras, both following the FOV model's own geometry (f = 1 / tan(theta / N)) and a real pinhole pair
    out = {"one camera (FOV, eqs 4.1-4.5)": e_one, "pinhole, K known": e_pin}
    H, D = 0.35, 0.6
    X = np.column_stack([rng.uniform(-0.1, 0.1, n), rng.uniform(-0.1, 0.2, n), rng.uniform(0.6, 0.9, n)])
    for label, f in (("two cameras (eqs 4.6-4.18), FOV optics", L.fov_focal()),
                     ("two cameras (eqs 4.6-4.18), real pinhole", f_true)):
        Kt = np.array([[f, 0, 320], [0, f, 240], [0, 0, 1]])
        Ks = np.array([[f, 0, 320], [0, f, 240], [0, 0, 1]])
        topc = V.CameraModel(Kt, None, (640, 480))
        R = np.array([[0, 0, 1.0], [1.0, 0, 0], [0, 1.0, 0]])
        side = V.CameraModel(Ks, None, (640, 480), R, -R @ np.array([0, -D, H]))
        bt = L.project_box(topc, X, 0.0)
        bs = L.project_box(side, X, 0.0)
        bs = bs[:, [2, 3, 0, 1]]                     # side camera: X along v (480 px), Z along u (640 px)
        got, _ = L.two_camera_locate(bt, bs, H, D)
        out[label] = np.linalg.norm(got - X, axis=-1)
    return out


def main(quick=False):
    srows, n_parts = shift_rows(5 if quick else 20, 0.3 if quick else 1.0)
    print(f"Detection under camera shifts: {n_parts} parts on {n_parts // 6} fresh worktables (640x480)")
    print_table(("shift", "pipeline", "missed", "spurious (worst frame)", "centroid err mean / max px", "frames/s"),
                srows)
    print()
    rows = []
    scene = V.worktable(6, defect_rate=0.5, seed=3, boxes=False)
    img, _ = scene.render(seed=0, noise=1.0)
    secs = 0.5 if quick else 2.0
    f_full, f_bare = fps(V.detect_parts, img, secs), fps(bare, img, secs)
    f_paper = fps(lambda im: V.detect_parts(im, noise=0), img, secs)
    rows.append(("detection, labkit pipeline (pre-filter)", f"{f_full:.0f} frames/s", ">= 200"))
    rows.append(("detection, [ParallelScara] pipeline alone", f"{f_paper:.0f} frames/s", "-"))
    rows.append(("detection, bare threshold + components", f"{f_bare:.0f} frames/s", "-"))
    ns = 3 if quick else 10
    e, m = centroid_errors(ns, 0.0, 0.0)
    rows.append(("centroid error, clean renders", f"mean {e.mean():.3f} px, max {e.max():.3f} px, missed {m}", "<= 0.5 px"))
    e, m = centroid_errors(ns, 2.0, 0.8)
    rows.append(("centroid error, noise 2 + blur 0.8 px", f"mean {e.mean():.3f} px, max {e.max():.3f} px, missed {m}", "-"))
    e, m = centroid_errors(ns, 0.0, 0.0, bare_detector=True)
    rows.append(("centroid error, bare Otsu + components", f"mean {e.mean():.3f} px, max {e.max():.3f} px, missed {m}", "-"))
    rms_lab, rms_cv, t_lab, t_cv, e4, efull, df = calibration_rows(6 if quick else 12)
    rows.append(("calibration RMS, labkit calibrate_camera", f"{rms_lab:.4f} px ({t_lab:.2f} s)", "= OpenCV"))
    rows.append(("calibration RMS, OpenCV directly", f"{rms_cv:.4f} px ({t_cv:.2f} s)", "-"))
    rows.append(("focal length error (full calibration)", f"{df * 100:.2f} %", "-"))
    rows.append(("table error at the board corners, eq 4", f"max {e4 * 1e3:.3f} mm", "paper 0.9 mm"))
    rows.append(("table error at the board corners, full", f"max {efull * 1e3:.3f} mm", "-"))
    for k, v in localisation_rows(50 if quick else 400).items():
        rows.append((f"localisation, {k}", f"mean {v.mean() * 1e3:.1f} mm, max {v.max() * 1e3:.1f} mm", "-"))
    print_table(("measure", "result", "goal"), rows)
    return srows + rows


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
