"""A Cartesian impedance-controlled end-effector as a point mass, and the surface-cleaning task
([PandaHandover] §6.5, eq 6.5, Fig 6.7).

The end-effector is a point mass ``m`` (kg, the arm's apparent Cartesian mass)
driven by the translational part of eq 6.1 written in Cartesian space::

    m x'' = F + F_env + f_ext,   F = -K_t (x - x_d) - B_t x'

Surface cleaning (§6.5): the gripper holds a duster on the top of a box at
height ``z_s``; the desired z lies ``depth`` below the surface, so the box
pushes back with the normal force F_n (a stiff unilateral spring ``k_e`` with
a little damping ``b_e``) and Coulomb friction ``|F_f| <= mu F_n`` opposes the
sliding along y (Fig 6.7). Under load the actual z sits above the desired z by
``F_n / K_t`` and the actual y lags the desired y by ``F_f / K_t = mu F_n / K_t``.

Integrator: semi-implicit Euler at a fixed step (1 kHz). Friction is applied
as an impulse bounded by ``mu F_n dt`` (time-stepping Coulomb friction), so the
duster sticks exactly when the tangential force is below ``mu F_n``, with no
regularisation and no chatter.
"""

import math
from collections import namedtuple

import numpy as np

from labkit._checks import finite, positive, step_size
from labkit.errors import InputError
from labkit.motion.arm_dynamics import B_T
from labkit.motion.schedules import cleaning_stiffness

__all__ = ["CartesianMass", "TrackResult", "track", "CleaningResult", "surface_cleaning", "cleaning_path"]

TrackResult = namedtuple("TrackResult", "t x x_d K force")
TrackResult.__doc__ = """A tracking run of :func:`track` (a named tuple).

Parameters
----------
t : ndarray, shape (T,)
    Sample times, s.
x, x_d : ndarray, shape (T, 3)
    Actual and desired position, m.
K : ndarray, shape (T, 3)
    Stiffness used at each step, N/m (per axis).
force : ndarray, shape (T, 3)
    Commanded force ``-K x~ - B x'``, N.

Examples
--------
>>> import numpy as np
>>> from labkit.motion import track
>>> x_d = np.zeros((100, 3))
>>> run = track(x_d, K=300.0)
>>> run._fields, run.K.shape
(('t', 'x', 'x_d', 'K', 'force'), (100, 3))
"""

CleaningResult = namedtuple("CleaningResult", "t x x_d K contact force")
CleaningResult.__doc__ = """A surface-cleaning run of :func:`surface_cleaning` (a named tuple).

Parameters
----------
t : ndarray, shape (T,)
    Sample times, s.
x, x_d : ndarray, shape (T, 3)
    Actual and desired gripper position, m.
K : ndarray, shape (T,)
    Stiffness K_t at each step, N/m (the same on x, y, z).
contact : ndarray, shape (T, 3)
    Force of the box on the gripper: friction along x and y, normal force along z (N).
force : ndarray, shape (T, 3)
    Commanded impedance force ``-K x~ - B x'``, N.

Examples
--------
>>> from labkit.motion import surface_cleaning
>>> run = surface_cleaning(duration=1.0)
>>> run._fields
('t', 'x', 'x_d', 'K', 'contact', 'force')
>>> run.t.shape, run.contact.shape
((1001,), (1001, 3))
"""


class CartesianMass:
    """A 3-D point mass under Cartesian impedance control (the module docstring's plant), one fixed step at a time.

    Parameters
    ----------
    x0 : array_like (3,)
        Initial position, m, at rest.
    m : float
        Apparent mass, kg.
    dt : float
        Fixed step, s.

    Examples
    --------
    Pulled 10 cm along x by a 300 N/m spring with 35 N·s/m damping, the mass settles on the target:

    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.motion import CartesianMass
    >>> plant = CartesianMass([0.0, 0.0, 0.0], m=1.0)
    >>> target = np.array([0.1, 0.0, 0.0])
    >>> F = [plant.step(target, K=300.0, B=35.0) for _ in range(3000)]
    >>> float(F[0][0]), rounded(plant.x, 4)          # N at the start (300 N/m * 0.1 m); m after 3 s
    (30.0, array([0.1, 0. , 0. ]))
    """

    def __init__(self, x0, m=1.0, dt=1e-3):
        self.x = finite(x0, "x0", (3,)).copy()
        self.v = np.zeros(3)
        self.m = positive(m, "mass m", "kg")
        self.dt = step_size(dt)

    def step(self, x_d, K, B, f_ext=None):
        """One semi-implicit Euler step towards ``x_d`` (3,) m (velocity first); returns the force ``-K (x - x_d) -
        B v`` (3,) N at its start.

        ``K`` (N/m) and ``B`` (N·s/m) are scalars or (3,) diagonal gains; ``f_ext`` (3,) N an external force.
        """
        F = -K * (self.x - x_d) - B * self.v
        acc = F if f_ext is None else F + f_ext
        self.v = self.v + (self.dt / self.m) * acc
        self.x = self.x + self.dt * self.v
        return F


def track(x_d, K, B=B_T, m=1.0, dt=1e-3, x0=None, f_ext=None):
    """Follow a sampled trajectory ``x_d`` (T, 3) m with a per-step stiffness ``K``: what a schedule does
    ([PandaHandover] eq 6.4).

    Positions and velocities are continuous, so when K steps by dK the commanded force steps by
    -dK x~ and nothing else.

    Parameters
    ----------
    x_d : array_like, shape (T, 3)
        Desired positions, one per step (T >= 2).
    K : float or array_like, shape (T,) or (T, 3)
        Stiffness, N/m (>= 0): constant, one per step, or per step and axis.
    B : float or array_like, shape (3,)
        Damping, N·s/m (>= 0); [PandaHandover]'s B_t = 35 by default.
    m, dt : float
        Apparent mass (kg) and fixed step (s).
    x0 : array_like, shape (3,), optional
        Start position, m, at rest; the first desired point by default.
    f_ext : array_like, shape (3,), optional
        A constant external force, N.

    Returns
    -------
    TrackResult
        ``t`` (T,), ``x`` and ``x_d`` (T, 3), ``K`` (T, 3), ``force`` (T, 3).

    Examples
    --------
    Following a 0.1 m/s line along x, the mass lags by B v / K (11.7 mm at 300 N/m); halving K at
    t = 1 s steps the force by -dK x~ = -1.75 N:

    >>> import numpy as np
    >>> from labkit.motion import track
    >>> t = np.arange(2001) * 1e-3                                    # s
    >>> x_d = np.column_stack([0.1 * t, np.zeros_like(t), np.zeros_like(t)])
    >>> run = track(x_d, K=np.where(t < 1.0, 300.0, 150.0))
    >>> print(f"lag {(x_d[999, 0] - run.x[999, 0]) * 1e3:.1f} mm, force step {run.force[1000, 0] - run.force[999, 0]:.2f} N")
    lag 11.7 mm, force step -1.75 N
    """
    X_d = finite(x_d, "x_d")
    if X_d.ndim != 2 or X_d.shape[1] != 3 or X_d.shape[0] < 2:
        raise InputError(f"x_d must be (T, 3) with T >= 2 samples; got {X_d.shape}")
    n = X_d.shape[0]
    Kt = finite(K, "K")
    Kt = np.broadcast_to(Kt[:, None] if Kt.ndim == 1 else Kt, (n, 3)) if Kt.ndim else np.full((n, 3), float(Kt))
    if Kt.min() < 0:
        raise InputError("stiffness K must be >= 0 N/m at every step")
    Bv = finite(B, "B") * np.ones(3)
    if Bv.min() < 0:
        raise InputError("damping B must be >= 0 N·s/m")
    fe = None if f_ext is None else finite(f_ext, "f_ext", (3,))
    plant = CartesianMass(X_d[0] if x0 is None else x0, m=m, dt=dt)
    X, F = np.empty((n, 3)), np.empty((n, 3))
    for i in range(n):
        X[i] = plant.x
        F[i] = plant.step(X_d[i], Kt[i], Bv, fe)
    return TrackResult(np.arange(n) * plant.dt, X, X_d, np.array(Kt), F)


def cleaning_path(t, start=(0.45, 0.0), y_edge=0.10, y_end=-0.10, t_turn=20.0, duration=60.0):
    """Desired (x, y) (T, 2) m of the cleaning stroke at times ``t`` (T,) s: along +y to the box edge, then along -y.

    "Equal step" planning ([PandaHandover] §6.5.2): constant speed on each leg, from ``start`` to
    ``y_edge`` at ``t_turn``, then to ``y_end`` at ``duration``, held after.

    Parameters
    ----------
    t : array_like, shape (T,)
        Times, s.
    start : (float, float)
        Start (x, y), m.
    y_edge, y_end : float
        y at the turn and at the end, m.
    t_turn, duration : float
        Times of the turn and the end, s.

    Returns
    -------
    ndarray, shape (T, 2)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.motion import cleaning_path
    >>> rounded(cleaning_path(np.array([0.0, 10.0, 20.0, 40.0, 60.0]))[:, 1], 3)
    array([ 0.  ,  0.05,  0.1 ,  0.  , -0.1 ])
    """
    t = np.asarray(t, dtype=float)
    y0 = start[1]
    y = np.where(t < t_turn, y0 + (y_edge - y0) * t / t_turn,
                 y_edge + (y_end - y_edge) * np.clip((t - t_turn) / (duration - t_turn), 0, 1))
    return np.stack([np.full_like(t, start[0]), y], axis=-1)


def surface_cleaning(duration=60.0, dt=1e-3, stiffness=cleaning_stiffness, damping=B_T, m=1.0,
                     z_surface=0.20, depth=0.02, mu=0.3, k_e=2.0e4, b_e=50.0, start_height=0.01, path=None):
    """Simulate [PandaHandover]'s surface-cleaning experiment (§6.5, the module docstring's model) with eq 6.5's
    stiffness ramp.

    Parameters
    ----------
    duration, dt : float
        Simulated time and fixed step, s (60 s at 1 kHz as in the thesis).
    stiffness : callable
        ``K_t(t)`` >= 0 in N/m, the same on x, y, z (§6.5.2); the corrected eq 6.5 by default.
    damping, m : float
        B_t (N·s/m) and the apparent end-effector mass (kg).
    z_surface, depth : float
        Height of the box top and how far below it the desired z lies, m.
    mu : float
        Coulomb friction coefficient between duster and box (>= 0).
    k_e, b_e : float
        Box contact stiffness (N/m) and damping (N·s/m).
    start_height : float
        The gripper starts at rest this far above the surface, m.
    path : callable, optional
        ``path(t) -> (T, 2)`` desired (x, y), m; :func:`cleaning_path` by default.

    Returns
    -------
    CleaningResult
        ``T = round(duration/dt) + 1`` samples of positions, stiffness and forces.

    Examples
    --------
    The first 5 s (K_t = 150 N/m): the box pushes back with F_n, the gripper rides F_n / K_t above
    its desired z, and Coulomb friction mu F_n opposes the sliding:

    >>> from labkit.motion import surface_cleaning
    >>> run = surface_cleaning(duration=5.0, mu=0.3)
    >>> fn, ff = run.contact[-1, 2], run.contact[-1, 1]
    >>> print(f"F_n {fn:.2f} N, friction {ff:.3f} N = -mu F_n {-0.3 * fn:.3f} N")
    F_n 2.98 N, friction -0.893 N = -mu F_n -0.893 N
    >>> print(f"{(run.x[-1, 2] - run.x_d[-1, 2]) * 1e3:.2f} mm = F_n / K_t {fn / run.K[-1] * 1e3:.2f} mm")
    19.85 mm = F_n / K_t 19.85 mm
    """
    duration = positive(duration, "duration", "s")
    dt = step_size(dt, duration)
    m = positive(m, "mass m", "kg")
    B = positive(damping, "damping", "N·s/m", allow_zero=True)
    mu = positive(mu, "mu", allow_zero=True)
    k_e = positive(k_e, "k_e", "N/m")
    b_e = positive(b_e, "b_e", "N·s/m", allow_zero=True)
    depth = positive(depth, "depth", "m", allow_zero=True)
    if not callable(stiffness):
        raise InputError("stiffness must be a function of time t (s) returning N/m, e.g. cleaning_stiffness")
    n = int(round(duration / dt))
    t = np.arange(n + 1) * dt
    xy = (cleaning_path(t, duration=duration) if path is None else finite(path(t), "path(t)", (n + 1, 2)))
    X_d = np.column_stack([xy, np.full(n + 1, z_surface - depth)])
    K = np.asarray(stiffness(t), dtype=float) * np.ones(n + 1)
    if not np.isfinite(K).all() or K.min() < 0:
        raise InputError("the stiffness schedule must give finite values >= 0 N/m")
    X, F, Fc = np.empty((n + 1, 3)), np.empty((n + 1, 3)), np.zeros((n + 1, 3))
    x = [X_d[0, 0], X_d[0, 1], z_surface + start_height]
    v = [0.0, 0.0, 0.0]
    h = dt / m
    xd_all, K_all = X_d.tolist(), K.tolist()
    for i in range(n + 1):
        xd, k = xd_all[i], K_all[i]
        f = [-k * (x[j] - xd[j]) - B * v[j] for j in range(3)]
        pen = z_surface - x[2]
        fn = max(k_e * pen - b_e * v[2], 0.0) if pen > 0 else 0.0
        X[i], F[i] = x, f
        # normal direction first, then tangential friction bounded by mu * Fn (impulse form)
        v[2] += h * (f[2] + fn)
        vx, vy = v[0] + h * f[0], v[1] + h * f[1]
        sp = math.hypot(vx, vy)
        lim = h * mu * fn
        if sp <= lim:                      # sticks: friction cancels the tangential motion
            fx, fy = -vx / h, -vy / h
            vx = vy = 0.0
        else:
            fx, fy = -mu * fn * vx / sp, -mu * fn * vy / sp
            vx, vy = vx * (1 - lim / sp), vy * (1 - lim / sp)
        Fc[i] = fx, fy, fn
        v[0], v[1] = vx, vy
        x = [x[0] + dt * v[0], x[1] + dt * v[1], x[2] + dt * v[2]]
    return CleaningResult(t, X, X_d, K, Fc, F)
