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

import numpy as np

from labkit.errors import InputError
from labkit.learn.data import CLASSES, PartsDataset

__all__ = ["load_image_folder", "capture_crops", "save_crops", "IMAGE_SUFFIXES"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


def load_image_folder(root, classes=CLASSES, size=(90, 90), resize=False):
    """Read ``root/<class>/*.png`` (one folder per class, label = position in ``classes``).

    Parameters
    ----------
    root : path
    classes : sequence of folder names; ``classes[0]`` gets label 0 (good), ``classes[1]`` label 1.
    size : (H, W) every image must have ([ParallelScara]: 90x90), unless ``resize``.
    resize : bool
        Resize images of another size instead of refusing them.

    Returns
    -------
    PartsDataset (groups: one per file, rotations 0; augment with ``rotate_augment``).

    Raises
    ------
    InputError
        The root or a class folder is missing, a class folder holds no images, a file cannot be
        read, or an image has the wrong size or is not 3-channel colour (the message names the file).
    """
    import cv2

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


def capture_crops(image, size=90, mask=None, blobs=None, detect=None):
    """Crops ``size`` x ``size`` centred on each part the vision pipeline finds in a camera frame.

    Parameters
    ----------
    image : BGR uint8 (H, W, 3) camera frame
    mask : optional table mask for :func:`labkit.vision.detect_parts`
    blobs : optional list of detected blobs (skip detection)

    Returns
    -------
    crops : uint8 (n, size, size, 3) -- edge pixels replicated where a crop leaves the frame
    blobs : the detected blobs, same order
    """
    import cv2

    from labkit.vision._checks import as_bgr

    image = as_bgr(image, "image")
    size = int(size)
    if size < 8:
        raise InputError(f"size must be at least 8 px; got {size}")
    if blobs is None:
        if detect is None:
            from labkit.vision import detect_parts as detect
        blobs = detect(image) if mask is None else detect(image, mask=mask)
    half = size // 2
    pad = cv2.copyMakeBorder(image, size, size, size, size, cv2.BORDER_REPLICATE)
    crops = np.empty((len(blobs), size, size, 3), np.uint8)
    for i, b in enumerate(blobs):
        cx, cy = (int(round(v)) for v in b.centroid)
        x0, y0 = cx - half + size, cy - half + size
        crops[i] = pad[y0:y0 + size, x0:x0 + size]
    return crops, list(blobs)


def save_crops(crops, folder, prefix="part", start=0):
    """Write crops (n, H, W, 3) as ``folder/prefix_0000.png`` ...; creates the folder. Returns the paths."""
    import cv2

    from labkit.learn._common import as_images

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
