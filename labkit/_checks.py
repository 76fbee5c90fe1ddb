"""Input checks shared by every labkit package: shapes, dtypes, finiteness and ranges.

Each check takes the value and the argument's name (``name``, for the message), returns the
value in the form the caller computes with, and raises :class:`labkit.errors.InputError` whose
message names the argument, says what is allowed and shows what came: numbers and arrays
(:func:`positive`, :func:`finite`, :func:`step_size`, :func:`gains`, :func:`as_matrix`), points
and poses (:func:`as_points`, :func:`as_point_batch`, :func:`as_pose`, :func:`as_transforms`),
images and labels (:func:`as_bgr`, :func:`as_gray`, :func:`as_mask`, :func:`as_images`,
:func:`as_labels`).

Only numpy is imported here (OpenCV only inside :func:`as_gray`), so ``import labkit`` stays light.
"""

import numpy as np

from labkit.errors import InputError

__all__ = ["positive", "finite", "step_size", "gains", "as_matrix", "as_points", "as_point_batch", "as_pose",
           "as_transforms", "as_bgr", "as_gray", "as_mask", "as_images", "as_labels"]


def _got(value, limit=80):
    """A short repr of what came, for an error message."""
    r = repr(value)
    return r if len(r) <= limit else r[: limit - 3] + "..."


def _as_float(value, name, allowed):
    """``value`` as a float array, or :class:`InputError` saying that ``name`` must be ``allowed``."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numeric, {allowed}; got {_got(value)}") from exc


def positive(value, name, unit="", allow_zero=False):
    """``value`` as a float that is finite and > 0 (or >= 0 with ``allow_zero``).

    Parameters
    ----------
    value : float
        The number to check.
    unit : str, optional
        Its unit (``"s"``, ``"N/m"``...), shown in the message.
    allow_zero : bool, optional
        Accept 0 as well.

    Returns
    -------
    float
        ``value`` as a Python float.

    Raises
    ------
    InputError
        If ``value`` is not a number, is NaN or inf, or is negative (or zero without ``allow_zero``).
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number{unit and ' in ' + unit}; got {_got(value)}") from None
    ok = np.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        what = "a finite number >= 0" if allow_zero else "a finite number > 0"
        raise InputError(f"{name} must be {what}{unit and ' (' + unit + ')'}; got {_got(value)}")
    return v


def finite(value, name, shape=None):
    """``value`` as a float array with every entry finite (and the given shape, if any).

    Parameters
    ----------
    value : array_like
        The numbers to check.
    shape : tuple of int, optional
        The shape ``value`` must have.

    Returns
    -------
    ndarray
        ``value`` as a float array.

    Raises
    ------
    InputError
        If ``value`` is not numeric, has another shape than ``shape`` or holds NaN or inf.
    """
    allowed = "any shape" if shape is None else f"shape {tuple(shape)}"
    a = _as_float(value, name, allowed)
    if shape is not None and a.shape != tuple(shape):
        raise InputError(f"{name} must have shape {tuple(shape)}; got shape {a.shape}")
    if not np.isfinite(a).all():
        raise InputError(f"{name} holds NaN or inf; every entry must be finite; got {_got(value)}")
    return a


def step_size(dt, duration=None):
    """The fixed integration step ``dt`` (s): finite, > 0 and not longer than ``duration``.

    Parameters
    ----------
    dt : float
        The step, seconds.
    duration : float, optional
        The simulated time, seconds (checked to be finite and > 0 as well).

    Returns
    -------
    float
        ``dt`` as a Python float.

    Raises
    ------
    InputError
        If ``dt`` or ``duration`` is not a finite number > 0, or ``dt > duration``.
    """
    dt = positive(dt, "dt", "s")
    if duration is not None:
        duration = positive(duration, "duration", "s")
        if dt > duration:
            raise InputError(f"dt must not be longer than the duration {duration} s; got dt = {dt} s")
    return dt


def gains(value, n, name, unit):
    """A stiffness or damping gain given as a scalar, ``n`` diagonal entries or an (n, n) matrix, as (n, n).

    Parameters
    ----------
    value : float or array_like, shape (n,) or (n, n)
        The gain.
    n : int
        The number of coordinates it acts on.
    unit : str
        Its unit (``"N/m"``, ``"N·s/m"``...), shown in the message.

    Returns
    -------
    ndarray, shape (n, n)
        The gain matrix: symmetric with no negative eigenvalue.

    Raises
    ------
    InputError
        If ``value`` holds NaN or inf, has another shape, or is not symmetric positive semi-definite.
    """
    a = finite(value, name)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape == (n,):
        a = np.diag(a)
    if a.shape != (n, n):
        raise InputError(f"{name} must be a scalar, {n} diagonal values or an ({n}, {n}) matrix ({unit}); "
                         f"got shape {a.shape}")
    if not np.allclose(a, a.T) or np.linalg.eigvalsh((a + a.T) / 2).min() < -1e-12:
        raise InputError(f"{name} must be symmetric with no negative eigenvalue ({unit}); got {_got(value)}")
    return a


def as_matrix(value, name):
    """``value`` as a non-empty finite float array of shape (n_samples, n_features).

    Parameters
    ----------
    value : array_like, shape (n_samples, n_features)
        The samples, one a row.

    Returns
    -------
    ndarray, shape (n_samples, n_features)
        ``value`` as a float array.

    Raises
    ------
    InputError
        If ``value`` is not numeric, not 2-D, empty, or holds NaN or inf.
    """
    a = _as_float(value, name, "a 2-D array (n_samples, n_features)")
    if a.ndim != 2 or len(a) == 0:
        raise InputError(f"{name} must be a non-empty 2-D array (n_samples, n_features); got shape {a.shape}")
    if not np.isfinite(a).all():
        raise InputError(f"{name} holds NaN or inf; every entry must be finite")
    return a


def as_points(x, name, dim, allow_empty=True):
    """``x`` as a finite float array of points, shape (dim,) or (..., dim): one point or any batch of them.

    Parameters
    ----------
    x : array_like, shape (dim,) or (..., dim)
        The point coordinates, last axis ``dim`` wide.
    dim : int
        How many coordinates a point has (2 for pixels, 3 for positions...).
    allow_empty : bool
        Accept an empty batch such as (0, dim).

    Returns
    -------
    ndarray, shape like ``x``
        ``x`` as a float array.

    Raises
    ------
    InputError
        If ``x`` is not numeric, its last axis is not ``dim`` wide, it is empty (with
        ``allow_empty=False``), or it holds NaN or inf.

    See Also
    --------
    as_point_batch : one point or a flat batch (N, dim), with a flag saying which came.
    """
    a = _as_float(x, name, f"shape ({dim},) or (..., {dim})")
    if a.ndim == 0 or a.shape[-1] != dim:
        raise InputError(f"{name} must have shape ({dim},) or (..., {dim}); got shape {a.shape}")
    if a.size == 0 and not allow_empty:
        raise InputError(f"{name} is empty (shape {a.shape}); give at least one point")
    if not np.isfinite(a).all():
        raise InputError(f"{name} holds NaN or inf; all values must be finite; got {_got(x)}")
    return a


def as_point_batch(x, name, dim, allow_empty=False):
    """``x`` as a finite float array (N, dim) plus whether one point (dim,) was given.

    Parameters
    ----------
    x : array_like, shape (dim,) or (N, dim)
        One point (a joint configuration, a position...) or a batch of them, one a row.
    dim : int
        How many values a point has.
    allow_empty : bool, optional
        Accept an empty batch (0, dim).

    Returns
    -------
    a : ndarray, shape (N, dim)
        ``x`` as rows (a single point becomes one row).
    single : bool
        True when one point (dim,) was given, so that results can be squeezed back.

    Raises
    ------
    InputError
        If ``x`` is not numeric, has another shape, is an empty batch (without ``allow_empty``) or
        holds NaN or inf (the message names the first bad row).
    """
    a = _as_float(x, name, f"shape ({dim},) or (N, {dim})")
    if a.ndim == 1 and a.shape[0] == dim:
        single = True
        a = a[None, :]
    elif a.ndim == 2 and a.shape[1] == dim:
        single = False
    else:
        raise InputError(f"{name} must have shape ({dim},) or (N, {dim}); got shape {a.shape}")
    if a.shape[0] == 0 and not allow_empty:
        raise InputError(f"{name} is an empty batch (shape {a.shape}); give at least one row")
    bad = ~np.isfinite(a)
    if bad.any():
        row = int(np.nonzero(bad.any(axis=1))[0][0])
        what = "NaN" if np.isnan(a[row]).any() else "inf"
        where = "" if single else f" (row {row} of {a.shape[0]})"
        raise InputError(f"{name} holds {what}{where}: {a[row].tolist()}; all values must be finite")
    return a, single


def as_pose(T, name):
    """``T`` as a finite 4x4 float matrix (a copy), e.g. a base or tool transform.

    Parameters
    ----------
    T : array_like, shape (4, 4)
        A homogeneous transform.

    Returns
    -------
    ndarray, shape (4, 4)
        A float copy of ``T``.

    Raises
    ------
    InputError
        If ``T`` is not numeric, not 4x4, or holds NaN or inf.
    """
    a = _as_float(T, name, "a finite 4x4 homogeneous transform")
    if a.shape != (4, 4) or not np.isfinite(a).all():
        what = f"shape {a.shape}" if a.shape != (4, 4) else "NaN or inf"
        raise InputError(f"{name} must be a finite 4x4 homogeneous transform; got {what}")
    return a.copy()


def as_transforms(T, name="T"):
    """``T`` as an (N, 4, 4) float array plus whether one transform was given; each must be rigid.

    Parameters
    ----------
    T : array_like, shape (4, 4) or (N, 4, 4)
        Homogeneous transform(s): orthonormal rotation part with det +1, last row [0, 0, 0, 1].

    Returns
    -------
    a : ndarray, shape (N, 4, 4)
        The transforms.
    single : bool
        True when one (4, 4) transform was given.

    Raises
    ------
    InputError
        If ``T`` has another shape, is an empty batch, holds NaN or inf, or one is not rigid.
    """
    a = _as_float(T, name, "a 4x4 homogeneous transform or a batch (N, 4, 4)")
    if a.shape == (4, 4):
        single, a = True, a[None]
    elif a.ndim == 3 and a.shape[1:] == (4, 4):
        single = False
    else:
        raise InputError(f"{name} must be a 4x4 homogeneous transform or a batch (N, 4, 4); got shape {a.shape}")
    if a.shape[0] == 0:
        raise InputError(f"{name} is an empty batch (shape {a.shape}); give at least one transform")
    if not np.isfinite(a).all():
        raise InputError(f"{name} holds NaN or inf; all values must be finite")
    R = a[:, :3, :3]
    err = np.abs(R @ np.swapaxes(R, 1, 2) - np.eye(3)).max(axis=(1, 2))
    det = np.linalg.det(R)
    bad = (err > 1e-6) | (det < 0) | (np.abs(a[:, 3, :] - [0, 0, 0, 1]).max(axis=1) > 1e-9)
    if bad.any():
        i = int(np.nonzero(bad)[0][0])
        raise InputError(
            f"{name}[{i}] is not a rigid homogeneous transform (rotation part must be orthonormal "
            f"with det +1, last row [0, 0, 0, 1]); got {a[i].round(6).tolist()}"
        )
    return a, single


def as_bgr(image, name="image", allow_black=False):
    """Check an OpenCV BGR ``uint8`` image of shape (H, W, 3) and return it (no copy).

    Parameters
    ----------
    image : ndarray, shape (H, W, 3), uint8
        The image, BGR channel order (as ``cv2.imread`` returns), at least 8x8 px.
    allow_black : bool, optional
        Accept an all-black frame (otherwise taken for a camera that delivers nothing).

    Returns
    -------
    ndarray
        ``image`` itself.

    Raises
    ------
    InputError
        For a non-array, a wrong dtype, a wrong shape or channel count, an empty or too small
        image, or (unless ``allow_black``) an all-black frame.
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
    if image.ndim != 3 or image.shape[2] != 3:
        extra = " (BGRA? drop alpha with img[..., :3])" if image.ndim == 3 and image.shape[2] == 4 else ""
        raise InputError(f"{name} must have shape (H, W, 3) in BGR channel order; got shape {image.shape}{extra}")
    if image.shape[0] < 8 or image.shape[1] < 8:
        raise InputError(f"{name} is too small ({image.shape[1]}x{image.shape[0]} px); need at least 8x8")
    if not allow_black and not image.any():
        raise InputError(f"{name} is completely black: is the lens cap on, or the camera not delivering frames?")
    return image


def as_gray(image, name="image", allow_black=False):
    """A greyscale ``uint8`` image (H, W): a grey image checked, or a BGR image converted.

    Parameters
    ----------
    image : ndarray, shape (H, W) or (H, W, 3), uint8
        A greyscale image, or a BGR image (checked by :func:`as_bgr`).
    allow_black : bool, optional
        Accept an all-black frame.

    Returns
    -------
    ndarray, shape (H, W), uint8
        The greyscale image (``image`` itself when it was grey already).

    Raises
    ------
    InputError
        As :func:`as_bgr`; and for an all-black grey image unless ``allow_black``.
    """
    if isinstance(image, np.ndarray) and image.ndim == 2 and image.dtype == np.uint8 and image.size:
        if not allow_black and not image.any():
            raise InputError(f"{name} is completely black: is the lens cap on?")
        return image
    image = as_bgr(image, name, allow_black)
    import cv2  # lazy: OpenCV, so that `import labkit` (which loads this module) stays light

    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)


def as_mask(mask, shape, name="mask"):
    """A boolean mask of an image's size (H, W), or all True for ``None``.

    Parameters
    ----------
    mask : array_like, shape (H, W), or None
        Nonzero where pixels count.
    shape : tuple of int
        The image's shape; its first two entries are (H, W).

    Returns
    -------
    ndarray, shape (H, W), bool
        The mask.

    Raises
    ------
    InputError
        If ``mask`` has another shape than the image.
    """
    if mask is None:
        return np.ones(shape[:2], dtype=bool)
    m = np.asarray(mask)
    if m.shape != tuple(shape[:2]):
        raise InputError(f"{name} must have the image's shape {tuple(shape[:2])}; got shape {m.shape}")
    return m.astype(bool)


def as_images(X, name="X", size=None, channels=None):
    """Check a batch of images: uint8 or float array (N, H, W, C), or (N, H, W) for grey, with N >= 1.

    Parameters
    ----------
    X : array_like, shape (N, H, W, C) or (N, H, W)
        The images (uint8 0-255 or float); a 3-D array is taken as grey images (C = 1).
    size : tuple of int, optional
        The (H, W) every image must have.
    channels : int, optional
        The channel count C must be (3 for BGR, 1 for grey).

    Returns
    -------
    ndarray, shape (N, H, W, C)
        ``X`` (no copy; grey images get a channel axis).

    Raises
    ------
    InputError
        For a non-numeric dtype, another number of axes, no images, another channel count or
        size, or NaN or inf in float images.
    """
    if not isinstance(X, np.ndarray):
        try:
            X = np.asarray(X)
        except Exception as exc:  # noqa: BLE001
            raise InputError(f"{name} must be an array of images (N, H, W, 3); got {type(X).__name__}") from exc
    if X.dtype == object or X.dtype.kind not in "uif":
        raise InputError(f"{name} must hold numbers (uint8 0-255 or float); got dtype {X.dtype}")
    if X.ndim == 3 and channels in (None, 1):
        X = X[..., None]
    if X.ndim != 4:
        raise InputError(f"{name} must be a batch of images, shape (N, H, W, C); got shape {X.shape}. "
                         "For one image use image[None]")
    if X.shape[0] == 0:
        raise InputError(f"{name} holds no images (shape {X.shape}); give at least one")
    if channels is not None and X.shape[3] != channels:
        raise InputError(f"{name} must have {channels} channel(s) (BGR: 3, grey: 1); got {X.shape[3]} "
                         f"(shape {X.shape})")
    if size is not None and tuple(X.shape[1:3]) != tuple(size):
        raise InputError(f"{name} must be {size[1]}x{size[0]} px images; got {X.shape[2]}x{X.shape[1]} "
                         f"(shape {X.shape}). Resize or crop first (labkit.learn.capture_crops makes 90x90 crops)")
    if X.dtype.kind == "f" and not np.isfinite(X).all():
        raise InputError(f"{name} holds NaN or inf; pixel values must be finite")
    return X


def as_labels(y, n, name="y"):
    """Integer class labels, shape (n,), each 0 (good) or 1 (defective).

    Parameters
    ----------
    y : array_like, shape (n,)
        One label a sample, integer or bool.
    n : int
        The number of samples.

    Returns
    -------
    ndarray, shape (n,), int64
        The labels.

    Raises
    ------
    InputError
        If ``y`` has another shape, a non-integer dtype, or values other than 0 and 1.
    """
    a = np.asarray(y)
    if a.shape != (n,):
        raise InputError(f"{name} must have shape ({n},), one label per image; got shape {a.shape}")
    if a.dtype.kind not in "uib" or not np.isin(a, (0, 1)).all():
        raise InputError(f"{name} must hold 0 (good) and 1 (defective) as integers; got dtype {a.dtype}, "
                         f"values {np.unique(a)[:5]}")
    return a.astype(np.int64)
