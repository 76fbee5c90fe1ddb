"""Colour-marker detection with per-channel thresholds from the marker's histogram ([ParallelScara] Figs 11-13,
A.8-A.9).

The paper reads low/high thresholds for the R, G and B bands off the histogram of
the pink marker on the TCP (Fig 11b), masks each band (maskThresh, Fig A.9), multiplies
the three masks (Fig 12) and takes the blob's centroid (Fig 13). Here the
thresholds are computed from a sample of marker pixels, in RGB or in HSV; hue is
circular (OpenCV: 0-179), so a hue range that crosses red is returned with
``low > high`` and masked as a wrap-around.
"""

import cv2
import numpy as np

from labkit._checks import as_bgr, as_mask
from labkit.errors import InputError
from labkit.vision.detection import find_blobs

__all__ = ["to_space", "channel_histograms", "marker_thresholds", "band_masks", "colour_mask", "detect_marker",
           "SPACES"]

SPACES = ("rgb", "hsv")


def to_space(image, space="rgb"):
    """A BGR uint8 image's channels in ``space`` order: (R, G, B), a view, or OpenCV's (H 0-179, S, V).

    Parameters
    ----------
    image : ndarray, uint8, shape (H, W, 3)
        BGR image, 8 x 8 px at least.
    space : {"rgb", "hsv"}
        Colour space of the result.

    Returns
    -------
    ndarray, uint8, shape (H, W, 3)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import to_space
    >>> pink = np.full((8, 8, 3), (190, 90, 240), np.uint8)         # the TCP marker's colour, BGR
    >>> to_space(pink, "rgb")[0, 0], to_space(pink, "hsv")[0, 0]
    (array([240,  90, 190], dtype=uint8), array([160, 159, 240], dtype=uint8))
    """
    img = as_bgr(image, allow_black=True)
    if space == "rgb":
        return img[..., ::-1]
    if space == "hsv":
        return cv2.cvtColor(img, cv2.COLOR_BGR2HSV)
    raise InputError(f"space must be one of {SPACES}; got {space!r}")


def channel_histograms(image, mask=None, space="rgb"):
    """Pixel counts of each channel ([ParallelScara] Fig 11b), over ``mask`` if given.

    Parameters
    ----------
    image : ndarray, uint8, shape (H, W, 3)
        BGR image.
    mask : bool ndarray, shape (H, W), optional
        Pixels to count; all by default.
    space : {"rgb", "hsv"}
        Channels counted.

    Returns
    -------
    ndarray, int, shape (3, 256)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import channel_histograms
    >>> image = np.full((8, 8, 3), 60, np.uint8)
    >>> image[0, 0] = (190, 90, 240)                              # one pink pixel, BGR
    >>> H = channel_histograms(image)                             # rows R, G, B
    >>> int(H[0, 240]), int(H[0, 60])
    (1, 63)
    """
    ch = to_space(image, space)
    m = as_mask(mask, ch.shape)
    return np.stack([np.bincount(ch[..., k][m], minlength=256)[:256] for k in range(3)])


def _circular_range(h, coverage):
    """Smallest hue interval (0-179) holding ``coverage`` of ``h``; (low, high), low > high when it wraps."""
    hs = np.sort(h.astype(int))
    n = len(hs)
    k = max(int(np.ceil(coverage * n)) - 1, 0)
    ext = np.concatenate([hs, hs + 180])
    widths = ext[k:k + n] - ext[:n]
    i = int(np.argmin(widths))
    return ext[i] % 180, ext[i + k] % 180


def marker_thresholds(sample, mask=None, space="rgb", coverage=0.99, margin=8):
    """Per-channel (low, high) thresholds (3, 2), inclusive, keeping ``coverage`` of the marker's pixels in each
    channel.

    Parameters
    ----------
    sample : BGR uint8 image
        An image of the marker (a crop inside it), or any image with ``mask`` marking its pixels (5 at least).
    mask : bool ndarray, shape (H, W), optional
        The marker's pixels in ``sample``; all by default.
    space : {"rgb", "hsv"}
        Rows are (R, G, B) or (H, S, V); a hue range crossing red has low > high.
    coverage : float
        Central fraction of each channel's histogram kept, 0.5-1.
    margin : int
        Widening of each interval on both sides, grey levels (hue: margin // 2).

    Returns
    -------
    ndarray, int, shape (3, 2)

    Examples
    --------
    >>> import cv2
    >>> import numpy as np
    >>> image = np.full((60, 80, 3), 60, np.uint8)                 # a grey table, BGR
    >>> _ = cv2.circle(image, (50, 20), 6, (190, 90, 240), -1)     # the pink TCP marker at (50, 20) px
    >>> from labkit.vision import marker_thresholds
    >>> marker_thresholds(image[16:24, 46:54])       # a crop inside the marker; rows R, G, B
    array([[232, 248],
           [ 82,  98],
           [182, 198]])
    """
    ch = to_space(sample, space)
    m = as_mask(mask, ch.shape)
    if m.sum() < 5:
        raise InputError("the marker sample has fewer than 5 pixels; crop a patch inside the marker")
    if not 0.5 <= coverage <= 1.0:
        raise InputError(f"coverage must be between 0.5 and 1; got {coverage}")
    out = np.zeros((3, 2), dtype=int)
    tail = (1 - coverage) / 2 * 100
    for k in range(3):
        vals = ch[..., k][m]
        if space == "hsv" and k == 0:
            lo, hi = _circular_range(vals, coverage)
            mg = margin // 2
            out[k] = ((lo - mg) % 180, (hi + mg) % 180)
        else:
            lo, hi = np.percentile(vals, [tail, 100 - tail])
            out[k] = (max(int(np.floor(lo)) - margin, 0), min(int(np.ceil(hi)) + margin, 255))
    return out


def band_masks(image, thresholds, space="rgb"):
    """The three band masks, low <= band <= high (maskThresh, [ParallelScara] Fig A.9); a hue band with low > high
    wraps through 0.

    Parameters
    ----------
    image : ndarray, uint8, shape (H, W, 3)
        BGR image.
    thresholds : array_like, shape (3, 2)
        (low, high) per channel, e.g. from :func:`marker_thresholds`.
    space : {"rgb", "hsv"}
        Space the thresholds are in.

    Returns
    -------
    ndarray, bool, shape (3, H, W)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import band_masks
    >>> image = np.full((8, 8, 3), 60, np.uint8)
    >>> image[0, 0] = (190, 90, 240)                              # one pink pixel, BGR
    >>> band_masks(image, [[232, 248], [82, 98], [60, 198]]).sum(axis=(1, 2))   # B's band takes the grey too
    array([ 1,  1, 64])
    """
    ch = to_space(image, space)
    t = np.asarray(thresholds)
    if t.shape != (3, 2):
        raise InputError(f"thresholds must have shape (3, 2) (low, high per channel); got {t.shape}")
    masks = []
    for k in range(3):
        lo, hi = int(t[k, 0]), int(t[k, 1])
        b = ch[..., k]
        if lo <= hi:
            masks.append((b >= lo) & (b <= hi))
        elif space == "hsv" and k == 0:
            masks.append((b >= lo) | (b <= hi))
        else:
            raise InputError(f"channel {k}: low {lo} > high {hi}; only hue (HSV channel 0) may wrap")
    return np.stack(masks)


def colour_mask(image, thresholds, space="rgb"):
    """The product of :func:`band_masks` (H, W): the purple mask M_p ([ParallelScara] Fig A.8 line 15, Fig 12).

    Examples
    --------
    >>> import cv2
    >>> import numpy as np
    >>> image = np.full((60, 80, 3), 60, np.uint8)                 # a grey table, BGR
    >>> _ = cv2.circle(image, (50, 20), 6, (190, 90, 240), -1)     # the pink TCP marker at (50, 20) px
    >>> from labkit.vision import colour_mask, marker_thresholds
    >>> int(colour_mask(image, marker_thresholds(image[16:24, 46:54])).sum())   # the whole disc of radius 6 px
    113
    """
    return band_masks(image, thresholds, space).all(axis=0)


def detect_marker(image, thresholds, space="rgb", min_area=20):
    """The marker's blob, the largest of :func:`colour_mask`, or None: its centroid is the TCP in the image (Fig 13).

    Parameters
    ----------
    image : ndarray, uint8, shape (H, W, 3)
        BGR image.
    thresholds : array_like, shape (3, 2)
        (low, high) per channel, e.g. from :func:`marker_thresholds`.
    space : {"rgb", "hsv"}
        Space the thresholds are in.
    min_area : int
        Smallest blob taken for the marker, px.

    Returns
    -------
    Blob or None

    Examples
    --------
    >>> import cv2
    >>> import numpy as np
    >>> image = np.full((60, 80, 3), 60, np.uint8)                 # a grey table, BGR
    >>> _ = cv2.circle(image, (50, 20), 6, (190, 90, 240), -1)     # the pink TCP marker at (50, 20) px
    >>> from labkit.vision import detect_marker, marker_thresholds
    >>> th = marker_thresholds(image[16:24, 46:54], space="hsv")
    >>> detect_marker(image, th, "hsv").centroid
    (50.0, 20.0)
    """
    blobs = find_blobs(colour_mask(image, thresholds, space), min_area)
    return blobs[0] if blobs else None
