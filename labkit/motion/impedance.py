"""1-D impedance control against a stiff environment ([PandaHandover] §6.1, Fig 6.1).

The robot's end-effector is a mass ``m`` (kg) held by the impedance controller
with a virtual spring ``k`` (N/m) and damper ``b`` (N·s/m) to a target
``x_d`` (m). A rigid-ish environment (a wall of stiffness ``k_e``, N/m) sits at
``x_e``; the wall only pushes, so it acts while ``x >= x_e``::

    m x'' + b x' + k (x - x_d) = -f,     f = k_e (x - x_e) if x >= x_e else 0

Fig 6.1 (a) is free motion (f = 0), (b) the moment of contact (x = x_e, f = 0),
(c) contact. At rest in contact the two springs are in series, so the steady
force is ``f = k (x_d - x_e) k_e / (k + k_e)`` (-> ``k (x_d - x_e)`` for a rigid wall).

Integrator: the dynamics are linear in each mode (free / contact), so each
1 ms step is the *exact* solution of the mode the step starts in (matrix
exponential of the affine system, computed once per mode). The only
approximation is that a mode switch is noticed at the next step boundary.
"""

from collections import namedtuple

import numpy as np
from scipy.linalg import expm

from labkit._checks import positive, step_size
from labkit.errors import InputError

__all__ = ["ContactResult", "steady_contact_force", "steady_contact_position", "critical_damping",
           "damping_ratio", "simulate_contact", "transfer_functions", "step_response"]

ContactResult = namedtuple("ContactResult", "t x v f")
ContactResult.__doc__ = """Samples of a 1-D contact simulation (what :func:`simulate_contact` returns).

A named tuple: unpack it (``t, x, v, f = result``) or use the fields by name.

Parameters
----------
t : ndarray, shape (T,)
    Sample times, s.
x : ndarray, shape (T,)
    End-effector position, m.
v : ndarray, shape (T,)
    End-effector velocity, m/s.
f : ndarray, shape (T,)
    Force the wall takes, N (>= 0; zero out of contact).

Examples
--------
>>> from labkit.motion import simulate_contact
>>> res = simulate_contact(m=1.0, b=40.0, k=300.0, x_d=0.02, x_e=0.0, k_e=2e4, duration=1.0)
>>> res.t.shape, res._fields
((1001,), ('t', 'x', 'v', 'f'))
>>> t, x, v, f = res
>>> print(f"{f[-1]:.2f} N")
5.91 N
"""


def _params(m=None, b=None, k=None, k_e=None):
    out = []
    if m is not None:
        out.append(positive(m, "mass m", "kg"))
    if b is not None:
        out.append(positive(b, "damping b", "N·s/m", allow_zero=True))
    if k is not None:
        out.append(positive(k, "stiffness k", "N/m"))
    if k_e is not None:
        out.append(positive(k_e, "environment stiffness k_e", "N/m", allow_zero=True))
    return out


def steady_contact_force(k, k_e, x_d, x_e):
    """Steady contact force (N, >= 0) of the impedance spring ``k`` against the wall ``k_e`` ([PandaHandover] §6.1).

    ``f = k (x_d - x_e) k_e / (k + k_e)`` when the target lies behind the wall (``x_d > x_e``), else
    0: the two springs in series. Arrays broadcast.

    Parameters
    ----------
    k, k_e, x_d, x_e : float or array_like
        Impedance (> 0) and wall (>= 0) stiffness, N/m; target and wall position, m.

    Returns
    -------
    float or ndarray

    Examples
    --------
    A 300 N/m impedance told to go 2 cm into a 20 kN/m wall pushes with a bit less than the
    rigid-wall force ``k (x_d - x_e)`` = 6 N:

    >>> from labkit import rounded
    >>> from labkit.motion import steady_contact_force
    >>> rounded(steady_contact_force(300.0, 2e4, [-0.01, 0.0, 0.02], 0.0), 4)     # no contact, touching, pushing
    array([0.    , 0.    , 5.9113])
    """
    k = np.asarray(k, dtype=float)
    k_e = np.asarray(k_e, dtype=float)
    if np.any(~np.isfinite(k) | (k <= 0)) or np.any(~np.isfinite(k_e) | (k_e < 0)):
        raise InputError("stiffness k must be > 0 and k_e >= 0 (N/m), all finite")
    d = np.asarray(x_d, dtype=float) - np.asarray(x_e, dtype=float)
    if not np.isfinite(d).all():
        raise InputError("x_d and x_e must be finite positions (m)")
    f = k * np.maximum(d, 0.0) * k_e / (k + k_e)
    return f[()] if f.ndim == 0 else f


def steady_contact_position(k, k_e, x_d, x_e):
    """Where the end-effector rests, m: ``(k x_d + k_e x_e) / (k + k_e)`` in contact, else ``x_d``.

    Parameters
    ----------
    k, k_e, x_d, x_e : float or array_like
        As :func:`steady_contact_force`.

    Returns
    -------
    float or ndarray

    Examples
    --------
    The wall gives way by f / k_e, here 0.3 mm:

    >>> from labkit.motion import steady_contact_position
    >>> print(f"{steady_contact_position(300.0, 2e4, 0.02, 0.0) * 1e3:.3f} mm")
    0.296 mm
    """
    f = steady_contact_force(k, k_e, x_d, x_e)
    return np.asarray(x_d, dtype=float) - f / np.asarray(k, dtype=float)


def critical_damping(m, k, k_e=0.0):
    """Damping (N·s/m) that makes the mass-spring critically damped: ``b = 2 sqrt(m (k + k_e))``.

    With ``k_e = 0`` this is free motion; in contact the wall's spring adds to ``k``. One ``b``
    cannot be critical in both: tuned for free motion the contact is underdamped (damping ratio
    ``sqrt(k / (k + k_e))``), tuned for contact the free motion is overdamped.

    Parameters
    ----------
    m, k, k_e : float
        Mass, kg (> 0); impedance stiffness and the wall's, added in contact, N/m (> 0, >= 0).

    Returns
    -------
    float

    Examples
    --------
    >>> from labkit.motion import critical_damping
    >>> print(f"{critical_damping(1.0, 300.0):.2f}, {critical_damping(1.0, 300.0, k_e=2e4):.1f} N·s/m")   # free; at a 20 kN/m wall
    34.64, 285.0 N·s/m
    """
    m, k, k_e = _params(m=m, k=k, k_e=k_e)
    return 2.0 * np.sqrt(m * (k + k_e))


def damping_ratio(m, b, k, k_e=0.0):
    """Damping ratio ``zeta = b / (2 sqrt(m (k + k_e)))``, dimensionless (1 critical, < 1 oscillates).

    Parameters
    ----------
    m, b, k, k_e : float
        As :func:`critical_damping`; ``b`` in N·s/m, >= 0.

    Returns
    -------
    float

    Examples
    --------
    Damping tuned critical for free motion leaves the contact underdamped, ``zeta = sqrt(k / (k + k_e))``:

    >>> import numpy as np
    >>> from labkit.motion import critical_damping, damping_ratio
    >>> b = critical_damping(1.0, 300.0)
    >>> print(f"{damping_ratio(1.0, b, 300.0, k_e=2e4):.4f}", f"{np.sqrt(300 / 20300):.4f}")
    0.1216 0.1216
    """
    m, b, k, k_e = _params(m=m, b=b, k=k, k_e=k_e)
    return b / (2.0 * np.sqrt(m * (k + k_e)))


def _step_matrix(m, b, k, k_eff, u, dt):
    """Exact one-step map of z' = A z + c for z = (x, v): returns the 3x3 augmented matrix."""
    A = np.zeros((3, 3))
    A[0, 1] = 1.0
    A[1, 0] = -k_eff / m
    A[1, 1] = -b / m
    A[1, 2] = u / m
    return expm(A * dt)


def simulate_contact(m, b, k, x_d, x_e=np.inf, k_e=0.0, duration=2.0, dt=1e-3, x0=0.0, v0=0.0):
    """Simulate the 1-D impedance-controlled mass moving towards ``x_d`` behind a wall (the module docstring's
    integrator).

    Parameters
    ----------
    m : float
        End-effector (apparent) mass, kg.
    b, k : float
        Impedance damping (N·s/m, >= 0) and stiffness (N/m, > 0).
    x_d : float
        Target position, m.
    x_e, k_e : float
        Wall position (m; ``inf``: no wall) and stiffness (N/m, >= 0).
    duration, dt : float
        Simulated time and fixed step, s; ``dt`` must fit ``duration``.
    x0, v0 : float
        Initial position (m) and velocity (m/s).

    Returns
    -------
    ContactResult
        ``t, x, v, f``, each (T,), ``T = round(duration / dt) + 1``; ``f`` the force the wall takes, N.

    Examples
    --------
    Critically damped for free motion, the mass reaches a wall 2 cm short of its target, rings (the
    contact is underdamped) and settles on the series-spring force:

    >>> from labkit.motion import critical_damping, simulate_contact, steady_contact_force
    >>> res = simulate_contact(m=1.0, b=critical_damping(1.0, 300.0), k=300.0, x_d=0.02, x_e=0.0, k_e=2e4, x0=-0.05)
    >>> print(f"peak {res.f.max():.1f} N, final {res.f[-1]:.3f} N, steady {steady_contact_force(300.0, 2e4, 0.02, 0.0):.3f} N")
    peak ... N, final 5.911 N, steady 5.911 N
    """
    m, b, k, k_e = _params(m=m, b=b, k=k, k_e=k_e)
    duration = positive(duration, "duration", "s")
    dt = step_size(dt, duration)
    x_d, x0, v0 = (float(v) for v in (x_d, x0, v0))
    if not np.isfinite([x_d, x0, v0]).all() or np.isnan(x_e):
        raise InputError("x_d, x0, v0 must be finite and x_e a position or inf (m, m/s)")
    n = int(round(duration / dt))
    wall = np.isfinite(x_e) and k_e > 0
    P_free = _step_matrix(m, b, k, k, k * x_d, dt)
    P_cont = _step_matrix(m, b, k, k + k_e, k * x_d + k_e * x_e, dt) if wall else P_free
    a = [P_free[0].tolist(), P_free[1].tolist()]
    c = [P_cont[0].tolist(), P_cont[1].tolist()]
    x = np.empty(n + 1)
    v = np.empty(n + 1)
    xi, vi = x0, v0
    x[0], v[0] = xi, vi
    xe = float(x_e)
    for i in range(1, n + 1):  # scalar arithmetic: a 2-state step costs well under a microsecond
        (p00, p01, p02), (p10, p11, p12) = c if (wall and xi >= xe) else a
        xi, vi = p00 * xi + p01 * vi + p02, p10 * xi + p11 * vi + p12
        x[i], v[i] = xi, vi
    f = k_e * np.maximum(x - xe, 0.0) if wall else np.zeros_like(x)
    return ContactResult(np.arange(n + 1) * dt, x, v, f)


def transfer_functions(m, b, k, k_e=0.0):
    """Laplace-domain models of Fig 6.1 as python-control transfer functions (the ``motion`` extra, imported only here).

    Parameters
    ----------
    m, b, k, k_e : float
        As :func:`damping_ratio`.

    Returns
    -------
    dict
        ``"free"``: X/X_d = k / (m s^2 + b s + k); ``"contact"``: X/X_d = k / (m s^2 + b s + k + k_e)
        (x from the wall); ``"force"``: F/X_d = k k_e / (m s^2 + b s + k + k_e), whose DC gain is
        :func:`steady_contact_force` per metre of target behind the wall.

    Examples
    --------
    >>> import control
    >>> from labkit.motion import transfer_functions
    >>> tfs = transfer_functions(1.0, 34.64, 300.0, k_e=2e4)
    >>> print(f"{control.dcgain(tfs['force']) * 0.02:.3f} N")          # a target 2 cm behind the wall
    5.911 N
    """
    import control  # lazy: optional dependency (extra "motion"), imported only here

    m, b, k, k_e = _params(m=m, b=b, k=k, k_e=k_e)
    return {
        "free": control.tf([k], [m, b, k]),
        "contact": control.tf([k], [m, b, k + k_e]),
        "force": control.tf([k * k_e], [m, b, k + k_e]),
    }


def step_response(m, b, k, k_e=0.0, amplitude=1.0, duration=2.0, dt=1e-3, which="free"):
    """Step response ``(t (T,) s, y (T,))`` of one of :func:`transfer_functions`' models, ``amplitude`` m, with
    python-control.

    Parameters
    ----------
    m, b, k, k_e : float
        As :func:`transfer_functions`.
    amplitude : float
        Size of the target step, m.
    duration, dt : float
        Length of the response and sample step, s.
    which : {"free", "contact", "force"}
        The model; ``y`` is a position (m) or the contact force (N).

    Returns
    -------
    t, y : ndarray, shape (T,)

    Examples
    --------
    The Laplace model agrees with the time-domain simulation once settled:

    >>> from labkit.motion import simulate_contact, step_response
    >>> t, f = step_response(1.0, 34.64, 300.0, k_e=2e4, amplitude=0.02, which="force")
    >>> sim = simulate_contact(1.0, 34.64, 300.0, x_d=0.02, x_e=0.0, k_e=2e4)
    >>> print(f"{f[-1]:.3f} N, {sim.f[-1]:.3f} N")
    5.911 N, 5.911 N
    """
    import control  # lazy: python-control (motion extra)

    if which not in ("free", "contact", "force"):
        raise InputError(f"which must be 'free', 'contact' or 'force'; got {which!r}")
    duration = positive(duration, "duration", "s")
    dt = step_size(dt, duration)
    sys = transfer_functions(m, b, k, k_e)[which]
    t = np.arange(int(round(duration / dt)) + 1) * dt
    resp = control.step_response(sys, T=t)
    return np.asarray(resp.time), float(amplitude) * np.asarray(resp.outputs).reshape(-1)
