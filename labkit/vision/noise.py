"""Sensor noise before edge detection: estimate it, then smooth just enough that it makes no edges.

[ParallelScara]'s detector (Fig A.5) thresholds the raw Sobel magnitude at 25 grey levels. For
white noise of standard deviation sigma in the grey image each Sobel response has standard
deviation sqrt(12) sigma (the kernel's squared weights sum to 12) and the two are uncorrelated, so
the magnitude of pure noise is Rayleigh distributed and exceeds the threshold T in a fraction
``exp(-T^2 / (24 sigma^2))`` of the pixels: 0.1 % at sigma = 1.9, 20 % at sigma = 4, 50 % at
sigma = 6 (a camera's sigma = 10 per colour channel is about 6.7 in grey). Past a few per cent the
edge pixels of noise connect into regions larger than the area opening removes. [ParallelScara]
set its threshold on its own USB camera's frames (§3.1.3, Fig 6) and does not discuss noise.

The stage here estimates sigma from the frame (:func:`estimate_noise`) and, when the noise would
make more than ``false_rate`` of the pixels edges, blurs the grey image with the narrowest
Gaussian that brings it back under (:func:`presmoothing`). Smoothing before differentiating is
Canny's derivative-of-Gaussian: the noise falls as 1/rho^2 while a long straight edge of contrast
C keeps about 3.2 C / rho. On a clean frame the width is 0 and the pipeline is the paper's, pixel
for pixel.
"""

from functools import lru_cache

import cv2
import numpy as np

from labkit._checks import as_gray, as_mask, positive
from labkit.errors import InputError

__all__ = ["FALSE_EDGE_RATE", "estimate_noise", "presmoothing"]

FALSE_EDGE_RATE = 1e-3   # at most this fraction of noise pixels above the threshold (before the area opening)

# Immerkaer's mask [[1, -2, 1], [-2, 4, -2], [1, -2, 1]], the difference of two Laplacians, applied as the
# outer product it is. It removes a constant and any linear ramp; white noise of standard deviation sigma
# comes out with standard deviation 6 sigma (its squared weights sum to 36).
_SECOND_DIFFERENCE = np.array([1, -2, 1], np.float32)
_MAD = 0.674489750196   # median of |N(0, 1)|


def estimate_noise(gray, mask=None):
    """Standard deviation sigma, grey levels, of additive white sensor noise in a grey uint8 image (3 x 3 at least).

    The image is filtered with Immerkaer's mask ``[[1, -2, 1], [-2, 4, -2], [1, -2, 1]]`` (J. Immerkaer,
    "Fast noise variance estimation", Computer Vision and Image Understanding 64(2), 1996), which
    cancels the smooth part of the image; sigma is the median absolute residual over 6 * 0.6745 (a
    median, not Immerkaer's mean, so part edges and texture barely move it), from a 256-bin histogram
    (estimates up to about 60 grey levels). A clean synthetic render gives about 0.02.

    Parameters
    ----------
    gray : ndarray, uint8, shape (H, W)
        Grey image.
    mask : bool array_like, shape (H, W), optional
        Where to measure (e.g. the table mask); the whole image by default.

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import estimate_noise
    >>> rng = np.random.default_rng(0)
    >>> ramp = np.tile(np.linspace(40.0, 200.0, 320), (240, 1))              # a lit table, no noise
    >>> noisy = np.clip(ramp + rng.normal(0.0, 5.0, ramp.shape) + 0.5, 0, 255).astype(np.uint8)
    >>> round(estimate_noise(noisy), 1)                                       # 5 grey levels added
    5.0
    """
    g = as_gray(gray, "gray", allow_black=True)
    if min(g.shape) < 3:
        raise InputError(f"gray must be at least 3 x 3 pixels to estimate its noise; got shape {g.shape}")
    m = None if mask is None else as_mask(mask, g.shape).view(np.uint8)
    if m is not None and not m.any():
        raise InputError("mask selects no pixel: the noise is measured where the mask is True")
    r = cv2.convertScaleAbs(cv2.sepFilter2D(g, cv2.CV_16S, _SECOND_DIFFERENCE, _SECOND_DIFFERENCE,
                                            borderType=cv2.BORDER_REFLECT_101))
    h = cv2.calcHist([r], [0], m, [256], [0, 256]).ravel()
    c = np.cumsum(h)
    half = c[-1] / 2
    k = int(np.searchsorted(c, half))
    below = c[k - 1] if k else 0.0
    # median of the grouped data: bin k spans [k - 1/2, k + 1/2), bin 0 only [0, 1/2)
    lo, width = (0.0, 0.5) if k == 0 else (k - 0.5, 1.0)
    med = lo + width * (half - below) / h[k]
    return float(med / (6 * _MAD))


@lru_cache(maxsize=1)
def _noise_gains():
    """Widths rho (px) and the gain of Sobel after OpenCV's Gaussian blur on white noise, for each."""
    rho = np.round(np.arange(0.3, 12.0001, 0.05), 2)
    d, s = np.array([-1.0, 0.0, 1.0]), np.array([1.0, 2.0, 1.0])
    gain = []
    for r in rho:
        g = cv2.getGaussianKernel(round(r * 3 * 2 + 1) | 1, r).ravel()   # OpenCV's size for uint8 images
        gain.append(np.linalg.norm(np.convolve(d, g)) * np.linalg.norm(np.convolve(s, g)))
    return rho, np.array(gain)


def presmoothing(sigma, threshold=25.0, false_rate=FALSE_EDGE_RATE):
    """Gaussian width (px, 0 to 12) to blur with before Sobel, so noise of ``sigma`` grey levels makes almost no edges.

    0 (the paper's pipeline) when noise alone pushes at most ``false_rate`` of the pixels over
    ``threshold`` (the module docstring's ``exp(-T^2 / (24 sigma^2))``); otherwise the smallest width,
    on a 0.05 px grid, of OpenCV's Gaussian blur of a uint8 image for which
    ``s^2 = sigma^2 |K|^2 + 1`` meets it, K the blur followed by Sobel, the 1 for the blurred image's
    rounding to 8 bits.

    Parameters
    ----------
    sigma : float
        Noise in the grey image (:func:`estimate_noise`), >= 0.
    threshold : float
        The gradient-magnitude threshold (the paper's 25).
    false_rate : float
        Fraction of pixels in (0, 1) that noise alone may push over it.

    Returns
    -------
    float

    Examples
    --------
    >>> from labkit.vision import presmoothing
    >>> [presmoothing(s) for s in (0.5, 1.9, 4.0, 6.7)]    # grey-level noise; 6.7 is sigma 10 per BGR channel
    [0.0, 0.0, 0.75, 1.15]
    """
    sigma = positive(sigma, "sigma", "grey levels", allow_zero=True)
    threshold = positive(threshold, "threshold", "grey levels")
    if not 0 < false_rate < 1:
        raise InputError(f"false_rate must lie strictly between 0 and 1 (a fraction of pixels); got {false_rate!r}")
    s_max2 = threshold ** 2 / (2 * np.log(1 / false_rate))
    if 12 * sigma ** 2 <= s_max2:
        return 0.0
    rho, gain = _noise_gains()
    ok = np.flatnonzero(sigma ** 2 * gain ** 2 + 1 <= s_max2)
    return float(rho[ok[0]] if ok.size else rho[-1])
