"""Variable stiffness: by task stage ([PandaHandover] Table 6.1) and by time ([PandaHandover] eq 6.5, corrected).

[PandaHandover] eq 6.4 makes the translational stiffness a function of time,
``K_t = (f_x(t), f_y(t), f_z(t))``; §6.4 picks it by task stage instead.

Units: the translational stiffness is in N/m. (The thesis also lists its
rotational gains in N/m; they are N·m/rad and N·m·s/rad.)
"""

import numpy as np

from labkit._checks import positive
from labkit.errors import InputError

__all__ = ["TABLE_6_1", "STIFFNESS_LEVELS", "stage_stiffness", "cleaning_stiffness",
           "cleaning_stiffness_as_printed", "ramp"]

#: [PandaHandover] Table 6.1: (step, description, stage, stiffness level)
TABLE_6_1 = (
    (1, "Hold at the default position", "No interaction", "high"),
    (2, "Move towards object's location and adjust orientation", "No interaction", "high"),
    (3, "Pick the object, raise arm and adjust orientation", "Interact with object", "medium"),
    (4, "Move towards hand's initial location", "Interact with object", "medium"),
    (5, "Follow the movement of the hand", "Interact with human", "low"),
    (6, "Move back to default position", "No interaction", "high"),
    (7, "Hold at the default position", "No interaction", "high"),
)

#: [PandaHandover] §6.4.2: K_t(high), K_t(med), K_t(low) in N/m
STIFFNESS_LEVELS = {"high": 300.0, "medium": 250.0, "low": 200.0}


def stage_stiffness(step, levels=None):
    """Translational stiffness (N/m) of Table 6.1 step(s) 1-7 ([PandaHandover] §6.4.2).

    Parameters
    ----------
    step : int or array_like of int
        Task step(s).
    levels : dict, optional
        ``{"high", "medium", "low"}`` stiffness, N/m > 0; 300/250/200 by default.

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> from labkit.motion import stage_stiffness
    >>> stage_stiffness([1, 2, 3, 4, 5, 6, 7])    # N/m; step 5 follows the hand: low
    array([300., 300., 250., 250., 200., 300., 300.])
    """
    lv = dict(STIFFNESS_LEVELS if levels is None else levels)
    if set(lv) != {"high", "medium", "low"}:
        raise InputError(f"levels needs the keys 'high', 'medium', 'low'; got {sorted(lv)}")
    for name, v in lv.items():
        positive(v, f"stiffness level {name!r}", "N/m")
    s = np.asarray(step)
    if s.dtype.kind not in "iu" and not (s.dtype.kind == "f" and np.all(s == np.round(s))):
        raise InputError(f"step must be an integer 1-7 (Table 6.1); got {step!r}")
    s = s.astype(int)
    if np.any((s < 1) | (s > 7)):
        raise InputError(f"Table 6.1 has steps 1-7; got {step!r}")
    table = np.array([lv[row[3]] for row in TABLE_6_1])
    out = table[s - 1]
    return float(out) if out.ndim == 0 else out


def ramp(t, k0, k1, t0, t1):
    """Piecewise-linear stiffness shaped like ``t`` (s): ``k0`` before ``t0``, linear to ``k1`` at ``t1 > t0``,
    ``k1`` after.

    Parameters
    ----------
    t : float or array_like
        Time(s), s.
    k0, k1 : float
        Stiffness before and after the ramp (N/m, or any unit: the ramp keeps it).
    t0, t1 : float
        Start and end of the ramp, s.

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.motion import ramp
    >>> ramp(np.array([0.0, 5.0, 10.0, 15.0, 20.0]), 150.0, 300.0, 5.0, 15.0)
    array([150., 150., 225., 300., 300.])
    """
    t = np.asarray(t, dtype=float)
    if not np.isfinite(t).all():
        raise InputError("t holds NaN or inf; times must be finite (s)")
    if not t1 > t0:
        raise InputError(f"the ramp needs t1 > t0; got t0={t0}, t1={t1}")
    out = k0 + (k1 - k0) * np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return float(out) if out.ndim == 0 else out


def cleaning_stiffness(t):
    """Surface-cleaning stiffness schedule K_t(t) in N/m ([PandaHandover] eq 6.5, ramp corrected).

    150 N/m for t < 10 s, a linear ramp to 300 N/m at 48 s (slope 150/38 ≈ 3.95 N/(m·s)),
    then 300 N/m, shaped like ``t`` (s since the start of the cleaning). The same value
    is used for x, y and z (§6.5.2).

    Notes
    -----
    Eq 6.5 prints the middle piece as ``150 + 0.375 t``, which gives 153.75 N/m at 10 s
    (a jump) and 168 N/m at 48 s (then a jump to 300). The text says the stiffness
    "increases linearly from 10 to 48 seconds" between the low and the high level, i.e.
    ``150 + (150/38) (t - 10)``, used here.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.motion import cleaning_stiffness
    >>> cleaning_stiffness(np.array([0.0, 10.0, 29.0, 48.0, 60.0]))    # continuous at 10 s and 48 s
    array([150., 150., 225., 300., 300.])
    """
    return ramp(t, 150.0, 300.0, 10.0, 48.0)


def cleaning_stiffness_as_printed(t):
    """Eq 6.5 exactly as [PandaHandover] prints it, N/m at ``t`` s: ``150``, ``150 + 0.375 t`` from 10 s, ``300``
    from 48 s.

    It jumps at both switches (for the lab); :func:`cleaning_stiffness` is the corrected ramp.

    Parameters
    ----------
    t : float or array_like
        Time(s) since the start of the cleaning, s.

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.motion import cleaning_stiffness_as_printed
    >>> np.round(cleaning_stiffness_as_printed(np.array([9.999, 10.0, 47.999, 48.0])), 3)   # +3.75, +132 N/m
    array([150.  , 153.75, 168.  , 300.  ])
    """
    t = np.asarray(t, dtype=float)
    out = np.where(t < 10.0, 150.0, np.where(t < 48.0, 150.0 + 0.375 * t, 300.0))
    return float(out) if out.ndim == 0 else out
