"""Colour-marker detection with per-channel thresholds from the marker's histogram ([ParallelScara] Figs 11-13, A.8-A.9).

The paper reads low/high thresholds for the R, G and B bands off the histogram of
the pink marker on the TCP (Fig 11b), masks each band (maskThresh, Fig A.9), multiplies
the three masks (Fig 12) and takes the blob's centroid (Fig 13). Here the
thresholds are computed from a sample of marker pixels, in RGB or in HSV; hue is
circular (OpenCV: 0-179), so a hue range that crosses red is returned with
``low > high`` and masked as a wrap-around.
"""

import numpy as np

from labkit.errors import InputError
from labkit.vision._checks import as_bgr, as_mask
from labkit.vision.detection import find_blobs

__all__ = ["to_space", "channel_histograms", "marker_thresholds", "band_masks", "colour_mask", "detect_marker",
           "SPACES"]

SPACES = ("rgb", "hsv")


def to_space(image, space="rgb"):
    """BGR ``uint8`` (H, W, 3) -> channels in ``space`` order: (R, G, B) or OpenCV (H 0-179, S, V)."""
    import cv2

    img = as_bgr(image, allow_black=True)
    if space == "rgb":
        return img[..., ::-1]
    if space == "hsv":
        return cv2.cvtColor(img, cv2.COLOR_BGR2HSV)
    raise InputError(f"space must be one of {SPACES}; got {space!r}")


def channel_histograms(image, mask=None, space="rgb"):
    """(3, 256) pixel counts of each channel (Fig 11b), over ``mask`` (bool (H, W)) if given."""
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
    """Per-channel (low, high) thresholds, shape (3, 2), that keep ``coverage`` of the marker's pixels.

    Parameters
    ----------
    sample : BGR uint8 image
        An image of the marker (a crop inside it), or any image with ``mask``
        marking the marker's pixels.
    space : {"rgb", "hsv"}
        Rows are (R, G, B) or (H, S, V); hue 0-179 as OpenCV.
    coverage : float
        Fraction of the sample kept in each channel (the histogram's central part).
    margin : int
        Widening of each interval on both sides, grey levels (hue: margin // 2).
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
    """The three band masks (maskThresh, [ParallelScara] Fig A.9): bool (3, H, W), low <= band <= high.

    For hue with ``low > high`` the interval wraps through 0.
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
    """Element-wise product of the band masks (the purple mask M_p, [ParallelScara] Fig A.8 line 15), bool (H, W)."""
    return band_masks(image, thresholds, space).all(axis=0)


def detect_marker(image, thresholds, space="rgb", min_area=20):
    """The marker's blob (largest region of :func:`colour_mask`) or ``None`` when nothing matches.

    Its ``.centroid`` (x, y) px is [ParallelScara]'s TCP position in the image (Fig 13).
    """
    blobs = find_blobs(colour_mask(image, thresholds, space), min_area)
    return blobs[0] if blobs else None
