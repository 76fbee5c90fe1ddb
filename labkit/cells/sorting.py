"""The end-to-end sorting job of [ParallelScara]: camera -> detection -> crop -> classification -> SCARA sorts.

:func:`run_sorting_demo` builds a synthetic worktable with good and defective zinc-plated
parts (:func:`labkit.vision.worktable`), takes one camera frame, detects the parts
(:func:`labkit.vision.detect_parts`, [ParallelScara] Fig A.5), crops 90x90 px around each
(:func:`labkit.learn.capture_crops`), classifies the crops, and drives the parallel SCARA
of ``hardware/parallel_scara.toml`` on the mock GPIO (``labkit.hardware.load_robot``) through
[ParallelScara]'s pick-and-place loop (Fig A.1): good parts into the green tray, defective ones into
the blue. A kinematic twin (:class:`labkit.vision.SimScara`) moves the parts in the scene so
a second frame can check the table is empty and every part lies in its tray.

The classifier is, by default, the small Fig 16 CNN shipped in the package
(``labkit/learn/data/defect_cnn.onnx``, made by ``tools/train_shipped_model.py``; see
:data:`SHIPPED_MODEL`), run through OpenCV's dnn -- the path the Pi takes -- so the demo needs
no torch and never imports it. ``train=True`` trains the same network on the fly instead
(seeded, needs torch; :func:`train_demo_classifier`), exports it to ONNX and runs that. With
``model=`` an exported ``.onnx`` classifier (or any object with ``predict``) is used.
"""

import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from labkit.errors import LabkitError

__all__ = ["SortingSummary", "run_sorting_demo", "train_demo_classifier", "SHIPPED_MODEL"]

#: the packaged demo classifier (tools/train_shipped_model.py writes it and its .json sidecar)
SHIPPED_MODEL = Path(__file__).resolve().parent / "data" / "defect_cnn.onnx"

GOOD, DEFECTIVE = 0, 1


@dataclass
class SortingSummary:
    """What the sorting job did. ``rows`` has one dict per detected part."""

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

    def table(self):
        """The summary as a plain-text table."""
        lines = ["part  pixel (u, v)    robot (x, y) mm     class      p(defect)  truth      box    status",
                 "----  --------------  ------------------  ---------  ---------  ---------  -----  ------"]
        for r in self.rows:
            lines.append(f"{r['index']:>4}  ({r['pixel'][0]:6.1f}, {r['pixel'][1]:5.1f})  "
                         f"({r['robot'][0] * 1e3:7.2f}, {r['robot'][1] * 1e3:7.2f})  {r['label']:<9}  "
                         f"{r['p_defect']:9.3f}  {r['truth']:<9}  {r['box']:<5}  {r['status']}")
        lines.append("")
        lines.append(f"parts on the table {self.parts_on_table}, found {self.found}, classified {self.classified} "
                     f"({self.correct} correct), placed {self.placed} ({self.in_right_box} in the right tray), "
                     f"errors {len(self.errors)}; table empty afterwards: {'yes' if self.table_empty_after else 'no'}")
        t = ", ".join(f"{k} {v:.1f} s" for k, v in self.seconds.items())
        lines.append(f"time: {t}")
        if self.html:
            lines.append(f"replay: {self.html}")
        for e in self.errors:
            lines.append(f"error: {e}")
        return "\n".join(lines)

    def __str__(self):
        return self.table()


#: the demo classifier's data: the worktable's own defects (the vision renderer's), strong
DEMO_DATA = dict(defects=("spot", "scratch", "stain"), severity=(0.8, 1.0), gloss=(0.3, 0.8), style="worktable")


def train_demo_classifier(seed=0, n_parts=100, epochs=12, progress=None, return_data=False, threads=2):
    """A small Fig 16 CNN for the worktable's defects (spot, scratch, stain), seeded; a few seconds on 2 cores.

    Trains on ``n_parts`` good + ``n_parts`` defective rendered crops (:data:`DEMO_DATA`, data
    seed ``seed + 1000``), each in 4 rotations, with a grouped 80/20 validation split for early
    stopping. Returns the fitted :class:`DefectCNN` (and ``(train, val)`` with ``return_data``).
    :class:`DefectCNN`'s defaults otherwise (mirrors and shifts of each batch, so patience 5:
    the validation loss of an augmented run is noisier), except ``threads=2``: the shipped model
    was trained on two torch threads, and another thread count sums in another order -- after 25
    epochs the weights differ (equally good: the same validation scores) and
    ``tools/train_shipped_model.py --check`` could no longer confirm the file.
    """
    from labkit.learn.cnn import DefectCNN
    from labkit.learn.data import make_parts_dataset, split_dataset

    ds = make_parts_dataset(n_parts, n_parts, seed=seed + 1000, progress_bar=False, **DEMO_DATA)
    tr, va, _ = split_dataset(ds, (0.8, 0.2, 0.0), seed=seed)
    cnn = DefectCNN(filters=(4, 8), max_epochs=epochs, patience=5, seed=seed, progress=progress, threads=threads).fit(
        tr.images, tr.labels, validation_data=(va.images, va.labels))
    return (cnn, (tr, va)) if return_data else cnn


class _Both:
    """Drive the hardware robot (mock GPIO) and move the scene's parts with a kinematic twin."""

    def __init__(self, robot, twin):
        self.robot, self.twin = robot, twin
        self.q_path = [np.asarray(robot.q, float)]
        self.magnet = [False]

    def move_to(self, x, y):
        self.robot.move_to(x, y)
        self.twin.move_to(x, y)
        self.q_path.append(np.asarray(self.robot.q, float))
        self.magnet.append(self.twin.magnet)

    def pick(self):
        self.robot.pick()
        return self.twin.pick()

    def place(self):
        self.robot.place()
        return self.twin.place()

    def home(self):
        self.robot.home()
        self.twin.move_to(*self.twin.model.home)
        self.q_path.append(np.asarray(self.robot.q, float))


def _config_path():
    """The parallel SCARA's config: the copy shipped with labkit (or the repository's hardware/)."""
    from labkit.hardware.configs import robot_config
    return robot_config("parallel_scara")


def run_sorting_demo(seed=0, html=None, n_parts=8, defect_rate=0.5, model=None, robot_config=None, progress=None,
                     train=False, locate=None):
    """Sort the parts of a synthetic worktable into a good and a defective tray; return a :class:`SortingSummary`.

    Parameters
    ----------
    seed : int
        Seeds the table, the camera noise and the classifier's training.
    html : path, optional
        Write a self-contained HTML replay (labkit.viz) of the robot's moves over the camera frame.
    n_parts, defect_rate : the worktable (:func:`labkit.vision.worktable`)
    model : path to an exported ``.onnx`` classifier, or an object with ``predict(crops)``;
        default: the shipped :data:`SHIPPED_MODEL`, run by OpenCV's dnn (no torch).
    train : bool
        With ``model=None``: train :func:`train_demo_classifier` (seeded with ``seed``, needs
        torch) and run its ONNX export instead of the shipped model.
    robot_config : path of the robot TOML (default ``hardware/parallel_scara.toml``)
    locate : callable, optional
        Pixels (N, 2) -> table (x, y) (N, 2) metres: where the robot goes for each detected part,
        e.g. the ``pixel_to_table`` of a :class:`labkit.vision.ScaleCalibration` or
        :class:`labkit.vision.CameraCalibration` (lab 05). Default: the synthetic camera's true model.
    """
    from labkit.hardware import load_robot
    from labkit.learn.deploy import OnnxClassifier
    from labkit.learn.folder import capture_crops
    from labkit.vision import SimScara, detect_parts, scara_camera, worktable

    t_start = time.perf_counter()
    out = SortingSummary()
    scene = worktable(n_parts, defect_rate, seed=seed)
    cam = scara_camera()
    mask = scene.work_mask(cam)
    image, truth = scene.render(cam, noise=1.0, seed=seed)
    out.parts_on_table = len(scene.parts)
    blobs = detect_parts(image, mask=mask)
    crops, blobs = capture_crops(image, blobs=blobs)
    out.found = len(blobs)
    out.seconds["vision"] = time.perf_counter() - t_start

    t0 = time.perf_counter()
    tmp = None
    if model is None and not train:
        if not SHIPPED_MODEL.is_file():
            raise LabkitError(f"the shipped classifier {SHIPPED_MODEL} is missing; run tools/train_shipped_model.py "
                              "or pass train=True (needs torch)")
        clf = OnnxClassifier(SHIPPED_MODEL)
    elif model is None:
        cnn = train_demo_classifier(seed, progress=progress)
        tmp = tempfile.TemporaryDirectory()
        clf = OnnxClassifier(cnn.to_onnx(Path(tmp.name) / "demo_cnn.onnx"))
    elif isinstance(model, (str, Path)):
        clf = OnnxClassifier(model)
    else:
        clf = model
    out.seconds["training" if (model is None and train) else "model"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if len(crops):
        proba = clf.predict_proba(crops)[:, 1] if hasattr(clf, "predict_proba") else clf.predict(crops).astype(float)
    else:
        proba = np.zeros(0)
    labels = (proba > 0.5).astype(int)
    out.classified = len(labels)

    # ground truth per blob: the nearest true part
    tp = np.array([p["pixel"] for p in truth.parts]).reshape(-1, 2)
    uv = np.array([b.centroid for b in blobs], float).reshape(-1, 2)
    nearest = np.linalg.norm(uv[:, None] - tp[None], axis=-1).argmin(axis=1) if len(uv) else np.zeros(0, int)
    true_label = np.array([int(scene.parts[k].defect is not None) for k in nearest], int)
    out.correct = int(np.sum(true_label == labels))

    boxes = {GOOD: next(b for b in scene.boxes if b.name == "box1"),        # green tray, right
             DEFECTIVE: next(b for b in scene.boxes if b.name == "box0")}   # blue tray, left
    if not len(uv):
        xy = np.zeros((0, 2))
    elif locate is None:
        xy = cam.pixel_to_plane(uv, 0.0)[:, :2]
    else:
        xy = np.asarray(locate(uv), float)
        if xy.shape != uv.shape or not np.isfinite(xy).all():
            raise LabkitError(f"locate(pixels) must return finite table positions of shape {uv.shape} (metres); "
                              f"got shape {xy.shape}")
    robot = load_robot(str(robot_config or _config_path()), backend="mock")
    both = _Both(robot, SimScara(scene=scene, pick_radius=0.004))
    counts = {GOOD: 0, DEFECTIVE: 0}
    try:
        for i, (b, p) in enumerate(zip(blobs, xy)):
            k = int(labels[i])
            j = counts[k]
            drop = np.asarray(boxes[k].position) + 0.004 * np.array([0.0, (-1) ** j * ((j + 1) // 2)])
            row = {"index": i, "pixel": uv[i], "robot": p, "label": ("good", "defective")[k],
                   "p_defect": float(proba[i]), "truth": ("good", "defective")[true_label[i]],
                   "box": ("green", "blue")[k], "status": "placed"}
            try:
                both.move_to(*p)
                held = both.pick()
                both.move_to(*drop)
                both.place()
                counts[k] += 1
                out.placed += 1
                if held is None:
                    row["status"] = "missed"
                    out.errors.append(f"part {i}: the magnet found no part at {np.round(p * 1e3, 1).tolist()} mm")
            except LabkitError as exc:
                row["status"] = "error"
                out.errors.append(f"part {i}: {exc}")
                robot.release()
            out.rows.append(row)
        both.home()
    finally:
        robot.close()
    out.seconds["sorting"] = time.perf_counter() - t0
    after, _ = scene.render(cam, noise=1.0, seed=seed + 1)
    out.table_empty_after = len(detect_parts(after, mask=mask)) == 0
    for k, part in enumerate(scene.parts):
        want = boxes[int(part.defect is not None)]
        out.in_right_box += int(want.contains(part.position))
    if html is not None:
        out.html = str(_replay(html, image, cam, robot.model, both))
    if tmp is not None:
        tmp.cleanup()
    out.seconds["total"] = time.perf_counter() - t_start
    return out


def _replay(path, image, cam, model, both, steps=12):
    """HTML replay: the camera frame on the table, the SCARA animated through the recorded moves."""
    try:
        from labkit.viz import Viewer
    except ImportError:  # pragma: no cover
        return None
    corners = cam.pixel_to_plane(np.array([[0.0, 0.0], [cam.size[0] - 1.0, cam.size[1] - 1.0]]), 0.0)[:, :2]
    (x0, y1), (x1, y0) = corners
    q = np.array(both.q_path)
    s = np.linspace(0, 1, steps, endpoint=False)
    traj = np.vstack([a + (b - a) * s[:, None] for a, b in zip(q[:-1], q[1:])] + [q[-1:]])
    v = Viewer(live=False, title="labkit: sorting good and defective parts")
    v.table(size=(x1 - x0, y1 - y0), image=image[:, :, ::-1], center=((x0 + x1) / 2, (y0 + y1) / 2))
    v.animate(model, traj, dt=0.04)
    return v.save_html(str(path))
