"""``labkit demo``: the course's end-to-end job, simulated on a laptop or a Pi.

1. Kinematics of the three robots: FK/IK results, each checked by forward kinematics.
2. [ParallelScara]'s sorting cell: the camera is calibrated first, as lab 05 teaches (the
   checkerboard on the table: eq 4's scale calibration, and a full ``calibrateCamera`` from
   several board views), then synthetic camera -> detection -> crops -> defect classifier
   (ONNX through OpenCV, no torch) -> the parts' pixels go through that calibration to table
   positions -> the parallel SCARA on mock GPIO sorts good and defective parts into two trays.
   The summary prints the calibration's errors, measured against the synthetic camera's true model.
   Before sorting, the operator's five good parts calibrate the classifier's input to the camera
   (``calibrate_tone``: the tone curve that maps their crops onto the classifier's training parts;
   ``--camera brighter`` or ``darker`` simulates a camera unlike the renderer's, which is where it
   matters); the classifier's probabilities are not rescaled.
3. Offline HTML: the three robots animated, and a replay of the sorting run.
"""

import os
import time
from dataclasses import dataclass

import numpy as np

import labkit.vision as V
from labkit.cells.sorting import run_sorting_demo
from labkit.errors import InputError
from labkit.hardware.configs import robot_config
from labkit.robots import ParallelScara, desktop_arm, panda
from labkit.vision import worktable

#: the worktable's share of defective parts (run_sorting_demo's default, named so the truth can be rebuilt)
DEFECT_RATE = 0.5
#: calibrations the cell can locate parts with
CALIBRATIONS = ("full", "scale")
#: cameras the sorting cell can see through (``--camera``): the renderer's, and two unlike it
CAMERAS = {"renderer": None, "brighter": {"gamma": 0.6, "gain": 1.25}, "darker": {"gamma": 1.6, "gain": 0.75}}
#: good parts the operator lays out to calibrate the classifier's input to the camera
TONE_PARTS = 5


def add_parser(sub):
    """Add the ``demo`` subcommand (its options: seed, parts, calibration, html folder) to ``sub``."""
    p = sub.add_parser("demo", help="kinematics of the three robots, then the simulated pick-and-sort cell")
    p.add_argument("--seed", type=int, default=0, help="seed of the random targets and the worktable (default 0)")
    p.add_argument("--out", metavar="DIR", default="labkit-demo",
                   help="folder for the offline HTML views (default ./labkit-demo)")
    p.add_argument("--no-html", action="store_true", help="print only, write no HTML")
    p.add_argument("--parts", type=int, default=8, help="parts on the worktable (default 8)")
    p.add_argument("--kinematics-only", action="store_true", help="skip the sorting cell")
    p.add_argument("--calibration", choices=CALIBRATIONS, default="full",
                   help="how the cell maps pixels to the table: 'full' (calibrateCamera + the board's pose on the "
                        "table, default) or 'scale' ([ParallelScara] eq 4)")
    p.add_argument("--camera", choices=tuple(CAMERAS), default="renderer",
                   help="the camera the cell sees through: the renderer's (default), or a 'brighter' / 'darker' one "
                        "(gamma 0.6 / 1.6); five good parts calibrate the classifier's input to it first")
    p.set_defaults(func=run)


def _fmt(v, scale=1.0, nd=1):
    return "(" + ", ".join(f"{x * scale:.{nd}f}" for x in np.atleast_1d(v)) + ")"


def kinematics_report(seed):
    """Print part 1 of the demo, FK and IK of the three robots, each answer checked by FK; True when all pass."""
    print("== 1. Kinematics of the three course robots\n")
    arm = desktop_arm()
    print("Desktop 3-DOF arm ([DesktopArm], Table 3; geometric IK eqs 8-15 with the arccos fix)")
    P = arm.sample_workspace(5, seed=seed)
    Q = arm.ikine_geometric(P)
    err = np.linalg.norm(arm.fkine(Q)[:, :3, 3] - P, axis=1)
    for p, q, e in zip(P, Q, err):
        print(f"  target {_fmt(p, 1000)} mm -> q {_fmt(np.degrees(q))} deg, FK error {e:.1e} m")
    far = np.array([0.6, 0.0, 0.1])
    try:
        arm.ikine_geometric(far)
    except ValueError as exc:
        print(f"  target {_fmt(far, 1000)} mm -> refused: {exc}")

    pa = panda()
    print("\nFranka Emika Panda ([PandaHandover], modified DH): numerical IK, verified by FK")
    T = pa.fkine(pa.random_q(5, seed=seed))
    res = pa.ikine(T, seed=seed)
    for Ti, q, ok, r in zip(T, res.q, res.success, res.residual):
        print(f"  pose at {_fmt(Ti[:3, 3], 1000)} mm -> q {_fmt(q, nd=3)} rad, "
              f"{'success' if ok else 'FAILED'} (residual {r:.1e})")

    sc = ParallelScara()
    print("\nParallel SCARA ([ParallelScara], IK eq 1, FK by circle intersection)")
    P = np.vstack([sc.home_p, sc.sample_workspace(4, seed=seed)])
    phi = sc.ikine_geometric(P)
    back = sc.fkine(phi)
    for p, f, b in zip(P, phi, back):
        print(f"  TCP {_fmt(p, 1000)} mm -> (phi_L, phi_R) {_fmt(np.degrees(f))} deg, "
              f"FK error {np.linalg.norm(b - p):.1e} m")
    print("\nAll results above were checked by forward kinematics.")
    return bool(np.all(res.success))


@dataclass
class CellCalibration:
    """Lab 05 on the sorting cell's camera: both calibrations and their errors against the true model."""

    scale: object           # ScaleCalibration ([ParallelScara] eq 4) from the board on the table
    full: object            # CameraCalibration (calibrateCamera + set_table) from the views + the board on the table
    camera: object          # the synthetic camera's true CameraModel (the truth the errors are measured against)
    board_truth: object     # the board image's ground truth (corner pixels and table positions)

    def locator(self, kind):
        """The pixel -> table (N, 2) m function of calibration ``kind`` ('full' or 'scale')."""
        if kind == "full":
            return self.full.pixel_to_table
        if kind == "scale":
            return self.scale.pixel_to_table
        raise InputError(f"unknown calibration {kind!r}; allowed: {', '.join(CALIBRATIONS)}")

    def true_reprojection_rms(self):
        """RMS (px) between the board's table corners projected by the calibrated camera and by the true one."""
        W = self.board_truth.board["world"]
        d = self.full.camera_model().project(W) - self.camera.project(W)
        return float(np.sqrt(np.mean(np.sum(d ** 2, axis=-1))))


def calibrate_cell(seed=0, n_views=8):
    """Calibrate the cell's synthetic camera as lab 05 / tutorial 05 do; seeded, about 1.5 s.

    The board (10 x 10 squares of 10 mm, centred at y = t_y = 95 mm) is rendered on the table by the
    cell's camera (image noise seeded with ``seed``): eq 4's :class:`~labkit.vision.ScaleCalibration`
    comes from it. ``n_views`` tilted views of the board (:func:`~labkit.vision.calibration_views`)
    give the intrinsics and distortion (:func:`~labkit.vision.calibrate_camera`) and the board on
    the table gives the table pose (``set_table``).
    """
    cam = V.scara_camera()
    board = V.calibration_scene()
    img, truth = board.render(cam, noise=1.0, seed=seed)
    scale = V.ScaleCalibration.from_checkerboard(img)
    views = V.calibration_views(cam, n_views, seed=seed, distance=(0.22, 0.32))
    imgs = [board.render(c, noise=1.0, seed=seed + 1 + k)[0] for k, c in enumerate(views)]
    full = V.calibrate_camera(imgs).set_table(img)
    return CellCalibration(scale, full, cam, truth)


def located_errors(located, true_xy):
    """Distance (N,) m from each located part centre (N, 2) to the nearest true part centre (M, 2)."""
    located = np.asarray(located, float).reshape(-1, 2)
    true_xy = np.asarray(true_xy, float).reshape(-1, 2)
    if not len(located) or not len(true_xy):
        return np.zeros(0)
    return np.linalg.norm(located[:, None] - true_xy[None], axis=-1).min(axis=1)


def calibration_report(cal, kind):
    """The calibration's lines for the summary (before the sort)."""
    sc, full = cal.scale, cal.full
    u, v = sc.centre_pixel
    how = "full calibration" if kind == "full" else "eq 4 scale calibration"
    head = ("Camera calibration, as lab 05 teaches ([ParallelScara] §3.1.4: the 10 x 10 board of 10 mm at "
            "t_y = 95 mm)")
    eq4 = (f"  eq 4 scale: s_c {sc.scale * 1e3:.4f} mm/px, board centre at ({u:.1f}, {v:.1f}) px, "
           f"Fig 9 max error on the board {sc.max_error * 1e3:.2f} mm")
    opencv = (f"  full (calibrateCamera, {len(full.used)} views + the board on the table): fx {full.K[0, 0]:.1f}, "
              f"fy {full.K[1, 1]:.1f}, cx {full.K[0, 2]:.1f}, cy {full.K[1, 2]:.1f} px, k1 {full.dist[0]:+.3f}; "
              f"RMS reprojection {full.rms:.3f} px (fit), {cal.true_reprojection_rms():.3f} px against the true "
              "camera")
    lines = [head, eq4, opencv, f"  the cell locates the parts through the {how} (--calibration {kind})"]
    return "\n".join(lines)


def sorting_cell(seed=0, n_parts=8, calibration="full", html=None, cal=None, camera="renderer"):
    """Calibrate (unless ``cal`` is given), then sort; returns ``(summary, cal, errors)``.

    ``errors`` (m, one per sorted part, the summary's row order): ``located`` -- the calibrated
    position against the nearest true part centre; ``calibration`` -- the calibrated position
    against the true camera's position for the same detected pixel (the calibration's own share).
    """
    if calibration not in CALIBRATIONS:
        raise InputError(f"unknown calibration {calibration!r}; allowed: {', '.join(CALIBRATIONS)}")
    cal = calibrate_cell(seed) if cal is None else cal
    if camera not in CAMERAS:
        raise InputError(f"unknown camera {camera!r}; allowed: {', '.join(CAMERAS)}")
    summary = run_sorting_demo(seed=seed, n_parts=n_parts, defect_rate=DEFECT_RATE,
                               robot_config=robot_config("parallel_scara"), html=html, locate=cal.locator(calibration),
                               camera=CAMERAS[camera], calibrate=TONE_PARTS)
    summary.located_by = calibration
    true_xy = [p.position[:2] for p in worktable(n_parts, DEFECT_RATE, seed=seed).parts]
    xy = np.array([r["robot"] for r in summary.rows], float).reshape(-1, 2)
    uv = np.array([r["pixel"] for r in summary.rows], float).reshape(-1, 2)
    ideal = cal.camera.pixel_to_table(uv, 0.0) if len(uv) else np.zeros((0, 2))
    errors = {"located": located_errors(xy, true_xy), "calibration": np.linalg.norm(xy - ideal, axis=-1)}
    return summary, cal, errors


def errors_report(errors):
    """The summary's last line: located part centres against the true ones, and the calibration's share."""
    e, c = errors["located"] * 1e3, errors["calibration"] * 1e3
    if not len(e):
        return "no parts located"
    return (f"located part centres vs the true ones: mean {e.mean():.2f} mm, max {e.max():.2f} mm "
            f"(the calibration's share, vs the true camera at the same pixels: mean {c.mean():.2f} mm, "
            f"max {c.max():.2f} mm)")


def run(args):
    """The ``labkit demo`` subcommand: kinematics, the sorting cell, the offline pages; returns the exit status."""
    ok = kinematics_report(args.seed)
    html_dir = None if args.no_html else args.out
    no_pages = None
    if html_dir:
        # lazy: labkit.viz is loaded only when pages are wanted (a Pi's `labkit` never needs it)
        from labkit.viz.html import html_export_problem
        no_pages = html_export_problem()       # no viz extra (a Pi's [pi] install): print, write no page
        html_dir = None if no_pages else html_dir
    if html_dir:
        os.makedirs(html_dir, exist_ok=True)
    if not args.kinematics_only:
        print("\n== 2. [ParallelScara]'s sorting cell: calibration -> camera -> detection -> classifier -> "
              "SCARA (mock GPIO)\n")
        kind = getattr(args, "calibration", "full")
        t0 = time.perf_counter()
        cal = calibrate_cell(args.seed)
        t_cal = time.perf_counter() - t0
        print(calibration_report(cal, kind) + "\n")
        summary, cal, errors = sorting_cell(args.seed, args.parts, kind, cal=cal,
                                            html=os.path.join(html_dir, "sorting.html") if html_dir else None,
                                            camera=getattr(args, "camera", "renderer"))
        summary.seconds = {"calibration": t_cal, **summary.seconds}
        summary.seconds["total"] += t_cal
        print(summary.table())
        print(errors_report(errors))
        ok = ok and not summary.errors and summary.placed == summary.found > 0
    if html_dir:
        from labkit.viz import demo_html   # lazy: the viz extra (meshcat) draws the pages; the demo runs without

        path = demo_html(os.path.join(html_dir, "robots.html"))
        print(f"\n== 3. Offline 3-D views in {html_dir}/: robots.html (the three robots animated)"
              + ("" if args.kinematics_only else ", sorting.html (the sorting run replayed)"))
        print(f"   open {os.path.abspath(path)} in a browser; no network needed")
    elif no_pages:
        print("\n== 3. Offline 3-D views (robots.html" + ("" if args.kinematics_only else ", sorting.html")
              + f"): not written; {no_pages}, then run labkit demo again (--no-html skips them)")
    return 0 if ok else 1
