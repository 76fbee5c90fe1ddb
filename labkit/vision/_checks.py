"""Input checks shared by the vision functions: images, points, sizes (raise :class:`InputError`)."""

import numpy as np

from labkit.errors import InputError

__all__ = ["as_bgr", "as_gray", "as_points", "as_mask"]


def as_bgr(image, name="image", allow_black=False):
    """Validate an OpenCV BGR ``uint8`` image of shape (H, W, 3) and return it (no copy).

    Raises :class:`InputError` for a non-array, wrong dtype, wrong shape or
    channel count, an empty image, or (unless ``allow_black``) an all-black frame.
    """
    if not isinstance(image, np.ndarray):
        raise InputError(f"{name} must be a numpy array (an OpenCV BGR image); got {type(image).__name__}")
    if image.size == 0:
        raise InputError(f"{name} is empty (shape {image.shape}); expected a BGR uint8 array of shape (H, W, 3)")
    if image.dtype != np.uint8:
        raise InputError(f"{name} must have dtype uint8 (0-255, as cv2.imread returns); got {image.dtype}. "
                         "Convert with (np.clip(img, 0, 1) * 255).astype(np.uint8) for float images in [0, 1]")
    if image.ndim == 2:
        raise InputError(f"{name} is a single-channel image of shape {image.shape}; expected BGR (H, W, 3). "
                         "Use cv2.cvtColor(img, cv2.COLOR_GRAY2BGR) first")
    if image.ndim != 3 or image.shape[2] not in (3,):
        extra = " (BGRA? drop alpha with img[..., :3])" if image.ndim == 3 and image.shape[2] == 4 else ""
        raise InputError(f"{name} must have shape (H, W, 3) in BGR channel order; got shape {image.shape}{extra}")
    if image.shape[0] < 8 or image.shape[1] < 8:
        raise InputError(f"{name} is too small ({image.shape[1]}x{image.shape[0]} px); need at least 8x8")
    if not allow_black and not image.any():
        raise InputError(f"{name} is completely black: is the lens cap on, or the camera not delivering frames?")
    return image


def as_gray(image, name="image", allow_black=False):
    """Greyscale ``uint8`` (H, W) from a BGR image (or a validated grey image)."""
    import cv2

    if isinstance(image, np.ndarray) and image.ndim == 2 and image.dtype == np.uint8 and image.size:
        if not allow_black and not image.any():
            raise InputError(f"{name} is completely black: is the lens cap on?")
        return image
    return cv2.cvtColor(as_bgr(image, name, allow_black), cv2.COLOR_BGR2GRAY)


def as_points(p, name="points", dim=2):
    """Finite float array of shape (..., dim)."""
    try:
        a = np.asarray(p, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numeric with shape (..., {dim}); got {p!r}") from exc
    if a.ndim == 0 or a.shape[-1] != dim:
        raise InputError(f"{name} must have shape ({dim},) or (..., {dim}); got shape {a.shape}")
    if not np.isfinite(a).all():
        raise InputError(f"{name} holds NaN or inf; all values must be finite")
    return a


def as_mask(mask, shape, name="mask"):
    """Boolean mask of image ``shape`` (H, W), or all-True for ``None``."""
    if mask is None:
        return np.ones(shape[:2], dtype=bool)
    m = np.asarray(mask)
    if m.shape != tuple(shape[:2]):
        raise InputError(f"{name} must have the image's shape {tuple(shape[:2])}; got {m.shape}")
    return m.astype(bool)
