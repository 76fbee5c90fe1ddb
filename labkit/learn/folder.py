"""Real images: a folder of crops per class, and crops cut from camera frames by the vision pipeline.

[ParallelScara] §4: "Images for the dataset were captured directly by the vision system of the
manipulator. To automate data acquisition one may use an object detection algorithm (Figure
A.5) and trimming." :func:`capture_crops` is that step (``labkit.vision.detect_parts`` then a
90x90 crop around each centroid); :func:`save_crops` writes them as PNGs into a class folder,
and :func:`load_image_folder` reads such a folder tree back into a
:class:`~labkit.learn.data.PartsDataset`::

    parts/
      good/       0001.png 0002.png ...
      defective/  0001.png ...
"""

from pathlib import Path

import cv2
import numpy as np

from labkit._checks import as_bgr, as_images
from labkit.errors import InputError
from labkit.learn.data import CLASSES, PartsDataset
from labkit.vision import detect_parts
from labkit.vision.camera import PAPER_SCALE

__all__ = ["load_image_folder", "capture_crops", "save_crops", "IMAGE_SUFFIXES"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


def load_image_folder(root, classes=CLASSES, size=(90, 90), resize=False):
    """Read ``root/<class>/*.png`` (one folder per class, label = position in ``classes``).

    Parameters
    ----------
    root : str or path
        The folder holding one sub-folder per class.
    classes : (str, str)
        Folder names; ``classes[0]`` gets label 0 (good), ``classes[1]`` label 1 (defective).
    size : (int, int)
        (H, W) in pixels every image must have ([ParallelScara]: 90x90), unless ``resize``.
    resize : bool
        Resize images of another size instead of refusing them.

    Returns
    -------
    PartsDataset
        BGR uint8 images (N, H, W, 3), files in name order per class; ``groups``: one per file,
        rotations 0 (augment with :func:`~labkit.learn.rotate_augment`); ``defects`` is
        ``"real"`` for defective images.

    Raises
    ------
    InputError
        Naming the folder or file: a folder missing or empty, or an image unreadable, of another
        size or not 8-bit BGR.

    Examples
    --------
    A round trip through PNG files (:func:`save_crops`) gives back the same pixels:

    >>> import numpy as np
    >>> from labkit.learn import load_image_folder, make_parts_dataset, save_crops
    >>> ds = make_parts_dataset(2, 1, rotations=None, seed=0)
    >>> _ = save_crops(ds.images[ds.labels == 0], "parts/good")
    >>> _ = save_crops(ds.images[ds.labels == 1], "parts/defective")
    >>> back = load_image_folder("parts")
    >>> back
    PartsDataset(3 images 90x90, 2 good / 1 defective, 3 parts)
    >>> bool(np.array_equal(back.images, ds.images)), back.labels.tolist()
    (True, [0, 0, 1])
    """
    root = Path(root)
    if not root.is_dir():
        raise InputError(f"image folder {root} does not exist (expected one sub-folder per class: {list(classes)})")
    classes = list(classes)
    if len(classes) != 2:
        raise InputError(f"classes must name two folders (good, defective); got {classes}")
    found = sorted(p.name for p in root.iterdir() if p.is_dir())
    images, labels, names = [], [], []
    for label, cname in enumerate(classes):
        d = root / cname
        if not d.is_dir():
            raise InputError(f"class folder {d} is missing; {root} holds {found or 'no folders'} "
                             f"and needs one folder per class: {classes}")
        files = sorted(p for p in d.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES)
        if not files:
            raise InputError(f"class folder {d} holds no images ({', '.join(IMAGE_SUFFIXES)})")
        for f in files:
            img = cv2.imread(str(f), cv2.IMREAD_UNCHANGED)
            if img is None:
                raise InputError(f"{f} could not be read as an image")
            if img.ndim == 2 or img.shape[2] != 3:
                ch = 1 if img.ndim == 2 else img.shape[2]
                raise InputError(f"{f} has {ch} channel(s); expected a 3-channel colour (BGR) image")
            if img.dtype != np.uint8:
                raise InputError(f"{f} has {img.dtype} pixels; expected 8-bit")
            if img.shape[:2] != tuple(size):
                if not resize:
                    raise InputError(f"{f} is {img.shape[1]}x{img.shape[0]} px; expected {size[1]}x{size[0]} "
                                     "(crop with labkit.learn.capture_crops, or pass resize=True)")
                img = cv2.resize(img, (size[1], size[0]), interpolation=cv2.INTER_AREA)
            images.append(img)
            labels.append(label)
            names.append(f.name)
    n = len(images)
    return PartsDataset(np.stack(images), np.array(labels, np.int64), np.arange(n, dtype=np.int64),
                        np.zeros(n, np.int64), np.array(["" if l == 0 else "real" for l in labels]),
                        np.zeros(n))


def capture_crops(image, size=90, mask=None, blobs=None, detect=None, scale=None, crop_scale=PAPER_SCALE):
    """Crops ``size`` x ``size`` centred on each part the vision pipeline finds in a camera frame.

    Parameters
    ----------
    image : ndarray, uint8, shape (H, W, 3)
        BGR camera frame.
    size : int
        Side of each square crop in pixels (at least 8; [ParallelScara]: 90).
    mask : ndarray, shape (H, W), optional
        Table mask for :func:`labkit.vision.detect_parts` (only its non-zero pixels are searched).
    blobs : list of Blob, optional
        Parts already detected (anything with a ``centroid`` (x, y) in pixels); skips detection.
    detect : callable, optional
        ``detect(image[, mask=mask])`` returning blobs, instead of :func:`labkit.vision.detect_parts`.
    scale : float or array_like of float, shape (n,), optional
        The frame's metres per pixel at each blob (one value for all, or one per blob), e.g.
        :func:`labkit.vision.metres_per_pixel` of the camera's calibration there. With it, each crop
        covers ``size`` x ``crop_scale`` metres of the table, resampled to ``size`` px: a camera
        mounted higher or lower, or the lens's distortion, then gives the classifier parts of the
        size it was trained on (``crop_scale / scale`` in [1/8, 8]). Without it, ``size`` frame pixels, as
        [ParallelScara] crops.
    crop_scale : float
        Metres per pixel of the crops with ``scale`` (default 0.241 mm, the paper's camera and
        labkit's training crops).

    Returns
    -------
    crops : ndarray, uint8, shape (n, size, size, 3)
        One crop per blob, centred on its centroid; edge pixels replicated where a crop leaves the frame.
    blobs : list

    Examples
    --------
    >>> from labkit.vision import scara_camera, worktable
    >>> from labkit.learn import capture_crops
    >>> scene, cam = worktable(3, 0.4, seed=3), scara_camera()
    >>> frame, _ = scene.render(cam, seed=0)                  # (480, 640, 3) BGR
    >>> crops, blobs = capture_crops(frame, mask=scene.work_mask(cam))
    >>> crops.shape, len(blobs)
    ((3, 90, 90, 3), 3)

    A camera mounted higher sees the parts smaller; resampled to the training's 0.241 mm/px, a
    crop of it matches the paper camera's crop of the same part:

    >>> import numpy as np
    >>> from labkit.vision import metres_per_pixel
    >>> high = scara_camera(height=0.2323)                   # 1/0.83 of the paper's 192.8 mm
    >>> frame_h, _ = scene.render(high, seed=0)
    >>> raw, bh = capture_crops(frame_h, mask=scene.work_mask(high))
    >>> fixed, _ = capture_crops(frame_h, blobs=bh, scale=metres_per_pixel(high.pixel_to_table,
    ...                                                                     [b.centroid for b in bh]))
    >>> grey = lambda c: c.mean(axis=-1)
    >>> bool(np.abs(grey(fixed) - grey(crops)).mean() < 0.5 * np.abs(grey(raw) - grey(crops)).mean())
    True
    """
    image = as_bgr(image, "image")
    size = int(size)
    if size < 8:
        raise InputError(f"size must be at least 8 px; got {size}")
    if blobs is None:
        if detect is None:
            detect = detect_parts
        blobs = detect(image) if mask is None else detect(image, mask=mask)
    sides = np.full(len(blobs), size)
    if scale is not None:
        m = np.broadcast_to(np.asarray(scale, float), (len(blobs),)) if np.ndim(scale) == 0 else np.asarray(scale, float)
        c = float(crop_scale)
        if m.shape != (len(blobs),) or not np.all(np.isfinite(m) & (m > 0)) or not (np.isfinite(c) and c > 0):
            raise InputError(f"scale must be a positive metres-per-pixel value, or one per blob ({len(blobs)}), and "
                             f"crop_scale a positive value; got scale {np.asarray(scale).tolist()!r}, crop_scale "
                             f"{crop_scale!r}")
        ratio = c / m                                            # frame pixels per crop pixel
        if not np.all((ratio >= 0.125) & (ratio <= 8)):
            raise InputError(f"crop_scale / scale must lie in [1/8, 8] (a crop resampled at most 8 times up or down); "
                             f"got {ratio.min():.3g}-{ratio.max():.3g} from scale {m.min():.3g}-{m.max():.3g} m/px and "
                             f"crop_scale {c:.3g} m/px: scale is the frame's metres per pixel")
        sides = np.maximum(8, np.rint(size * ratio)).astype(int)  # frame pixels a crop spans
    big = int(sides.max(initial=size))
    pad = cv2.copyMakeBorder(image, big, big, big, big, cv2.BORDER_REPLICATE)
    crops = np.empty((len(blobs), size, size, 3), np.uint8)
    for i, (b, side) in enumerate(zip(blobs, sides)):
        cx, cy = (int(round(v)) for v in b.centroid)
        x0, y0 = cx - side // 2 + big, cy - side // 2 + big
        patch = pad[y0:y0 + side, x0:x0 + side]
        if side < size:    # enlarging: OpenCV's bit-exact bilinear, so a Pi and a laptop crop alike
            patch = cv2.resize(patch, (size, size), interpolation=cv2.INTER_LINEAR_EXACT)
        elif side > size:  # shrinking: area averaging, no aliasing of the zinc's spangle
            patch = cv2.resize(patch, (size, size), interpolation=cv2.INTER_AREA)
        crops[i] = patch
    return crops, list(blobs)


def save_crops(crops, folder, prefix="part", start=0):
    """Write crops as ``folder/prefix_0000.png``, ``prefix_0001.png``, ...; creates the folder.

    Parameters
    ----------
    crops : ndarray, uint8, shape (n, H, W, 3)
        BGR images, e.g. from :func:`capture_crops`.
    folder : str or path
        Where to write them (a class folder such as ``parts/good``).
    prefix : str
        File name prefix.
    start : int
        Number of the first file (continue a folder without overwriting it).

    Returns
    -------
    list of pathlib.Path

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import save_crops
    >>> crops = np.zeros((2, 90, 90, 3), np.uint8)
    >>> [p.as_posix() for p in save_crops(crops, "parts/good", start=5)]
    ['parts/good/part_0005.png', 'parts/good/part_0006.png']
    """
    crops = as_images(crops, "crops", channels=3)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i, c in enumerate(crops):
        p = folder / f"{prefix}_{start + i:04d}.png"
        if not cv2.imwrite(str(p), np.ascontiguousarray(c)):
            raise InputError(f"could not write {p}")
        paths.append(p)
    return paths
