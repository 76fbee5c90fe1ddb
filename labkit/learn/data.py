"""The defect-part data set of [ParallelScara] §4 ("Data preparation"), generated.

[ParallelScara] photographed 307 good and 307 defective galvanised brake parts (90x90 px colour
crops), rotated each by 90, 180 and 270 degrees (2456 images), split 60/20/20 into
1476/490/490 images with 50 % defective in each, and zero-centred the images on the training
set. Here the parts are rendered (seeded, no downloads) by the vision package's zinc-plating
renderer (:func:`labkit.vision.parts.part_sprite`), with five defect kinds of graded
*severity* -- a dull (matte) patch where the plating lost its gloss, chalk-white blotchy white
rust with a dark rim, dark corrosion spots, scratches down to the steel, a brownish stain --
drawn by labkit itself with minimum sizes and contrasts (:data:`SPOT_RADIUS`,
:data:`SCRATCH_WIDTH`, :data:`RUST_BLOB_RADIUS`) so that each kind is visible in the 90x90
colour crop *and* still changes the 28x28 greyscale autoencoder input; good parts vary in
gloss, exposure and highlight direction, as real ones do, so the task is not trivial.
(``style="worktable"`` draws spots, scratches and stains with the vision renderer instead, as
on the sorting demo's table: its 1-px scratches vanish at 28x28.)

Splits keep the four rotations of one part together (``groups``): a rotated copy of a test
part in the training set would let a network recognise the part instead of the defect. Seed
002's sizes 1476/490/490 with exactly 50 % defective cannot hold then (490 / 2 = 245 images per
class is not a multiple of 4), so the grouped split gives 1480/488/488 (185/61/61 parts per
class); ``split_dataset(..., grouped=False)`` reproduces the paper's image-level split
(738/245/245 per class) and its leak.
"""

import dataclasses
from dataclasses import dataclass

import cv2
import numpy as np

from labkit._checks import as_images
from labkit._estimator import Estimator
from labkit.errors import InputError
from labkit.learn._common import progress
from labkit.learn.camera import apply_camera, draw_camera
from labkit.vision.parts import KINDS, Part, composite_crop, part_sprite

__all__ = ["CLASSES", "DEFECT_KINDS", "HELD_OUT_DEFECTS", "PartsDataset", "render_sample", "make_parts_dataset", "rotate_augment",
           "split_dataset", "ZeroCentre", "STYLES", "to_gray", "autoencoder_split", "PAPER_COUNTS"]

CLASSES = ("good", "defective")
#: defects labkit draws itself (subtle) and the vision renderer's own (strong at severity 1)
DEFECT_KINDS = ("matte", "white_rust", "spot", "scratch", "stain")
#: defects no classifier of labkit is trained on: the shifted suite's held-out kind
#: (:func:`labkit.learn.shifted_suite`); "pitting" is a cluster of small pits, 0.3-0.55 mm across
HELD_OUT_DEFECTS = ("pitting",)
_VISION_DEFECTS = ("spot", "scratch", "stain")
#: how spots, scratches and stains are drawn (:func:`render_sample`)
STYLES = ("calibrated", "worktable")
#: [ParallelScara] §4: parts per class, images after augmentation, split sizes, AE split sizes
PAPER_COUNTS = {"parts_per_class": 307, "images": 2456, "split": (1476, 490, 490), "ae_split": (738, 245, 490)}


@dataclass
class PartsDataset:
    """Images with labels and provenance.

    ``len(ds)`` is the number of images; ``ds.X`` and ``ds.y`` are scikit-learn's names for
    ``images`` and ``labels``.

    Parameters
    ----------
    images : ndarray, uint8, shape (N, H, W, 3)
        BGR crops.
    labels : ndarray, int64, shape (N,)
        0 = good, 1 = defective (:data:`CLASSES`).
    groups : ndarray, int64, shape (N,)
        The physical part an image shows (its rotations share it; splits keep a group together).
    rotations : ndarray, int64, shape (N,)
        Quarter turns applied (0-3).
    defects : ndarray of str, shape (N,)
        The defect kind ('' for good parts).
    severity : ndarray, float, shape (N,)
        Defect severity in [0, 1], 0 for good parts.

    Examples
    --------
    >>> from labkit.learn import make_parts_dataset
    >>> ds = make_parts_dataset(2, 1, seed=0)        # 3 parts x 4 rotations
    >>> ds
    PartsDataset(12 images 90x90, 8 good / 4 defective, 3 parts)
    >>> ds.groups.tolist(), ds.rotations[:4].tolist()
    ([0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2], [0, 1, 2, 3])
    >>> ds.subset(ds.labels == 1).defects.tolist()   # one defective part, four images
    ['matte', 'matte', 'matte', 'matte']
    """

    images: np.ndarray
    labels: np.ndarray
    groups: np.ndarray
    rotations: np.ndarray
    defects: np.ndarray
    severity: np.ndarray

    def __len__(self):
        return len(self.labels)

    def __repr__(self):
        n1 = int(self.labels.sum())
        return (f"PartsDataset({len(self)} images {self.images.shape[1]}x{self.images.shape[2]}, "
                f"{len(self) - n1} good / {n1} defective, {len(np.unique(self.groups))} parts)")

    def subset(self, idx):
        """The images at ``idx`` (indices or a boolean mask of length N) with their labels and provenance, copied.

        Examples
        --------
        >>> from labkit.learn import make_parts_dataset
        >>> ds = make_parts_dataset(2, 1, rotations=None, seed=0)
        >>> ds.subset(ds.labels == 0)
        PartsDataset(2 images 90x90, 2 good / 0 defective, 2 parts)
        """
        idx = np.asarray(idx)
        return PartsDataset(self.images[idx], self.labels[idx], self.groups[idx], self.rotations[idx],
                            self.defects[idx], self.severity[idx])

    @property
    def X(self):
        """The images (N, H, W, 3), scikit-learn's name for the inputs."""
        return self.images

    @property
    def y(self):
        """The labels (N,), scikit-learn's name for the targets."""
        return self.labels


# -- rendering -------------------------------------------------------------------------------
def _patch_mask(rng, alpha, res, radius_m, blotchy=False, sharpness=2.5, central=0.0):
    """A soft patch (0-1) centred on a random texel well inside the part's material.

    ``central`` > 0 keeps the centre in the middle of the material band (:func:`_interior`).
    """
    cand = _interior(alpha, res, 0.4e-3, central)
    r0, c0 = cand[rng.integers(len(cand))]
    n = alpha.shape[0]
    ii, jj = np.mgrid[0:n, 0:n]
    rad = radius_m / res
    ang = rng.uniform(0, np.pi)
    ax, ay = rng.uniform(0.7, 1.3), rng.uniform(0.5, 1.0)
    u = (np.cos(ang) * (jj - c0) + np.sin(ang) * (ii - r0)) / (rad * ax)
    v = (-np.sin(ang) * (jj - c0) + np.cos(ang) * (ii - r0)) / (rad * ay)
    d = np.hypot(u, v)
    if blotchy:
        g = rng.standard_normal((8, 8)).astype(np.float32)
        noise = cv2.resize(g, (n, n), interpolation=cv2.INTER_CUBIC)
        d = d * (1 + 0.35 * noise)
    return np.clip((1.15 - d) * sharpness, 0, 1).astype(np.float32)


def _interior(alpha, res, margin_m, central=0.0):
    """Texels (row, col) at least ``margin_m`` inside the part's material (fallback: any material texel).

    ``central`` > 0 keeps them in the middle of the material band: at least ``central`` times
    the largest distance to an edge (outer rim or hole) away from every edge.
    """
    inside = (alpha > 0.99).astype(np.uint8)
    dist = cv2.distanceTransform(inside, cv2.DIST_L2, 3)
    cand = np.argwhere(dist > max(2.0, margin_m / res, central * float(dist.max())))
    return cand if len(cand) else np.argwhere(inside > 0)


def _blob(shape, r0, c0, rad, rng, aspect=(0.7, 1.0), sharp=3.0):
    """A soft elliptical blob (0-1), radius ``rad`` texels, centred on texel (r0, c0)."""
    ii, jj = np.mgrid[0:shape[0], 0:shape[1]]
    ang = rng.uniform(0, np.pi)
    ax = rng.uniform(*aspect)
    u = (np.cos(ang) * (jj - c0) + np.sin(ang) * (ii - r0)) / rad
    v = (-np.sin(ang) * (jj - c0) + np.cos(ang) * (ii - r0)) / (rad * ax)
    return np.clip((1.0 - np.hypot(u, v)) * sharp + 0.5, 0, 1).astype(np.float32)


#: minimum sizes (m) of the calibrated defects, chosen so each one still covers at least about a
#: pixel of the autoencoder's 28x28 input (0.775 mm per pixel for a 90 px crop at 0.241 mm/px)
SPOT_RADIUS = (0.9e-3, 1.4e-3)
SCRATCH_WIDTH = (0.45e-3, 0.75e-3)
RUST_BLOB_RADIUS = (0.6e-3, 1.1e-3)


def _cluster(rng, alpha, res, margin, spread, count, radius, aspect, sharp=3.0):
    """Soft blobs (0-1) within ``spread`` m of a texel ``margin`` m inside the material.

    ``count`` (lo, hi) blobs (``rng.integers``), each of a radius drawn from ``radius`` (m).
    """
    cand = _interior(alpha, res, margin)
    r0, c0 = cand[rng.integers(len(cand))]
    n = alpha.shape[0]
    w = np.zeros((n, n), np.float32)
    for _ in range(rng.integers(*count)):
        a, rr = rng.uniform(0, 2 * np.pi), rng.uniform(0, spread / res)
        rad = rng.uniform(*radius) / res
        w = np.maximum(w, _blob((n, n), r0 + rr * np.sin(a), c0 + rr * np.cos(a), rad, rng, aspect, sharp))
    return w


def _tint(img, w, bgr, gain, k):
    """``img`` blended towards the colour ``bgr`` (times the light's ``gain``) by ``k * w``, w in [0, 1]."""
    target = np.array(bgr, np.float32) * gain
    return img * (1 - k * w) + target * k * w


def _own_defect(kind, clean, part, alpha, res, light, gain, rng):
    """The fully developed (severity 1) image of a calibrated defect, in the sprite frame.

    Sizes and contrasts are set so that every kind, at severity 1, changes the 28x28 greyscale
    image of [ParallelScara]'s autoencoder by tens of grey levels over at least a few pixels (checked by
    ``tests/test_learn.py``); lower severities blend it in linearly.
    """
    n = clean.shape[0]
    R = part.size / 2 if part.kind == "disc" else part.size / 4
    grey = clean.mean(axis=2, keepdims=True)
    if kind == "matte":
        # the plating lost its gloss: no highlight, no spangle sparkle, darker and greyer
        dull, _, _ = part_sprite(dataclasses.replace(part, gloss=0.0, defect=None), res, light, gain)
        flat = cv2.GaussianBlur(dull, (0, 0), max(1.0, 0.5e-3 / res))
        target = 0.45 * (0.4 * flat + 0.6 * flat.mean(axis=2, keepdims=True))
        # centred in the material band: a dull patch straddling the rim or a hole is
        # indistinguishable from the rim's own shading at 90 px (it was, on the validation split)
        w = _patch_mask(rng, alpha, res, rng.uniform(0.55, 0.9) * R, sharpness=4.0, central=0.6)[..., None]
    elif kind == "white_rust":
        # powdery zinc hydroxide: a cluster of chalk-white blotches with a dark grey corroded rim
        w = _cluster(rng, alpha, res, 0.35 * R, 0.4 * R, (3, 7), RUST_BLOB_RADIUS, (0.6, 1.0))
        rim_px = max(1, int(round(0.45e-3 / res)))
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * rim_px + 1, 2 * rim_px + 1))
        rim = np.clip(cv2.dilate(w, k) - w, 0, 1)
        rim = cv2.GaussianBlur(rim, (0, 0), 0.5 * rim_px)
        speck = cv2.GaussianBlur(rng.uniform(0.8, 1.0, (n, n)).astype(np.float32), (0, 0), 1.0)[..., None]
        white = np.array([236.0, 242.0, 244.0], np.float32) * min(gain, 1.05) * speck
        out = clean * (1 - 0.85 * rim[..., None]) + 0.4 * grey * 0.85 * rim[..., None]
        w = w[..., None]
        return out * (1 - w) + white * w
    elif kind == "spot":
        # dark corrosion pits: 1-3 round spots, at least ~1.5 mm across
        w = np.zeros((n, n), np.float32)
        cand = _interior(alpha, res, SPOT_RADIUS[1] * 0.8)
        for _ in range(rng.integers(1, 4)):
            r0, c0 = cand[rng.integers(len(cand))]
            w = np.maximum(w, _blob((n, n), r0, c0, rng.uniform(*SPOT_RADIUS) / res, rng, (0.75, 1.0), sharp=2.5))
        w = w[..., None]
        return _tint(clean, w, (46.0, 54.0, 70.0), gain, 0.9)
    elif kind == "scratch":
        # a gouge through the zinc down to the steel: a dark line, 0.45-0.75 mm wide, with a bright burr
        w = np.zeros((n, n), np.float32)
        burr = np.zeros((n, n), np.float32)
        cand = _interior(alpha, res, 0.25 * R)
        for _ in range(rng.integers(1, 3)):
            r0, c0 = cand[rng.integers(len(cand))]
            a = rng.uniform(0, np.pi)
            half = rng.uniform(0.25, 0.45) * part.size / res
            p0 = (int(round(c0 - half * np.cos(a))), int(round(r0 - half * np.sin(a))))
            p1 = (int(round(c0 + half * np.cos(a))), int(round(r0 + half * np.sin(a))))
            width = max(2, int(round(rng.uniform(*SCRATCH_WIDTH) / res)))
            line = np.zeros((n, n), np.float32)
            cv2.line(line, p0, p1, 1.0, width, cv2.LINE_AA)
            edge = np.zeros((n, n), np.float32)
            cv2.line(edge, p0, p1, 1.0, width + 2 * max(1, width // 3), cv2.LINE_AA)
            w = np.maximum(w, line)
            burr = np.maximum(burr, edge)
        w = cv2.GaussianBlur(w, (0, 0), 0.6)[..., None]
        burr = np.clip(burr - w[..., 0], 0, 1)[..., None]
        out = clean * (1 - 0.35 * burr) + 250.0 * 0.35 * burr
        return _tint(out, w, (78.0, 80.0, 84.0), gain, 0.85)
    elif kind == "pitting":
        # held out of every training set: a cluster of 6-14 pits, each well under a spot's size
        w = _cluster(rng, alpha, res, 0.3 * R, 0.45 * R, (6, 15), (0.3e-3, 0.55e-3), (0.7, 1.0), sharp=2.5)[..., None]
        return _tint(clean, w, (40.0, 44.0, 52.0), gain, 0.85)
    elif kind == "stain":
        # a brownish, irregular discolouration
        w = _patch_mask(rng, alpha, res, rng.uniform(0.35, 0.6) * R, blotchy=True, sharpness=3.0)[..., None]
        return _tint(clean, w, (58.0, 92.0, 118.0), gain, 0.7)
    else:  # pragma: no cover - guarded by the caller
        raise InputError(f"unknown defect {kind!r}")
    return clean * (1 - w) + target * w


def render_sample(kind="disc", defect=None, severity=1.0, size_px=90, scale=0.241e-3, seed=None,
                  gloss=(0.25, 0.9), supersample=2, style="calibrated", camera=None):
    """One 90x90 BGR crop of a zinc-plated part, good or with a defect of a given severity.

    Parameters
    ----------
    kind : {"disc", "bracket"}
        The part's shape (:data:`labkit.vision.parts.KINDS`).
    defect : None or str
        None for a good part, else one of :data:`DEFECT_KINDS` or :data:`HELD_OUT_DEFECTS`.
    severity : float in [0, 1]
        0 draws the part clean, 1 the fully developed defect; in between the defect is blended in
        (``clean + severity * (defective - clean)``) on the same part, pose and lighting.
    size_px : int
        Crop side in pixels (at least 16).
    scale : float
        Metres per pixel ([ParallelScara]'s camera: 0.241 mm/px).
    seed : int
        Seeds pose, size, lighting, gloss, plating texture and the defect's shape.
    gloss : (lo, hi)
        Range of the highlight strength of the plating (varied gloss).
    supersample : int
        The part is drawn at ``supersample`` times the resolution, then averaged down (anti-aliasing).
    style : {"calibrated", "worktable"}
        "calibrated" (default): labkit's own defects, sized and contrasted so each kind survives
        the autoencoder's 28x28 greyscale input; "worktable": spots, scratches and stains drawn
        by the vision renderer (:mod:`labkit.vision.parts`, thin scratches, small spots), as on
        the sorting demo's worktable (matte and white rust are labkit's in both styles).
    camera : dict, optional
        Another camera's settings (:func:`labkit.learn.apply_camera`'s ``gamma``, ``gain``,
        ``white_balance``, ``blur``, ``noise``, and ``zoom``: the part drawn ``zoom`` times
        larger, i.e. at ``scale / zoom`` metres per pixel); None: the renderer's own camera.

    Returns
    -------
    ndarray, uint8, shape (size_px, size_px, 3)
        BGR, the part near its centre on the dark table.

    Notes
    -----
    Composited by :func:`labkit.vision.parts.composite_crop`, as :func:`~labkit.vision.parts.render_part`
    does, with the defect drawn between the sprite and the compositing.

    Examples
    --------
    Severity blends the defect into the same part: 0 is the clean part, pixel for pixel.

    >>> import numpy as np
    >>> from labkit.learn import render_sample
    >>> clean = render_sample("disc", None, seed=3)
    >>> clean.shape, clean.dtype
    ((90, 90, 3), dtype('uint8'))
    >>> bool(np.array_equal(render_sample("disc", "spot", 0.0, seed=3), clean))
    True
    >>> spot = render_sample("disc", "spot", 1.0, seed=3)
    >>> int(np.abs(spot.astype(int) - clean).max()) > 50       # dark pits, tens of grey levels
    True
    >>> bright = render_sample("disc", None, seed=3, camera={"gamma": 0.7})   # a brighter camera
    >>> bool(bright.mean() > clean.mean() + 20)
    True
    """
    if kind not in KINDS:
        raise InputError(f"kind must be one of {KINDS}; got {kind!r}")
    if defect is not None and defect not in DEFECT_KINDS + HELD_OUT_DEFECTS:
        raise InputError(f"defect must be None or one of {DEFECT_KINDS + HELD_OUT_DEFECTS}; got {defect!r}")
    if style not in STYLES:
        raise InputError(f"style must be one of {STYLES}; got {style!r}")
    if not (np.isfinite(severity) and 0 <= severity <= 1):
        raise InputError(f"severity must be in [0, 1]; got {severity!r}")
    size_px = int(size_px)
    if size_px < 16:
        raise InputError(f"size_px must be at least 16; got {size_px}")
    cam = {} if camera is None else draw_camera(camera, np.random.default_rng(None if seed is None else (int(seed), 26)))
    zoom = float(cam.pop("zoom", 1.0))
    if not (np.isfinite(zoom) and 0.5 <= zoom <= 2.0):
        raise InputError(f"camera['zoom'] must be in [0.5, 2] (the part that many times larger); got {zoom!r}")
    scale = scale / zoom
    rng = np.random.default_rng(seed)
    base = 0.014 if kind == "disc" else 0.017
    psize = base * (1 + rng.uniform(-0.08, 0.08))
    ang = rng.uniform(0, 2 * np.pi)
    light = (0.4 + rng.uniform(-0.4, 0.4), -0.5 + rng.uniform(-0.4, 0.4))
    gain = 1 + rng.uniform(-0.15, 0.15)
    gl = rng.uniform(*gloss)
    offset = rng.uniform(-3, 3, 2) * scale
    part_seed = int(rng.integers(2 ** 31))
    drng = np.random.default_rng(int(rng.integers(2 ** 31)))
    res = scale / supersample
    part = Part(kind, (0.0, 0.0), ang, psize, None, part_seed, gl)
    bgr, alpha, half = part_sprite(part, res, light, gain)
    if defect is not None and severity > 0:
        if style == "worktable" and defect in _VISION_DEFECTS:
            bad, _, _ = part_sprite(dataclasses.replace(part, defect=defect), res, light, gain)
        else:
            bad = _own_defect(defect, bgr, part, alpha, res, light, gain, drng)
        bgr = bgr + np.float32(severity) * (bad - bgr)
    crop = composite_crop(np.clip(bgr, 0, 255), alpha, size_px, supersample, res, offset, gain, rng)
    if cam:
        crop = apply_camera(crop[None], **cam, seed=int(rng.integers(2 ** 31)))[0]
    return crop


def rotate_augment(ds, quarter_turns=(0, 1, 2, 3)):
    """[ParallelScara]'s augmentation: every image also rotated by 90, 180 and 270 degrees (exact, ``np.rot90``).

    Rotated copies keep their part's ``group``; images are ordered part by part.

    Parameters
    ----------
    ds : PartsDataset
        The images to rotate (N of them).
    quarter_turns : sequence of int
        Counter-clockwise quarter turns to include per image (0 keeps the original); taken mod 4.

    Returns
    -------
    PartsDataset
        ``N * len(quarter_turns)`` images; ``rotations`` adds the turns to each image's own.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import make_parts_dataset, rotate_augment
    >>> ds = make_parts_dataset(2, 1, rotations=None, seed=0)
    >>> aug = rotate_augment(ds)
    >>> aug
    PartsDataset(12 images 90x90, 8 good / 4 defective, 3 parts)
    >>> aug.rotations[:4].tolist(), bool(np.array_equal(aug.images[1], np.rot90(ds.images[0])))
    ([0, 1, 2, 3], True)
    """
    k = tuple(int(q) % 4 for q in quarter_turns)
    if not k:
        raise InputError("quarter_turns must name at least one rotation (0 keeps the original)")
    imgs = np.stack([np.rot90(ds.images, q, axes=(1, 2)) for q in k], axis=1)   # (N, K, H, W, 3)
    n, K = len(ds), len(k)
    rep = lambda a: np.repeat(a, K)  # noqa: E731
    rot = (ds.rotations[:, None] + np.array(k)[None, :]) % 4
    return PartsDataset(np.ascontiguousarray(imgs.reshape((n * K,) + ds.images.shape[1:])), rep(ds.labels),
                        rep(ds.groups), rot.reshape(-1).astype(np.int64), rep(ds.defects), rep(ds.severity))


def make_parts_dataset(n_good=307, n_defective=307, rotations=(0, 1, 2, 3), size_px=90, defects=DEFECT_KINDS,
                       severity=(0.6, 1.0), kinds=("disc", "bracket"), gloss=(0.25, 0.9), seed=0, progress_bar=None,
                       style="calibrated", camera=None):
    """[ParallelScara]'s data set, rendered: ``n_good`` + ``n_defective`` parts, each in every rotation.

    Defaults give the paper's 307 + 307 parts x 4 rotations = 2456 images of 90x90 px.

    Parameters
    ----------
    n_good, n_defective : int
        Number of good and defective parts (not images); at least one part in all.
    rotations : sequence of int or None
        Quarter turns of each part (:func:`rotate_augment`); None keeps one unrotated image per part.
    size_px : int
        Crop side in pixels.
    defects : sequence of :data:`DEFECT_KINDS`
        Defect kinds drawn (uniformly) for the defective parts.
    severity : (lo, hi) or float
        Defect severity range (uniform) inside (0, 1]; lower values make the task harder.
    kinds : sequence of str
        Part shapes drawn (uniformly): "disc", "bracket".
    gloss : (lo, hi)
        Range of the plating's highlight strength (:func:`render_sample`).
    seed : int
        Same seed, same images.
    progress_bar : bool or None
        A progress bar over the parts; None shows it on a TTY or in a notebook only.
    style : {"calibrated", "worktable"}
        How spots, scratches and stains are drawn (:func:`render_sample`).
    camera : dict, optional
        What a real camera changes, each entry a fixed value or a (lo, hi) range
        (:func:`labkit.learn.draw_camera`; :data:`labkit.learn.CAMERA_RANGES` is the training's
        randomisation): ``zoom`` is drawn per part (all its rotations at one scale), ``gamma``,
        ``gain``, ``white_balance``, ``blur`` and ``noise`` per image, after the rotations
        (:func:`labkit.learn.apply_camera`). None (default): the renderer's own camera, no shift.

    Returns
    -------
    PartsDataset
        Ordered part by part (good parts first); ``groups`` numbers the parts 0..n-1.

    Examples
    --------
    >>> from labkit.learn import make_parts_dataset
    >>> ds = make_parts_dataset(3, 3, defects=("spot", "scratch"), seed=1)
    >>> ds
    PartsDataset(24 images 90x90, 12 good / 12 defective, 6 parts)
    >>> ds.images.shape, sorted(set(ds.defects[ds.labels == 1].tolist()))
    ((24, 90, 90, 3), ['scratch', 'spot'])
    >>> from labkit.learn import CAMERA_RANGES
    >>> shaken = make_parts_dataset(3, 3, defects=("spot", "scratch"), seed=1, camera=CAMERA_RANGES)
    >>> bool((shaken.labels == ds.labels).all()), bool((shaken.images != ds.images).any())   # same parts, other cameras
    (True, True)
    """
    n_good, n_defective = int(n_good), int(n_defective)
    if n_good < 0 or n_defective < 0 or n_good + n_defective == 0:
        raise InputError(f"need at least one part; got n_good={n_good}, n_defective={n_defective}")
    defects = tuple(defects)
    bad = [d for d in defects if d not in DEFECT_KINDS + HELD_OUT_DEFECTS]
    if bad or (n_defective and not defects):
        raise InputError(f"defects must be a non-empty subset of {DEFECT_KINDS + HELD_OUT_DEFECTS}; got {defects!r}")
    lo, hi = (float(severity), float(severity)) if np.isscalar(severity) else map(float, severity)
    if style not in STYLES:
        raise InputError(f"style must be one of {STYLES}; got {style!r}")
    if not (0 < lo <= hi <= 1):
        raise InputError(f"severity must be a value or range inside (0, 1]; got {severity!r}")
    rng = np.random.default_rng(seed)
    n = n_good + n_defective
    labels = np.r_[np.zeros(n_good, np.int64), np.ones(n_defective, np.int64)]
    kind = rng.integers(len(kinds), size=n)
    dkind = rng.integers(max(len(defects), 1), size=n)
    sev = rng.uniform(lo, hi, size=n)
    seeds = rng.integers(2 ** 31, size=n)
    # the camera's draws come after the parts' own, so camera=None renders exactly what it always did
    zoom = draw_camera({"zoom": camera["zoom"]}, rng, n)["zoom"] if camera and "zoom" in camera else None
    images = np.empty((n, size_px, size_px, 3), np.uint8)
    names = np.empty(n, dtype=object)
    for i in progress(range(n), desc="rendering parts", enabled=progress_bar):
        d = defects[dkind[i]] if labels[i] else None
        images[i] = render_sample(kinds[kind[i]], d, sev[i] if d else 0.0, size_px, seed=int(seeds[i]), gloss=gloss,
                                  style=style, camera=None if zoom is None else {"zoom": float(zoom[i])})
        names[i] = d or ""
    ds = PartsDataset(images, labels, np.arange(n, dtype=np.int64), np.zeros(n, np.int64), names.astype(str),
                      np.where(labels == 1, sev, 0.0))
    ds = rotate_augment(ds, rotations) if rotations is not None else ds
    photo = {k: v for k, v in (camera or {}).items() if k != "zoom"}
    if photo:
        cam = draw_camera(photo, rng, len(ds))
        ds.images = apply_camera(ds.images, **cam, seed=int(rng.integers(2 ** 31)))
    return ds


def split_dataset(ds, fractions=(0.6, 0.2, 0.2), grouped=True, seed=0):
    """Stratified train/validation/test split ([ParallelScara]: 60/20/20, 50 % defective in each).

    Per class, validation and test get ``floor(f * n)`` units and training the rest; the unit is a
    part (all its rotations; ``grouped=True``, no leakage) or a single image (``grouped=False``,
    the paper's 1476/490/490, which puts rotations of one part on both sides).

    Parameters
    ----------
    ds : PartsDataset
        The data set to split.
    fractions : (float, float, float)
        Train, validation and test fractions, non-negative, summing to 1.
    grouped : bool
        Split whole parts (True) or single images (False, the paper's split, which leaks).
    seed : int
        Seeds the permutation; same seed, same split.

    Returns
    -------
    train, val, test : PartsDataset
        Each sorted in the order of ``ds``.

    Examples
    --------
    10 + 10 parts x 4 rotations: 2 parts per class each for validation and test.

    >>> from labkit.learn import make_parts_dataset, split_dataset
    >>> train, val, test = split_dataset(make_parts_dataset(10, 10, seed=0), seed=0)
    >>> train, test
    (PartsDataset(48 images 90x90, 24 good / 24 defective, 12 parts), PartsDataset(16 images 90x90, 8 good / 8 defective, 4 parts))
    >>> bool(set(train.groups) & set(test.groups))         # no part on both sides
    False
    """
    f = np.asarray(fractions, float)
    if f.shape != (3,) or (f < 0).any() or not np.isclose(f.sum(), 1.0):
        raise InputError(f"fractions must be three non-negative numbers summing to 1; got {fractions!r}")
    rng = np.random.default_rng(seed)
    out = [[], [], []]
    for c in (0, 1):
        units = np.unique(ds.groups[ds.labels == c]) if grouped else np.flatnonzero(ds.labels == c)
        if len(units) == 0:
            continue
        units = rng.permutation(units)
        nv, nt = int(np.floor(f[1] * len(units) + 1e-9)), int(np.floor(f[2] * len(units) + 1e-9))
        parts = (units[nv + nt:], units[:nv], units[nv:nv + nt])
        for k, u in enumerate(parts):
            idx = np.flatnonzero(np.isin(ds.groups, u) & (ds.labels == c)) if grouped else u
            out[k].append(idx)
    return tuple(ds.subset(np.sort(np.concatenate(o)) if o else np.array([], int)) for o in out)


class ZeroCentre(Estimator):
    """[ParallelScara]'s pre-processing (Fig 15): subtract the training set's mean image (per pixel and channel).

    ``transform`` returns float32 (N, 3, H, W) in channel-first order, ``(x - mean) * scale``
    (``scale=1``: the paper's plain zero-centring; :class:`~labkit.learn.DefectCNN` bakes the
    same mean image into its first layer, with a scale of 1/40).

    Parameters
    ----------
    scale : float
        Factor applied after subtracting the mean.

    Attributes
    ----------
    mean_ : ndarray, float32, shape (H, W, 3)
        The training images' mean (BGR, 0-255), None before ``fit``.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import ZeroCentre, make_parts_dataset
    >>> X = make_parts_dataset(2, 2, rotations=None, seed=0).images
    >>> Z = ZeroCentre().fit_transform(X)
    >>> Z.shape, Z.dtype                               # channel-first for torch
    ((4, 3, 90, 90), dtype('float32'))
    >>> bool(np.abs(Z.mean(axis=0)).max() < 1e-3)     # the training set is centred
    True
    """

    _fit_call = "fit(training_images)"

    def __init__(self, scale=1.0):
        self.scale = float(scale)

    def fit(self, X, y=None):
        """Store the mean image of the training images ``X`` (N, H, W, 3), BGR uint8 or float; ``y`` is ignored."""
        X = as_images(X, "X", channels=3)
        self.mean_ = X.mean(axis=0, dtype=np.float64).astype(np.float32)   # no float64 copy of X
        return self

    def transform(self, X):
        """``(X - mean_) * scale`` of images (N, H, W, 3) of the training images' size."""
        self._check_fitted()
        X = as_images(X, "X", size=self.mean_.shape[:2], channels=3)
        Z = (X.astype(np.float32) - self.mean_) * np.float32(self.scale)
        return np.ascontiguousarray(Z.transpose(0, 3, 1, 2))

    def fit_transform(self, X, y=None):
        """``fit(X)`` then ``transform(X)``: the training images, centred on their own mean."""
        return self.fit(X).transform(X)


def to_gray(X, size=28):
    """[ParallelScara]'s autoencoder input: resized to ``size`` x ``size``, greyscale, normalised to [0, 1].

    Parameters
    ----------
    X : array_like, uint8, shape (N, H, W, 3)
        BGR images (0-255).
    size : int
        Side of the output images in pixels (the paper: 28); area interpolation.

    Returns
    -------
    ndarray, float32, shape (N, 1, size, size)

    Examples
    --------
    >>> from labkit.learn import render_sample, to_gray
    >>> G = to_gray(render_sample(seed=0)[None])
    >>> G.shape, G.dtype, bool(0 <= G.min() and G.max() <= 1)
    ((1, 1, 28, 28), dtype('float32'), True)
    """
    X = as_images(X, "X", channels=3)
    out = np.empty((len(X), 1, size, size), np.float32)
    for i, img in enumerate(X):
        g = cv2.cvtColor(np.ascontiguousarray(img), cv2.COLOR_BGR2GRAY)
        out[i, 0] = cv2.resize(g, (size, size), interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0
    return out


def autoencoder_split(train, val, test):
    """[ParallelScara]'s unsupervised protocol: train and validate on good parts only, test on everything.

    From the CNN split: 738 / 245 good images (here 740 / 244, grouped) and the 490 (488) test
    images, half defective.

    Parameters
    ----------
    train, val, test : PartsDataset
        The CNN's split (:func:`split_dataset`).

    Returns
    -------
    good_train, good_val, test : PartsDataset
        The good images of ``train`` and ``val``; ``test`` unchanged.

    Examples
    --------
    >>> from labkit.learn import autoencoder_split, make_parts_dataset, split_dataset
    >>> good_train, good_val, test = autoencoder_split(*split_dataset(make_parts_dataset(10, 10, seed=0)))
    >>> good_train, test
    (PartsDataset(24 images 90x90, 24 good / 0 defective, 6 parts), PartsDataset(16 images 90x90, 8 good / 8 defective, 4 parts))
    """
    return train.subset(train.labels == 0), val.subset(val.labels == 0), test
