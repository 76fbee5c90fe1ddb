"""Labs 05, 06, 07, 10, 11 and 12: a plausible slip fails a visible check whose message names what is wrong.

Each case is a crafted answer with one mistake a student makes (swapped arguments, degrees for
radians, a transpose, (row, column) for (x, y), a flipped sign, mm for m, the wrong normalisation).
It runs through the *visible* part of its test cell, taken from the solution as ``labkit assign``
gives it to students (:func:`labkit.grading.make_exercise`), in a namespace where the lab's
own cells have run; the check must fail with an ``AssertionError`` whose message names the wrong
quantity and does not blame a right one. The solution itself passes every visible check here.

Cheap on purpose: the labs' 3-D viewer cells and lab 12's recogniser training are not run (lab 12's
recognised sequences are set by hand), and nothing is graded in a kernel.
"""

import textwrap
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
matplotlib = pytest.importorskip("matplotlib")
pytest.importorskip("cv2")

from labkit.grading import make_exercise, read_notebook  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

#: per lab: its cells not to run (3-D viewers, training) and code that stands in for what they bound
LABS = {
    "lab05_calibration": ((), ""),
    "lab06_detection": (("lab06-demo-3d",), ""),
    "lab07_localisation": (("lab07-demo-3d",), ""),
    "lab10_dmp": (("lab10-panda",), ""),
    "lab11_impedance": (("lab11-handover", "lab11-handover-3d"), ""),
    "lab12_skills": (("lab12-q8-demo", "lab12-q8-replay-view"),
                     "video_seq, audio_seq = [1, 4, 3, 9], [1, 4, 3, 9, 10]   # task 3, one primitive missed on video"),
}


class Lab:
    """A lab's namespace after its own and its solution's cells, and its visible checks by grade_id."""

    def __init__(self, stem):
        skip, stand_in = LABS[stem]
        nb = read_notebook(ROOT / "solutions" / f"{stem}.ipynb")
        exercise = make_exercise(nb, str(ROOT / "solutions" / f"{stem}.ipynb"))    # as students get it
        self.ns, self.visible = {"__name__": "__lab__"}, {}
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt  # lazy: only after the Agg backend is chosen
        for cell, student in zip(nb.cells, exercise.cells, strict=True):
            if cell.cell_type != "code":
                continue
            meta = cell.metadata.get("nbgrader", {})
            gid = meta.get("grade_id")
            if meta.get("grade") and not meta.get("solution"):            # a test cell: its visible part
                self.visible[gid] = student.source
                assert "BEGIN HIDDEN TESTS" not in student.source
            elif gid not in skip:
                exec(compile(cell.source, f"{stem}:{gid}", "exec"), self.ns)
        exec(stand_in, self.ns)
        plt.close("all")

    def message(self, test, answer=""):
        """The AssertionError message of visible check ``test`` with ``answer`` in place; None if it passes."""
        ns = dict(self.ns)
        exec(textwrap.dedent(answer), ns)
        try:
            exec(compile(self.visible[test], test, "exec"), ns)
        except AssertionError as exc:
            return str(exc)
        return None


@pytest.fixture(scope="module")
def labs():
    cache = {}

    def get(stem):
        if stem not in cache:
            cache[stem] = Lab(stem)
        return cache[stem]
    return get


def _px2xy(x, y):
    return (f"def px2xy(uv, sc, v_x, v_y, t_y):\n    uv = np.asarray(uv, dtype=float)\n"
            f"    return np.stack([{x}, {y}], axis=-1)\n")


_GRAD = """
def gradient_magnitude(gray):
    g = np.asarray(gray, dtype=np.float32)
    H = cv2.Sobel(g, cv2.CV_32F, 0, 1, ksize=3, borderType={border})
    Vv = cv2.Sobel(g, cv2.CV_32F, 1, 0, ksize=3, borderType={border})
    return {E}
"""

_FOV = """
def fov_offset(box, d, theta=np.deg2rad(78), N=800, frame=(640, 480)):
    b = np.asarray(box, float)
    t = {t}
    return np.array([d * ({x}) / 2 * t, d * ({y}) / 2 * t])
"""

_TWO = """
def two_cameras(box_top, box_side, H, D, theta=np.deg2rad(78), N=800):
    bt, bs = np.asarray(box_top, float), np.asarray(box_side, float)
    t = np.tan(theta / N)
    ox, oy = ((bt[0] + bt[1]) - {nx}) / 2, ((bt[2] + bt[3]) - {ny}) / 2
    oz = ((bs[2] + bs[3]) - 640) / 2
    a, b = oz * t, oy * t
    d1 = {d1}
    return {ret}
"""

_LWR = """
def lwr_weights(t, y, n, alpha=ALPHA, beta=BETA, alpha_x=ALPHA_X):
    s = np.asarray(t, dtype=float) - t[0]
    y = np.asarray(y, dtype=float)
    tau, g, y0 = s[-1], y[-1], y[0]
    yd = np.gradient(y, s, edge_order=2)
    ydd = np.gradient(yd, s, edge_order=2)
    f_target = {f}
    x = {x}
    c, h = centres_widths(n, alpha_x)
    psi = basis(x, c, h)
    xi = {xi}
    return (psi.T @ (xi * f_target)) / (psi.T @ (xi ** 2))
"""
_LWR_OK = {"f": "tau ** 2 * ydd - alpha * (beta * (g - y) - tau * yd)", "x": "np.exp(-alpha_x * s / tau)", "xi": "x * (g - y0)"}

_SETTLE = """
def settle_index(errors, threshold, n=500):
    count = 0
    for i, e in enumerate(np.asarray(errors, dtype=float)):
        count = {count}
        if count >= n:
            return {ret}
    return -1
"""

_EQ67 = """
def fuse_eq67(video, audio, library=TASKS):
    best, best_fq = None, -1.0
    for AGx in audio:
        for VGy in video:
            fq = AGx.coverage * VGy.coverage * skills.coverage(library[AGx.group], library[VGy.group])
            if fq > best_fq:
                best, best_fq = (AGx, VGy), fq
    AGx, VGy = best
    return {ret}
"""

_TOTAL = """
def total_steps(items):
    out = {init}
    for it in items:
        if it[0] == "move":
            for axis, s in it[1]:
                out[axis] = out.get(axis, 0) + {steps}
    return out
"""

# (lab, visible check, the slip, the answer with it, what the message must say, what it must not blame)
SLIPS = [
    # lab05: eq 4, its fit, the max error, the full calibration, the RMS reprojection error
    ("lab05_calibration", "test_px2xy", "u and v swapped",
     _px2xy("sc * uv[..., 1] - v_x", "-sc * uv[..., 0] + v_y + t_y"), ["swapped", "uv[..., 0]"], ["minus in front"]),
    ("lab05_calibration", "test_px2xy", "t_y forgotten",
     _px2xy("sc * uv[..., 0] - v_x", "-sc * uv[..., 1] + v_y"), ["adds t_y"], ["both lines"]),
    ("lab05_calibration", "test_px2xy", "+v_x for -v_x",
     _px2xy("sc * uv[..., 0] + v_x", "-sc * uv[..., 1] + v_y + t_y"), ["subtracts v_x", "x = "], ["t_y"]),
    ("lab05_calibration", "test_px2xy", "millimetres out",
     _px2xy("1e3 * (sc * uv[..., 0] - v_x)", "1e3 * (-sc * uv[..., 1] + v_y + t_y)"), ["metres", "not mm"], []),
    ("lab05_calibration", "test_fit_scale", "t_y left in the right-hand side", """
def fit_scale(corners_px, corners_table, t_y):
    uv, xy = np.asarray(corners_px, float).reshape(-1, 2), np.asarray(corners_table, float).reshape(-1, 2)
    n = len(uv)
    A = np.zeros((2 * n, 3))
    A[:n, 0], A[:n, 1] = uv[:, 0], -1.0
    A[n:, 0], A[n:, 2] = -uv[:, 1], 1.0
    (sc, v_x, v_y), *_ = np.linalg.lstsq(A, np.concatenate([xy[:, 0], xy[:, 1]]), rcond=None)
    return sc, v_x, v_y
""", ["v_y", "t_y", "right-hand side"], ["v_x / s_c"]),
    ("lab05_calibration", "test_fit_scale", "(v_x, v_y, s_c) returned", """
def fit_scale(corners_px, corners_table, t_y):
    ref = V.ScaleCalibration.from_corners(corners_px, corners_table)
    return ref.v_x, ref.v_y, ref.scale
""", ["(s_c, v_x, v_y) in that order"], ["signs"]),
    ("lab05_calibration", "test_max_error", "squared distance",
     "def max_error(pred, true):\n    return float((np.sum((np.asarray(pred) - np.asarray(true)) ** 2, axis=-1)).max())\n",
     ["squared distance", "square root"], []),
    ("lab05_calibration", "test_max_error", "mean for max",
     "def max_error(pred, true):\n    return float(np.linalg.norm(np.asarray(pred) - np.asarray(true), axis=-1).mean())\n",
     ["mean", "largest"], []),
    ("lab05_calibration", "test_full_table_error", "millimetres", """
def full_table_error(images, table_image, truth):
    cal = V.calibrate_camera(images).set_table(table_image)
    d = cal.pixel_to_table(truth.board['pixel']) - truth.board['world'][:, :2]
    return 1e3 * float(np.linalg.norm(d, axis=-1).max())
""", ["millimetres", "return metres"], []),
    ("lab05_calibration", "test_rms_reprojection", "mean distance for RMS", """
def rms_reprojection(obj, img_pts, R, t, K, dist):
    p, _ = cv2.projectPoints(np.asarray(obj, float).reshape(-1, 3), cv2.Rodrigues(np.asarray(R, float))[0],
                             np.asarray(t, float), K, dist)
    return float(np.mean(np.linalg.norm(p.reshape(-1, 2) - np.asarray(img_pts, float).reshape(-1, 2), axis=1)))
""", ["the mean distance"], ["pass dist", "R.T"]),
    ("lab05_calibration", "test_rms_reprojection", "R transposed", """
def rms_reprojection(obj, img_pts, R, t, K, dist):
    p, _ = cv2.projectPoints(np.asarray(obj, float).reshape(-1, 3), cv2.Rodrigues(np.asarray(R, float).T)[0],
                             np.asarray(t, float), K, dist)
    d = p.reshape(-1, 2) - np.asarray(img_pts, float).reshape(-1, 2)
    return float(np.sqrt(np.mean(np.sum(d ** 2, axis=1))))
""", ["R.T"], ["mean"]),
    # lab06: Sobel, centroids, the marker, eq 5's correction, the loop
    ("lab06_detection", "test_gradient_magnitude", "|H| + |V|",
     _GRAD.format(border="cv2.BORDER_REPLICATE", E="np.abs(H) + np.abs(Vv)"), ["|H| + |V|"], ["border", "uint8"]),
    ("lab06_detection", "test_gradient_magnitude", "one kernel only (V)",
     _GRAD.format(border="cv2.BORDER_REPLICATE", E="np.abs(Vv)"), ["|V| alone", "add H"], ["border"]),
    ("lab06_detection", "test_gradient_magnitude", "normalised kernels",
     _GRAD.format(border="cv2.BORDER_REPLICATE", E="np.sqrt(H ** 2 + Vv ** 2) / 8"), ["divided by 8"], ["border"]),
    ("lab06_detection", "test_gradient_magnitude", "OpenCV's default border",
     _GRAD.format(border="cv2.BORDER_DEFAULT", E="np.sqrt(H ** 2 + Vv ** 2)"), ["BORDER_REFLECT_101", "replicate"], []),
    ("lab06_detection", "test_part_centroids", "(row, column) for (x, y)", """
from scipy import ndimage
def part_centroids(E, mask, threshold=25, min_area=60):
    B = ((np.asarray(E) > threshold) & np.asarray(mask, bool)).astype(np.uint8)
    n, lab, stats, _ = cv2.connectedComponentsWithStats(B, connectivity=8)
    keep = stats[:, cv2.CC_STAT_AREA] >= min_area
    keep[0] = False
    filled = ndimage.binary_fill_holes(keep[lab]).astype(np.uint8)
    n, lab, stats, cents = cv2.connectedComponentsWithStats(filled, connectivity=8)
    c = cents[1:][stats[1:, cv2.CC_STAT_AREA] >= 2 * min_area]
    return c[np.argsort(c[:, 0])][:, ::-1].reshape(-1, 2)
""", ["(row, column)", "(x, y)"], ["holes"]),
    ("lab06_detection", "test_part_centroids", "holes not filled", """
def part_centroids(E, mask, threshold=25, min_area=60):
    B = ((np.asarray(E) > threshold) & np.asarray(mask, bool)).astype(np.uint8)
    n, lab, stats, _ = cv2.connectedComponentsWithStats(B, connectivity=8)
    keep = stats[:, cv2.CC_STAT_AREA] >= min_area
    keep[0] = False
    n, lab, stats, cents = cv2.connectedComponentsWithStats(keep[lab].astype(np.uint8), connectivity=8)
    c = cents[1:][stats[1:, cv2.CC_STAT_AREA] >= 2 * min_area]
    return c[np.argsort(c[:, 0])].reshape(-1, 2)
""", ["fill the holes"], ["(row, column)"]),
    ("lab06_detection", "test_marker_centroid", "thresholds on the BGR bands", """
def marker_centroid(image, thresholds):
    t = np.asarray(thresholds)
    m = np.ones(image.shape[:2], bool)
    for k in range(3):
        m &= (image[..., k] >= t[k, 0]) & (image[..., k] <= t[k, 1])
    n, lab, stats, cents = cv2.connectedComponentsWithStats(m.astype(np.uint8), connectivity=8)
    return None if n <= 1 else tuple(cents[1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))])
""", ["BGR", "image[..., 2]"], []),
    ("lab06_detection", "test_marker_centroid", "the first region, not the largest", """
def marker_centroid(image, thresholds):
    t = np.asarray(thresholds)
    rgb = image[..., ::-1]
    m = np.ones(image.shape[:2], bool)
    for k in range(3):
        m &= (rgb[..., k] >= t[k, 0]) & (rgb[..., k] <= t[k, 1])
    n, lab, stats, cents = cv2.connectedComponentsWithStats(m.astype(np.uint8), connectivity=8)
    return None if n <= 1 else tuple(cents[1])
""", ["first region, not the largest"], ["BGR"]),
    ("lab06_detection", "test_corrected_angles", "Delta phi' added (the sign)", """
def corrected_angles(model, phi_cmd, target, observed):
    dphi = -(np.asarray(model.ikine_geometric(np.asarray(target, float)))
             - np.asarray(model.ikine_geometric(np.asarray(observed, float))))
    return np.asarray(phi_cmd, float) + dphi
""", ["doubled", "sign"], []),
    ("lab06_detection", "test_corrected_angles", "Delta phi' alone", """
def corrected_angles(model, phi_cmd, target, observed):
    return -(np.asarray(model.ikine_geometric(np.asarray(target, float)))
             - np.asarray(model.ikine_geometric(np.asarray(observed, float))))
""", ["new command", "not Delta phi' alone"], []),
    ("lab06_detection", "test_sort_parts", "move_to(y, x)", """
def sort_parts(robot, image, to_table, boxes, mask):
    blobs = V.detect_parts(image, mask=mask)
    for i, (x, y) in enumerate(to_table(np.array([b.centroid for b in blobs])) if blobs else []):
        robot.move_to(y, x)
        robot.pick()
        robot.move_to(*boxes[i % len(boxes)])
        robot.place()
    robot.home()
    return len(blobs)
""", ["(y, x)", "move_to(x, y)"], ["pixels"]),
    ("lab06_detection", "test_sort_parts", "pixels sent to the robot", """
def sort_parts(robot, image, to_table, boxes, mask):
    blobs = V.detect_parts(image, mask=mask)
    for i, (x, y) in enumerate(np.array([b.centroid for b in blobs])):
        robot.move_to(x, y)
        robot.pick()
        robot.move_to(*boxes[i % len(boxes)])
        robot.place()
    robot.home()
    return len(blobs)
""", ["pixels", "to_table"], ["(y, x)"]),
    # lab07: eqs 3.8-3.9, the one-camera model, its distance, two cameras, FOV vs pinhole
    ("lab07_localisation", "test_box_to_cartesian", "box read as (x_min, y_min, x_max, y_max)", """
def box_to_cartesian(box, pmax_pixel=(640, 480), pmax_cartesian=(1.07, 0.8025)):
    b, P = np.asarray(box, float), np.asarray(pmax_pixel, float)
    return (0.5 * np.array([b[0] + b[2], b[1] + b[3]]) - P / 2) * np.asarray(pmax_cartesian, float) / P
""", ["(x_min, x_max, y_min, y_max)"], ["P_max / 2"]),
    ("lab07_localisation", "test_box_to_cartesian", "the frame's (640, 480) swapped", """
def box_to_cartesian(box, pmax_pixel=(640, 480), pmax_cartesian=(1.07, 0.8025)):
    b, P = np.asarray(box, float), np.asarray(pmax_pixel, float)[::-1]
    return (0.5 * np.array([b[0] + b[1], b[2] + b[3]]) - P / 2) * np.asarray(pmax_cartesian, float) / P
""", ["640 px along x"], []),
    ("lab07_localisation", "test_box_to_cartesian", "(y, x) returned", """
def box_to_cartesian(box, pmax_pixel=(640, 480), pmax_cartesian=(1.07, 0.8025)):
    b, P = np.asarray(box, float), np.asarray(pmax_pixel, float)
    return ((0.5 * np.array([b[0] + b[1], b[2] + b[3]]) - P / 2) * np.asarray(pmax_cartesian, float) / P)[::-1]
""", ["(y, x)"], []),
    ("lab07_localisation", "test_fov_offset", "the printed sign",
     _FOV.format(t="np.tan(theta / N)", x="frame[0] - (b[0] + b[1])", y="frame[1] - (b[2] + b[3])"),
     ["wrong sign", "printed"], []),
    ("lab07_localisation", "test_fov_offset", "degrees converted again",
     _FOV.format(t="np.tan(np.deg2rad(theta) / N)", x="(b[0] + b[1]) - frame[0]", y="(b[2] + b[3]) - frame[1]"),
     ["already in radians"], ["sign"]),
    ("lab07_localisation", "test_fov_offset", "x and y frames swapped",
     _FOV.format(t="np.tan(theta / N)", x="(b[0] + b[1]) - frame[1]", y="(b[2] + b[3]) - frame[0]"),
     ["N1 = frame[0] = 640", "other way round"], ["sign"]),
    ("lab07_localisation", "test_fit_distance", "the ratio upside down", """
def fit_distance(boxes, calculated):
    u = np.array([L.one_camera_offset(bx, 1.0) for bx in np.asarray(boxes, float)]).ravel()
    c = np.asarray(calculated, float).ravel()
    return float(u @ u / (u @ c))
""", ["upside down"], []),
    ("lab07_localisation", "test_two_cameras", "a and b swapped in d1",
     _TWO.format(nx=640, ny=480, d1="(H + b * D) / (1 - a * b)", ret="np.array([ox * d1 * t, oy * d1 * t, d1])"),
     ["depth d1", "direction is right"], ["order"]),
    ("lab07_localisation", "test_two_cameras", "(d_z, d_x, d_y) order",
     _TWO.format(nx=640, ny=480, d1="(H + a * D) / (1 - a * b)", ret="np.array([d1, ox * d1 * t, oy * d1 * t])"),
     ["another order", "[d_x, d_y, d_z]"], ["d1 = (H"]),
    ("lab07_localisation", "test_two_cameras", "N1 and N2 swapped",
     _TWO.format(nx=480, ny=640, d1="(H + a * D) / (1 - a * b)", ret="np.array([ox * d1 * t, oy * d1 * t, d1])"),
     ["direction d_x / d_z", "- 640"], ["order"]),
    ("lab07_localisation", "test_fov_scale_error", "the ratio inverted",
     "def fov_scale_error(theta, N):\n    return float((1 / np.tan(theta / N)) / ((N / 2) / np.tan(theta / 2)) - 1)\n",
     ["upside down"], []),
    ("lab07_localisation", "test_fov_scale_error", "tan(theta) for tan(theta / 2)",
     "def fov_scale_error(theta, N):\n    return float(((N / 2) / np.tan(theta)) * np.tan(theta / N) - 1)\n",
     ["half the view angle"], []),
    # lab10: phase, centres/widths, basis, forcing, LWR, the difference goal, basis count
    ("lab10_dmp", "test_phase", "no minus sign",
     "def phase(t, tau, alpha_x=ALPHA_X):\n    return np.exp(alpha_x * np.asarray(t, dtype=float) / tau)\n",
     ["x grows", "minus sign"], []),
    ("lab10_dmp", "test_phase", "tau multiplies",
     "def phase(t, tau, alpha_x=ALPHA_X):\n    return np.exp(-alpha_x * np.asarray(t, dtype=float) * tau)\n",
     ["tau divides"], ["sign"]),
    ("lab10_dmp", "test_centres_widths", "centres equally spaced in phase", """
def centres_widths(n, alpha_x=ALPHA_X):
    c = np.linspace(1, np.exp(-alpha_x), n)
    gaps = np.abs(np.diff(c))
    return c, np.log(1 / 0.1) / np.append(gaps, gaps[-1]) ** 2
""", ["equally spaced in phase", "in time"], []),
    ("lab10_dmp", "test_centres_widths", "log10 for ln", """
def centres_widths(n, alpha_x=ALPHA_X):
    c = np.exp(-alpha_x * np.linspace(0, 1, n))
    gaps = np.abs(np.diff(c))
    return c, np.log10(1 / 0.1) / np.append(gaps, gaps[-1]) ** 2
""", ["natural logarithm", "widths"], ["centres\n"]),
    ("lab10_dmp", "test_basis", "transposed (n, T)",
     "def basis(x, c, h):\n    return np.exp(-h * (np.asarray(x, dtype=float)[:, None] - c) ** 2).T\n",
     ["transposed"], []),
    ("lab10_dmp", "test_forcing", "not normalised",
     "def forcing(x, psi, w, y0, g):\n    return (psi @ w) * np.asarray(x, dtype=float) * (g - y0)\n",
     ["not normalised"], ["sign"]),
    ("lab10_dmp", "test_forcing", "(y0 - g)",
     "def forcing(x, psi, w, y0, g):\n    return (psi @ w) / psi.sum(axis=1) * np.asarray(x, dtype=float) * (y0 - g)\n",
     ["sign is flipped", "(g - y0)"], ["normalised"]),
    ("lab10_dmp", "test_lwr", "the tau factors dropped", _LWR.format(**{**_LWR_OK, "f": "ydd - alpha * (beta * (g - y) - yd)"}),
     ["duration", "tau"], ["xi"]),
    ("lab10_dmp", "test_lwr", "xi without (g - y0)", _LWR.format(**{**_LWR_OK, "xi": "x"}), ["(g - y0)", "xi"], ["duration"]),
    ("lab10_dmp", "test_difference_goal", "the demonstration's start not subtracted",
     "def difference_goal(x, y_demo):\n    return np.asarray(x, float) + np.asarray(y_demo, float)[-1]\n",
     ["start is not subtracted"], []),
    ("lab10_dmp", "test_difference_goal", "the displacement's sign",
     "def difference_goal(x, y_demo):\n    y = np.asarray(y_demo, float)\n    return np.asarray(x, float) - (y[-1] - y[0])\n",
     ["wrong sign"], []),
    # lab11: contact force, damping, the simulation, the schedules, the jump, the counter, eq 3.7
    ("lab11_impedance", "test_steady_force", "a rigid wall",
     "def steady_force(k, k_e, x_d, x_e):\n    return k * max(x_d - x_e, 0.0)\n", ["rigid wall", "series"], []),
    ("lab11_impedance", "test_steady_force", "the force's sign",
     "def steady_force(k, k_e, x_d, x_e):\n    return k * k_e / (k + k_e) * (x_e - x_d)\n", ["sign is flipped"], []),
    ("lab11_impedance", "test_critical_b", "2 sqrt(k / m)",
     "def critical_b(m, k, k_e=0.0):\n    return 2 * np.sqrt((k + k_e) / m)\n", ["2 sqrt(k / m)", "mass"], ["k_e"]),
    ("lab11_impedance", "test_critical_b", "k_e left out",
     "def critical_b(m, k, k_e=0.0):\n    return 2 * np.sqrt(m * k)\n", ["k_e"], ["mass is missing", "mass multiplies"]),
    ("lab11_impedance", "test_zeta_contact", "the ratio inverted",
     "zeta_contact = critical_b(1.0, 300.0, 2e4) / critical_b(1.0, 300.0)\n", ["upside down"], ["ignores k_e"]),
    ("lab11_impedance", "test_simulate_1d", "explicit Euler", """
def simulate_1d(m, b, k, x_d, duration=1.0, dt=1e-3):
    x, v, out = 0.0, 0.0, [0.0]
    for _ in range(int(round(duration / dt))):
        a = (-k * (x - x_d) - b * v) / m
        x += dt * v
        v += dt * a
        out.append(x)
    return np.array(out)
""", ["explicit Euler", "v first"], []),
    ("lab11_impedance", "test_cleaning_K", "the printed middle piece",
     ("def cleaning_K(t):\n    t = np.asarray(t, dtype=float)\n"
     "    return np.where(t < 10, 150.0, np.where(t < 48, 150 + 0.375 * t, 300.0))\n"), ["printed 150 + 0.375 t"], []),
    ("lab11_impedance", "test_table61_K", "steps counted from 0",
     "def table61_K(step):\n    return [300.0, 300.0, 250.0, 250.0, 200.0, 300.0, 300.0][step]\n",
     ["count from 1"], []),
    ("lab11_impedance", "test_jump_offset", "|x_err| as the sum of the components",
     ("def force_jump(K_old, K_new, x_err):\n    return abs(K_new - K_old) * float(np.sum(np.abs(x_err)))\n"
     "def z_offset(F_n, K):\n    return F_n / K\n"), ["Euclidean norm"], []),
    ("lab11_impedance", "test_jump_offset", "z_offset in mm",
     ("def force_jump(K_old, K_new, x_err):\n    return abs(K_new - K_old) * float(np.linalg.norm(x_err))\n"
     "def z_offset(F_n, K):\n    return 1e3 * F_n / K\n"), ["in mm", "metres"], []),
    ("lab11_impedance", "test_settle_index", "a 1-based index",
     _SETTLE.format(count="count + 1 if e < threshold else 0", ret="i + 1"), ["counts from 0"], []),
    ("lab11_impedance", "test_settle_index", "the count never restarts",
     _SETTLE.format(count="count + 1 if e < threshold else count", ret="i"), ["restarts the count"], []),
    ("lab11_impedance", "test_incremental", "X_d - X",
     "def incremental(x, x_d, C, C_max):\n    return min(C, C_max) / C_max * (np.asarray(x_d, float) - np.asarray(x, float))\n",
     ["sign is flipped"], []),
    # lab12: keywords, LCS, coverage, candidates, fusion, steps, teach and replay
    ("lab12_skills", "test_extract", "overlapping phrases counted twice", """
def extract(text, phrases=PHRASES):
    found = []
    for n, ps in phrases.items():
        for ph in ps:
            pat = r"\\b" + r"[\\s\\-,.;:!?]+".join(re.escape(w) for w in ph.split()) + r"\\b"
            found += [(m.start(), n) for m in re.finditer(pat, text, flags=re.IGNORECASE)]
    return [n for _, n in sorted(found)]
""", ["counted again", "no overlaps"], []),
    ("lab12_skills", "test_extract", "sorted by primitive number", """
def extract(text, phrases=PHRASES):
    found = set()
    for n, ps in phrases.items():
        for ph in ps:
            pat = r"\\b" + r"[\\s\\-,.;:!?]+".join(re.escape(w) for w in ph.split()) + r"\\b"
            if re.search(pat, text, flags=re.IGNORECASE):
                found.add(n)
    return sorted(found)
""", ["order of appearance", "not sorted by primitive number"], []),
    ("lab12_skills", "test_lcs", "a contiguous run", """
def lcs(a, b):
    L = np.zeros((len(a) + 1, len(b) + 1), dtype=int)
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            L[i, j] = L[i - 1, j - 1] + 1 if a[i - 1] == b[j - 1] else 0
    return int(L.max())
""", ["contiguous run"], []),
    ("lab12_skills", "test_lcs", "matches by position",
     "def lcs(a, b):\n    return sum(x == y for x, y in zip(a, b))\n", ["different positions"], []),
    ("lab12_skills", "test_coverage", "over the shorter sequence",
     "def coverage(r, g):\n    return lcs(r, g) / min(len(r), len(g)) if len(r) and len(g) else 0.0\n",
     ["shorter sequence", "max(|r|, |g|)"], []),
    ("lab12_skills", "test_coverage", "in percent",
     "def coverage(r, g):\n    return 100 * lcs(r, g) / max(len(r), len(g)) if len(r) and len(g) else 0.0\n",
     ["not a percentage"], []),
    ("lab12_skills", "test_candidates", "group names for Matches", """
def candidates(recognised, library=TASKS):
    scored = sorted(library, key=lambda g: -skills.coverage(recognised, library[g]))
    return scored[:1] + [g for g in scored[1:] if skills.coverage(recognised, library[g]) > 0.5]
""", ["Match(group, coverage)"], []),
    ("lab12_skills", "test_fuse_eq5", "a Match for the group's name", """
def fuse_eq5(video, audio):
    return next(m for m in audio + video if m.group == skills.fuse(video, audio).group)
""", ["group's name (a str)"], []),
    ("lab12_skills", "test_fuse_eq67", "always the audio group", _EQ67.format(ret="AGx.group"), ["always keep the audio"], []),
    ("lab12_skills", "test_fuse_eq67", "the smaller coverage kept",
     _EQ67.format(ret="VGy.group if VGy.coverage < AGx.coverage else AGx.group"), ["smaller coverage"], []),
    ("lab12_skills", "test_total_steps", "signed steps", _TOTAL.format(init='{"x": 0, "y": 0, "z": 0}', steps="int(s)"),
     ["|steps|"], []),
    ("lab12_skills", "test_total_steps", "the unmoved axis missing", _TOTAL.format(init="{}", steps="abs(int(s))"),
     ["'z' is missing"], []),
    ("lab12_skills", "test_teach_and_replay", "the FusionResult returned", """
def teach_and_replay(video_seq, audio_seq, robot):
    fused = skills.fuse(skills.match_groups(video_seq), skills.match_groups(audio_seq),
                        video_seq=video_seq, audio_seq=audio_seq)
    cells.replay(fused.group, robot)
    return fused
""", ["group's name (a str)"], []),
    ("lab12_skills", "test_teach_and_replay", "no replay", """
def teach_and_replay(video_seq, audio_seq, robot):
    return skills.fuse(skills.match_groups(video_seq), skills.match_groups(audio_seq),
                       video_seq=video_seq, audio_seq=audio_seq).group
""", ["no STEP pulse", "cells.replay"], []),
]


def test_every_lab_has_at_least_two_slips_per_lab():
    for stem in LABS:
        assert sum(s[0] == stem for s in SLIPS) >= 2, stem


@pytest.mark.parametrize("stem", sorted(LABS))
def test_the_solution_passes_every_visible_check(labs, stem):
    lab = labs(stem)
    assert lab.visible, f"{stem} has no test cells"
    failed = {test: msg for test in lab.visible if (msg := lab.message(test)) is not None}
    assert not failed, failed


@pytest.mark.parametrize("stem,test,slip,answer,names,not_blamed", SLIPS,
                         ids=[f"{s[0][:5]}-{s[1]}-{s[2]}" for s in SLIPS])
def test_a_slip_gets_a_message_naming_the_wrong_quantity(labs, stem, test, slip, answer, names, not_blamed):
    msg = labs(stem).message(test, answer)
    assert msg is not None, f"{stem} {test}: the slip '{slip}' passes the visible check"
    for text in names:
        assert text in msg, f"{stem} {test}, slip '{slip}': the message does not say {text!r}:\n{msg}"
    for text in not_blamed:
        assert text not in msg, f"{stem} {test}, slip '{slip}': the message blames {text!r}, which is right:\n{msg}"


def test_a_check_fails_on_a_wrong_answer_and_not_on_the_right_one(labs):
    """The harness itself: the right answer passes, a wrong one fails, with the check's own message."""
    lab = labs("lab11_impedance")
    assert lab.message("test_incremental") is None
    msg = lab.message("test_incremental", "def incremental(x, x_d, C, C_max):\n    return np.zeros(2)\n")
    assert msg is not None and msg.startswith("incremental([1, 0], [0, 0], C=50, C_max=100) = [0. 0.]")
