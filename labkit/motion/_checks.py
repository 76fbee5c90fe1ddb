"""Input checks shared by the motion simulations (clear messages, never a silent NaN)."""

import numpy as np

from labkit.errors import InputError


def positive(value, name, unit="", allow_zero=False):
    """``value`` as a float that is finite and > 0 (or >= 0 with ``allow_zero``)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number{unit and ' in ' + unit}; got {value!r}") from None
    ok = np.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        what = "a finite number >= 0" if allow_zero else "a finite number > 0"
        raise InputError(f"{name} must be {what}{unit and ' (' + unit + ')'}; got {value!r}")
    return v


def finite(value, name, shape=None):
    """``value`` as a float array with every entry finite (and the given shape, if any)."""
    a = np.asarray(value, dtype=float)
    if shape is not None and a.shape != tuple(shape):
        raise InputError(f"{name} must have shape {tuple(shape)}; got {a.shape}")
    if not np.isfinite(a).all():
        raise InputError(f"{name} holds NaN or inf; every entry must be finite")
    return a


def gains(value, n, name, unit):
    """A stiffness/damping gain given as a scalar, n diagonal entries or an (n, n) matrix -> (n, n).

    Every diagonal entry must be >= 0 and the matrix symmetric positive semi-definite.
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
        raise InputError(f"{name} must be symmetric with no negative eigenvalue ({unit}); got {value!r}")
    return a


def step_size(dt, duration=None):
    """The fixed integration step (s): finite, > 0 and not longer than ``duration``."""
    dt = positive(dt, "dt", "s")
    if duration is not None:
        duration = positive(duration, "duration", "s")
        if dt > duration:
            raise InputError(f"dt = {dt} s is longer than the duration {duration} s")
    return dt
