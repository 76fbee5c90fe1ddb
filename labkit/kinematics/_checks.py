"""Input checks shared by the kinematics code: shapes, finiteness, clear messages."""

import numpy as np

from labkit.errors import InputError


def as_points(x, width, name, allow_empty=False):
    """``x`` as a float array of shape ``(width,)`` or ``(N, width)``.

    Returns ``(array2d, single)``: the input viewed as ``(N, width)`` and whether
    a single point was given (so results can be squeezed back).
    """
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numeric, shape ({width},) or (N, {width}); got {x!r}") from exc
    if a.ndim == 1 and a.shape[0] == width:
        single = True
        a = a[None, :]
    elif a.ndim == 2 and a.shape[1] == width:
        single = False
    else:
        raise InputError(f"{name} must have shape ({width},) or (N, {width}); got shape {a.shape}")
    if a.shape[0] == 0 and not allow_empty:
        raise InputError(f"{name} is an empty batch (shape {a.shape}); give at least one row")
    bad = ~np.isfinite(a)
    if bad.any():
        row = int(np.nonzero(bad.any(axis=1))[0][0])
        what = "NaN" if np.isnan(a[row]).any() else "inf"
        where = "" if single else f" (row {row} of {a.shape[0]})"
        raise InputError(f"{name} holds {what}{where}: {a[row].tolist()}; all values must be finite")
    return a, single


def as_transforms(T, name="T"):
    """``T`` as ``(N, 4, 4)`` float array plus a ``single`` flag; checks it is homogeneous and rigid."""
    a = np.asarray(T, dtype=float)
    if a.shape == (4, 4):
        single, a = True, a[None]
    elif a.ndim == 3 and a.shape[1:] == (4, 4):
        single = False
    else:
        raise InputError(f"{name} must be a 4x4 homogeneous transform or a batch (N, 4, 4); got shape {a.shape}")
    if a.shape[0] == 0:
        raise InputError(f"{name} is an empty batch; give at least one transform")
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
            f"with det +1, last row [0, 0, 0, 1])"
        )
    return a, single
