"""The end-to-end sorting job of [ParallelScara]: camera -> detection -> crop -> classification -> SCARA sorts.

:func:`run_sorting_demo` renders a synthetic worktable of good and defective zinc-plated parts
(:func:`labkit.vision.worktable`), detects the parts in one frame (``detect=``, default
:func:`labkit.vision.detect_parts`, Fig A.5), crops 90x90 px around each
(:func:`labkit.learn.capture_crops`; resampled to the classifier's training scale, 0.241 mm/px,
measured at each part on the camera model, so a camera mounted at another height,
``camera_height=``, or the lens's distortion does not change the parts' size), classifies the
crops, and plans and executes Fig A.1 (:func:`labkit.cells.plan`, :func:`labkit.cells.execute`):
good parts into the green tray, defective ones into the blue. The robot is ``hardware/parallel_scara.toml``'s on the mock GPIO, the
parts moved as its pins say (:func:`carry_parts_by_pins`), so a second frame can check the table
is empty; ``robot="sim"`` runs the same loop on :class:`~labkit.cells.sim_scara.SimScara`.

The classifier is the small Fig 16 CNN shipped in the package (:data:`SHIPPED_MODEL`, made by
``tools/train_shipped_model.py``) run through OpenCV's dnn, the Pi's path, so the demo never
imports torch; ``train=True`` trains it on the fly (:func:`train_demo_classifier`, needs torch).

**A threshold that follows the camera.** Another room's light, exposure, gain or white balance
shifts every crop (``camera=`` simulates one, :func:`labkit.learn.apply_camera`). With
``calibrate=5`` the operator first lays out five parts known to be good; :func:`calibrate_tone`
fits the tone curve mapping their crops onto the classifier's training parts, and every crop is
corrected by it. ``predict_proba`` is untouched: a crop goes to the defective tray where its
defect probability exceeds the classifier's ``threshold`` (the sidecar's: chosen on the training's
validation split so that at most 2.5 % of its good parts are flagged; 0.5 without one).
"""

import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from labkit.cells.pickplace import execute, plan
from labkit.cells.sim_scara import SimScara, part_under
from labkit.errors import InputError, LabkitError
from labkit.hardware import gripper_events, joints_at, load_robot, pulse_path
from labkit.hardware.configs import robot_config as shipped_config
from labkit.learn.camera import ToneCalibration, apply_camera
from labkit.learn.demo_classifier import SHIPPED_MODEL, train_demo_classifier
from labkit.learn.deploy import OnnxClassifier
from labkit.learn.folder import capture_crops
from labkit.printing import rounded
from labkit.vision import detect_parts, metres_per_pixel, scara_camera, worktable

__all__ = ["SortingSummary", "calibrate_tone", "carry_parts_by_pins", "run_sorting_demo"]

#: seed offset of the calibration table (good parts only) the operator lays out before sorting
CALIBRATION_SEED = 7919



@dataclass
class SortingSummary:
    """What the sorting job did; ``str(summary)`` is :meth:`table`.

    Parameters
    ----------
    parts_on_table, found, classified, placed, correct : int
        Parts on the table, detected, labelled, placed without an error, and labelled right.
    errors : list of str
        One message per part that failed (unreachable, or the magnet found nothing).
    rows : list of dict
        Per detected part: ``index``, ``pixel`` (u, v) px, ``robot`` (x, y) m, ``label``,
        ``p_defect``, ``truth``, ``box`` ("green" or "blue") and ``status``.
    table_empty_after : bool
        A second camera frame finds no part left on the table.
    in_right_box : int
        Parts lying in the tray of their true class afterwards.
    seconds : dict of str to float
        Wall time of each stage.
    html : str, optional
        Path of the HTML replay, when one was written.
    calibration : ToneCalibration, optional
        The tone calibration the crops went through.

    Examples
    --------
    >>> from labkit.cells import run_sorting_demo
    >>> out = run_sorting_demo(seed=0, n_parts=2, robot="sim")
    >>> [(r["label"], r["truth"], r["box"]) for r in out.rows]
    [('defective', 'defective', 'blue'), ('good', 'good', 'green')]
    >>> print(out)
    part  pixel (u, v)    robot (x, y) mm     class      p(defect)  truth      box    status
    ...
    parts on the table 2, found 2, classified 2 (2 correct), placed 2 (2 in the right tray), errors 0; table empty afterwards: yes
    time: ...
    """

    parts_on_table: int = 0
    found: int = 0
    classified: int = 0
    placed: int = 0
    correct: int = 0
    errors: list = field(default_factory=list)
    rows: list = field(default_factory=list)
    table_empty_after: bool = False
    in_right_box: int = 0
    seconds: dict = field(default_factory=dict)
    html: str = None
    calibration: object = None

    def table(self):
        """The summary as plain text: a line per row (robot position in mm), the counts, timings, replay and errors.

        Examples
        --------
        >>> from labkit.cells import SortingSummary
        >>> print(SortingSummary(parts_on_table=3, found=3, seconds={"total": 0.5}).table())
        part  pixel (u, v)    robot (x, y) mm     class      p(defect)  truth      box    status
        ----  --------------  ------------------  ---------  ---------  ---------  -----  ------
        <BLANKLINE>
        parts on the table 3, found 3, classified 0 (0 correct), placed 0 (0 in the right tray), errors 0; table empty afterwards: no
        time: total 0.5 s
        """
        lines = ["part  pixel (u, v)    robot (x, y) mm     class      p(defect)  truth      box    status",
                 "----  --------------  ------------------  ---------  ---------  ---------  -----  ------"]
        for r in self.rows:
            lines.append(f"{r['index']:>4}  ({r['pixel'][0]:6.1f}, {r['pixel'][1]:5.1f})  "
                         f"({rounded(r['robot'][0] * 1e3, 2):7.2f}, {rounded(r['robot'][1] * 1e3, 2):7.2f})  {r['label']:<9}  "
                         f"{r['p_defect']:9.3f}  {r['truth']:<9}  {r['box']:<5}  {r['status']}")
        lines.append("")
        lines.append(f"parts on the table {self.parts_on_table}, found {self.found}, classified {self.classified} "
                     f"({self.correct} correct), placed {self.placed} ({self.in_right_box} in the right tray), "
                     f"errors {len(self.errors)}; table empty afterwards: {'yes' if self.table_empty_after else 'no'}")
        if self.calibration is not None:
            lines.append(f"camera calibrated on good parts: {self.calibration!r}")
        t = ", ".join(f"{k} {v:.1f} s" for k, v in self.seconds.items())
        lines.append(f"time: {t}")
        if self.html:
            lines.append(f"replay: {self.html}")
        for e in self.errors:
            lines.append(f"error: {e}")
        return "\n".join(lines)

    def __str__(self):
        return self.table()


def carry_parts_by_pins(scene, robot, since=0, pick_radius=0.004):
    """Move ``scene``'s parts (table x, y in m, in place) as the robot's magnet did, read from its mock pins alone.

    At each switch of the magnet's pin (:func:`labkit.hardware.gripper_events`) the TCP is where the
    STEP pulses so far put it (:func:`labkit.hardware.joints_at`): on lifts the nearest part within
    ``pick_radius`` m, off drops the part held.

    Parameters
    ----------
    scene : labkit.vision.Scene
        The table.
    robot : labkit.hardware.Robot
        The SCARA on the mock pins, after it ran.
    since : int
        Timeline mark before the run (:meth:`~labkit.hardware.timeline.Timeline.mark`).
    pick_radius : float
        How far from the TCP, m, a part's centre may be.

    Returns
    -------
    list
        Per switch-on, the part lifted or None.

    Examples
    --------
    >>> from labkit.cells import carry_parts_by_pins
    >>> from labkit.hardware import load_robot
    >>> from labkit.vision import worktable
    >>> scene = worktable(1, 0.0, seed=0)
    >>> part = scene.parts[0]
    >>> robot = load_robot("parallel_scara", backend="mock")
    >>> robot.pick(*part.position); robot.place(0.0, 0.12)
    >>> robot.close()
    >>> carry_parts_by_pins(scene, robot) == [part]
    True
    >>> [round(v * 1e3, 1) for v in part.position]     # mm: where the steps put the TCP, near (0, 120)
    [-0.2, 120.1]
    """
    events = gripper_events(robot, since)
    if not events:
        return []
    tcp = robot.model.tool_position(joints_at(robot, [t for t, _ in events], since))
    held, lifted = None, []
    for (_, on), p in zip(events, tcp):
        if on:
            held = part_under(scene.parts, p, pick_radius)
            lifted.append(held)
        elif held is not None:
            held.position = (float(p[0]), float(p[1]))
            held = None
    return lifted


def calibrate_tone(good_crops, model=None, reference=None, max_correction=2.0):
    """The camera's :class:`~labkit.learn.ToneCalibration`, fitted on crops of parts the operator marked good.

    Parameters
    ----------
    good_crops : array_like, uint8, shape (N, 90, 90, 3)
        Crops of good parts on the actual camera; 5 are enough.
    model : OnnxClassifier, DefectCNN or path, optional
        The classifier whose training camera to match, by its ``tone_reference`` (the ONNX sidecar's
        or a DefectCNN's ``tone_reference_``); default the shipped one.
    reference : array_like, shape (3, 14), optional
        The reference quantiles directly (:func:`labkit.learn.tone_quantiles` of good training crops).
    max_correction : float
        Largest accepted correction factor.

    Returns
    -------
    ToneCalibration

    Examples
    --------
    A camera with gamma 1.4 (darker): five good parts give back about 1 / 1.4.

    >>> from labkit.cells import calibrate_tone
    >>> from labkit.learn import apply_camera, capture_crops
    >>> from labkit.vision import scara_camera, worktable
    >>> scene, cam = worktable(5, 0.0, seed=1), scara_camera()
    >>> frame, _ = scene.render(cam, seed=1)
    >>> crops, _ = capture_crops(apply_camera(frame[None], gamma=1.4)[0], mask=scene.work_mask(cam))
    >>> round(calibrate_tone(crops).exponent_, 1)
    0.7
    """
    if reference is None:
        if model is None or isinstance(model, (str, Path)):
            model = OnnxClassifier(SHIPPED_MODEL if model is None else model)
        ref = getattr(model, "metadata", {}).get("tone_reference") if hasattr(model, "metadata") else \
            getattr(model, "tone_reference_", None)
        if ref is None:
            raise InputError(f"{model!r} carries no tone_reference (the pixel quantiles of its good training parts); "
                             "pass reference=labkit.learn.tone_quantiles(good_training_crops)")
        reference = ref
    return ToneCalibration(reference, max_correction).fit(good_crops)


def _shifted(image, camera, seed):
    """The frame as the actual camera gives it (``camera``: apply_camera's settings; None: the renderer's)."""
    if not camera:
        return image
    if "zoom" in camera:
        raise InputError("camera may change gamma, gain, white_balance, blur and noise of the frames; a zoom "
                         "is another camera height: pass camera_height= (m), and the crops are resampled to the "
                         "classifier's scale from the camera calibration (lab 05), not corrected by a tone curve")
    return apply_camera(image[None], **camera, seed=seed)[0]


def _crops(image, blobs, to_table):
    """capture_crops of ``blobs``, each resampled to the classifier's 0.241 mm/px as ``to_table`` measures it there
    (``to_table`` None: 90 frame pixels, not resampled)."""
    uv = [b.centroid for b in blobs]
    return capture_crops(image, blobs=blobs, scale=metres_per_pixel(to_table, uv) if uv and to_table else None)


def _calibration_crops(n, camera, seed, cam, resample):
    """Crops of ``n`` good parts on a table of their own, seen by the actual camera ``cam`` (the operator's
    calibration)."""
    scene = worktable(int(n), 0.0, seed=seed + CALIBRATION_SEED)
    frame, _ = scene.render(cam, noise=1.0, seed=seed + CALIBRATION_SEED)
    frame = _shifted(frame, camera, seed + CALIBRATION_SEED)
    crops, _ = _crops(frame, detect_parts(frame, mask=scene.work_mask(cam)), cam.pixel_to_table if resample else None)
    if not len(crops):
        raise LabkitError(f"the calibration table of {n} good parts showed no part to the detector")
    return crops


class _PinScara:
    """The SCARA of a robot TOML on the mock GPIO; the parts move as its pins say (:func:`carry_parts_by_pins`)."""

    def __init__(self, scene, robot_config=None):
        self.robot = load_robot(str(robot_config or shipped_config("parallel_scara")), backend="mock")
        self.scene, self.mark, self.close = scene, self.robot.timeline.mark(), self.robot.close

    def lifted(self, steps):
        return carry_parts_by_pins(self.scene, self.robot, self.mark)

    def path(self):
        return pulse_path(self.robot, dt=0.05, since=self.mark)[1]


class _SimCell:
    """The kinematic :class:`~labkit.cells.sim_scara.SimScara`, which carries the parts itself."""

    def __init__(self, scene, robot_config=None):
        self.robot = SimScara(scene=scene, pick_radius=0.004)
        self.path, self.close = self.robot.joint_path, lambda: None

    def lifted(self, steps):
        return [s["held"] for s in steps if "held" in s]


# robot= names: each gives a PickPlaceRobot (.robot), what its magnet lifted (.lifted(steps), one entry
# per pick that ran), its joint path for the replay (.path()) and close()
_ROBOTS = {"mock": _PinScara, "sim": _SimCell}


def _classifier(model, train, seed, progress):
    """The classifier of run_sorting_demo's ``model`` and ``train``, and the temporary folder of a trained one."""
    if model is None and not train:
        if not SHIPPED_MODEL.is_file():
            raise LabkitError(f"the shipped classifier {SHIPPED_MODEL} is missing; run tools/train_shipped_model.py "
                              "or pass train=True (needs torch)")
        return OnnxClassifier(SHIPPED_MODEL), None
    if model is None:
        cnn = train_demo_classifier(seed, progress=progress)
        tmp = tempfile.TemporaryDirectory()
        return OnnxClassifier(cnn.to_onnx(Path(tmp.name) / "demo_cnn.onnx")), tmp
    if isinstance(model, (str, Path)):
        return OnnxClassifier(model), None
    return model, None


def run_sorting_demo(seed=0, html=None, n_parts=8, defect_rate=0.5, model=None, robot_config=None, progress=None,
                     train=False, locate=None, robot="mock", camera=None, calibrate=0, detect=detect_parts,
                     camera_height=None, resample=True):
    """Sort the parts of a synthetic worktable into a good and a defective tray (the module docstring's job).

    Parameters
    ----------
    seed : int
        Seeds the table, the camera noise and the classifier's training.
    html : path, optional
        Write a self-contained HTML replay (labkit.viz) of the moves over the camera frame.
    n_parts, defect_rate : int, float
        Parts on the table, and the share (0..1) of defective ones.
    model : path or object, optional
        An exported ``.onnx`` classifier or an object with ``predict(crops)``; default :data:`SHIPPED_MODEL`.
    robot_config : path, optional
        The robot TOML (default: the shipped ``parallel_scara``).
    progress : callable, optional
        Passed to the training with ``train=True``.
    train : bool
        With ``model=None``: train :func:`~labkit.learn.train_demo_classifier` and run its ONNX export.
    locate : callable, optional
        Pixels (N, 2) -> table (x, y) (N, 2) m, e.g. a lab 05 calibration's ``pixel_to_table``;
        default the synthetic camera's true model.
    robot : {"mock", "sim"}
        The SCARA on the mock GPIO, or :class:`~labkit.cells.sim_scara.SimScara`.
    camera : dict, optional
        :func:`labkit.learn.apply_camera`'s settings for every frame, e.g. ``{"gamma": 0.7}`` (brighter).
    calibrate : int or ToneCalibration
        Good parts laid out first for :func:`calibrate_tone` (0: none), or a fitted calibration.
    detect : callable
        ``detect(image, mask=mask)`` -> blobs with a ``centroid`` (u, v) px, on the frame sorted from
        and the one afterwards (e.g. an ArUco marker detector).
    camera_height : float, optional
        The lens's height above the table, m (default the paper's 192.8 mm, 0.241 mm/px): a camera
        mounted higher sees the parts smaller. Every crop, at any height, is resampled to the
        classifier's training scale, 0.241 mm/px, measured at its part on the camera model
        (``locate`` where given: :func:`labkit.vision.metres_per_pixel`), so a higher camera and
        the lens's distortion towards the corners give the classifier parts of their trained size.
    resample : bool
        False: crop 90 x 90 frame pixels as [ParallelScara] does, whatever the scale (to measure what
        the resampling buys).

    Returns
    -------
    SortingSummary

    Examples
    --------
    >>> from labkit.cells import run_sorting_demo
    >>> out = run_sorting_demo(seed=0, n_parts=3, robot="sim")
    >>> out.found, out.placed, out.table_empty_after, len(out.errors)
    (3, 3, True, 0)
    """
    if robot not in _ROBOTS:
        raise InputError(f"robot must be 'mock' (the SCARA on mock GPIO) or 'sim' (the kinematic SimScara); got {robot!r}")
    if html is not None:
        from labkit.viz.html import html_export_problem   # lazy: only a replay loads labkit.viz
        problem = html_export_problem()
        if problem:
            raise LabkitError(f"html={str(html)!r}: {problem}; or leave html out")
    t_start = time.perf_counter()
    out = SortingSummary()
    scene = worktable(n_parts, defect_rate, seed=seed)
    cam = scara_camera(height=camera_height)
    to_table = cam.pixel_to_table if locate is None else _checked(locate)
    mask = scene.work_mask(cam)
    image, truth = scene.render(cam, noise=1.0, seed=seed)
    image = _shifted(image, camera, seed)
    out.parts_on_table = len(scene.parts)
    crops, blobs = _crops(image, detect(image, mask=mask), to_table if resample else None)
    out.found = len(blobs)
    out.seconds["vision"] = time.perf_counter() - t_start

    t0 = time.perf_counter()
    clf, tmp = _classifier(model, train, seed, progress)
    out.seconds["training" if (model is None and train) else "model"] = time.perf_counter() - t0
    if isinstance(calibrate, ToneCalibration):
        out.calibration = calibrate
    elif calibrate:
        t0 = time.perf_counter()
        out.calibration = calibrate_tone(_calibration_crops(calibrate, camera, seed, cam, resample), clf)
        out.seconds["camera calibration"] = time.perf_counter() - t0
    if out.calibration is not None and len(crops):
        crops = out.calibration.transform(crops)
    t0 = time.perf_counter()
    if len(crops):
        proba = clf.predict_proba(crops)[:, 1] if hasattr(clf, "predict_proba") else clf.predict(crops).astype(float)
    else:
        proba = np.zeros(0)
    labels = (proba > float(getattr(clf, "threshold", getattr(clf, "threshold_", 0.5)))).astype(int)
    out.classified = len(labels)

    # ground truth per blob: the nearest true part
    tp = np.array([p["pixel"] for p in truth.parts]).reshape(-1, 2)
    uv = np.array([b.centroid for b in blobs], float).reshape(-1, 2)
    nearest = np.linalg.norm(uv[:, None] - tp[None], axis=-1).argmin(axis=1) if len(uv) else np.zeros(0, int)
    true_label = np.array([int(scene.parts[k].defect is not None) for k in nearest], int)
    out.correct = int(np.sum(true_label == labels))

    trays = [next(b for b in scene.boxes if b.name == "box1"),        # GOOD: the green tray, right
             next(b for b in scene.boxes if b.name == "box0")]        # DEFECTIVE: the blue tray, left
    steps = plan(blobs, to_table, [b.position for b in trays],
                 choose_box=labels)
    cell = _ROBOTS[robot](scene, robot_config)
    try:
        execute(cell.robot, steps, errors="skip")
    finally:
        cell.close()
    done = iter(cell.lifted(steps))           # what the magnet lifted, one entry per pick() that ran
    for i, step in enumerate(steps):
        k = step["box"]
        row = {"index": i, "pixel": uv[i], "robot": step["robot"], "label": ("good", "defective")[k],
               "p_defect": float(proba[i]), "truth": ("good", "defective")[true_label[i]],
               "box": ("green", "blue")[k], "status": "placed"}
        held = next(done, None) if "held" in step else None
        if "error" in step:
            row["status"] = "error"
            out.errors.append(f"part {i}: {step['error']}")
        else:
            out.placed += 1
            if held is None:
                row["status"] = "missed"
                out.errors.append(f"part {i}: the magnet found no part at "
                                  f"{rounded(step['robot'] * 1e3, 1).tolist()} mm")
        out.rows.append(row)
    out.seconds["sorting"] = time.perf_counter() - t0
    after, _ = scene.render(cam, noise=1.0, seed=seed + 1)
    after = _shifted(after, camera, seed + 1)
    out.table_empty_after = len(detect(after, mask=mask)) == 0
    for part in scene.parts:
        out.in_right_box += int(trays[int(part.defect is not None)].contains(part.position))
    if html is not None:
        out.html = str(_replay(html, image, cam, cell.robot.model, cell.path()))
    if tmp is not None:
        tmp.cleanup()
    out.seconds["total"] = time.perf_counter() - t_start
    return out


def _checked(locate):
    """``locate`` with its answer checked: finite table positions, one per pixel."""
    def to_table(uv):
        xy = np.asarray(locate(uv), float)
        if xy.shape != np.shape(uv) or not np.isfinite(xy).all():
            raise LabkitError(f"locate(pixels) must return finite table positions of shape {np.shape(uv)} (metres); "
                              f"got shape {xy.shape}")
        return xy
    return to_table


def _replay(path, image, cam, model, traj):
    """HTML replay: the camera frame re-sampled on the table, the SCARA animated along ``traj`` (N, 2) rad."""
    from labkit.viz import Viewer   # lazy: a 3-D view is optional; the Pi's run never loads labkit.viz
    from labkit.viz.scenes import table_texture
    corners = cam.pixel_to_table(np.array([[0.0, 0.0], [cam.size[0] - 1.0, cam.size[1] - 1.0]]), 0.0)
    (x0, y1), (x1, y0) = corners
    v = Viewer(live=False, title="labkit: sorting good and defective parts")
    v.table(size=(x1 - x0, y1 - y0), center=((x0 + x1) / 2, (y0 + y1) / 2),
            image=table_texture(image, cam.table_to_pixel, (x0, x1), (y0, y1), res=0.0005))
    v.camera_frustum(cam.world_from_camera, K=cam.K, image_size=cam.size, depth=cam.centre[2])
    v.animate(model, traj, dt=0.04)
    return v.save_html(str(path))
