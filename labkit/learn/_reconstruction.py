"""What the torch autoencoder, its ONNX export and the pixel baselines share: the greyscale batch and the errors.

Errors are in the network's standardised units: the reconstruction minus the input standardised
with the training pixels' ``mean`` and ``std``, squared.
"""

import cv2
import numpy as np

from labkit.errors import InputError
from labkit.learn.data import to_gray


def gray_batch(X, size=28):
    """(N, 1, size, size) float32 in [0, 1] from BGR images (N, H, W, 3) uint8 or an already prepared float batch."""
    a = np.asarray(X)
    if a.ndim == 4 and a.shape[1] == 1 and a.dtype.kind == "f":
        if a.shape[2:] != (size, size) or len(a) == 0 or not np.isfinite(a).all():
            raise InputError(f"a prepared batch must be finite, non-empty, (N, 1, {size}, {size}); got {a.shape}")
        return np.ascontiguousarray(a, dtype=np.float32)
    return to_gray(a, size)


def error_map(G, R, mean, std):
    """Squared error (N, size, size) of reconstructions ``R`` (N, 1, size, size) of the prepared batch ``G``."""
    S = (G - mean) / std
    return (R - S)[:, 0] ** 2


def reduce_errors(E, reduce="mean"):
    """One error per image of ``E`` (N, size, size): its mean, or (``"local"``) its worst 3x3 window's mean."""
    if reduce == "mean":
        return E.reshape(len(E), -1).mean(axis=1)
    if reduce == "local":
        return np.array([cv2.blur(e, (3, 3), borderType=cv2.BORDER_REPLICATE).max() for e in E])
    raise InputError(f"reduce must be 'mean' or 'local'; got {reduce!r}")
