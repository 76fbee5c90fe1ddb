"""Discrete dynamic movement primitives ([PandaHandover] ch. 5, eqs 5.1-5.7).

Transformation system (eqs 5.1-5.2), with tau the movement duration::

    tau * v' = alpha * (beta * (g - y) - v) + f(x)
    tau * y' = v

canonical system (eq 5.4) ``tau * x' = -alpha_x * x`` so ``x(t) = exp(-alpha_x t / tau)``,
and the forcing term (eqs 5.5-5.6)::

    f(x) = sum_i(Psi_i(x) w_i) / sum_i(Psi_i(x)) * x * (g - y0),   Psi_i(x) = exp(-h_i (x - c_i)^2)

[PandaHandover] prints the denominator of eqs 5.3 and 5.6 as ``sum Psi_i w_i``, which
cancels the numerator to 1; the normalisation is by ``sum Psi_i``, used here.

The thesis does not say how the weights are learned. By default they are fitted together, by least
squares on the demonstration's forcing term (``regression="lstsq"``, as movement_primitives
does); ``regression="lwr"`` fits each weight alone by locally weighted regression (Schaal and
Ijspeert's classic, pydmps's). With 50 basis functions the joint fit reproduces a demonstration
about 80 times more closely: neighbouring basis functions overlap, and LWR ignores that. The
reproduction error at the end matters beyond the demo: at a new goal it is stretched with the
movement (y(t) - y0 scales by (g' - y0) / (g - y0) per dimension), and with alpha_x = 1 the phase is
still exp(-1) at t = tau, so the forcing term has not died out by then.

Because ``x(t)`` is known in closed form, ``f`` is a known input and the
transformation system is a linear ODE: a rollout is its exact solution (the
homogeneous part in closed form plus the forced part through a first-order-hold
discrete filter), not a step-by-step Euler loop.
"""

from functools import lru_cache

import numpy as np
from scipy import signal
from scipy.interpolate import CubicHermiteSpline
from scipy.linalg import expm

from labkit._checks import positive, step_size
from labkit._estimator import Estimator
from labkit.errors import InputError

__all__ = ["DMP", "DMPSequence"]


def _check_demo(t, y, n_dims, n_basis):
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.ndim == 1 and n_dims == 1:
        y = y[:, None]
    if t.ndim != 1 or y.ndim != 2 or y.shape != (t.shape[0], n_dims):
        raise InputError(f"fit needs t of shape (T,) and y of shape (T, {n_dims}); got {t.shape} and {y.shape}")
    if not (np.isfinite(t).all() and np.isfinite(y).all()):
        raise InputError("the demonstration holds NaN or inf; every sample must be finite")
    if t.shape[0] < max(n_basis, 3):
        raise InputError(f"the demonstration has {t.shape[0]} samples; it needs at least as many as the "
                         f"{n_basis} basis functions (and at least 3)")
    if np.any(np.diff(t) <= 0):
        raise InputError("t must be strictly increasing (sample times in seconds)")
    return t, y


class DMP(Estimator):
    """A discrete DMP in ``n_dims`` dimensions, learned from one demonstration.

    Parameters
    ----------
    n_dims : int
        Number of dimensions (e.g. 3 for a Cartesian position).
    n_basis : int
        Gaussian basis functions per dimension, >= 2.
    alpha, beta, alpha_x : float
        Gains of eqs 5.1 and 5.4, positive; [PandaHandover]'s values 60, 15, 1 by default
        (alpha = 4 beta: critically damped).
    overlap : float
        Each basis function's value at its neighbour's centre, in (0, 1): sets
        the widths ``h_i = ln(1/overlap) / (c_{i+1} - c_i)^2`` of eq 5.5.
    regression : {"lstsq", "lwr"}
        How :meth:`fit` learns the weights (the module docstring's two ways).

    Examples
    --------
    Learn a 1-D minimum-jerk reach from 0 to 1 in 1 s, then replay it to a new
    goal and twice as slowly (spatial and temporal scaling):

    >>> import numpy as np
    >>> from labkit.motion import DMP
    >>> t = np.linspace(0.0, 1.0, 200)                               # s
    >>> y = 10 * t**3 - 15 * t**4 + 6 * t**5                         # m
    >>> dmp = DMP(n_dims=1, n_basis=30).fit(t, y)
    >>> t_new, y_new = dmp.rollout(goal=[2.0], duration=2.0, dt=0.01)
    >>> y_new.shape, float(t_new[-1]), np.round(y_new[-1], 3)
    ((201, 1), 2.0, array([2.]))
    """

    def __init__(self, n_dims, n_basis=50, alpha=60.0, beta=15.0, alpha_x=1.0, overlap=0.1, regression="lstsq"):
        if int(n_dims) != n_dims or n_dims < 1:
            raise InputError(f"n_dims must be a positive integer; got {n_dims!r}")
        if int(n_basis) != n_basis or n_basis < 2:
            raise InputError(f"n_basis must be an integer >= 2; got {n_basis!r}")
        for name, v in (("alpha", alpha), ("beta", beta), ("alpha_x", alpha_x)):
            positive(v, name)
        if not 0 < overlap < 1:
            raise InputError(f"overlap must lie strictly between 0 and 1; got {overlap!r}")
        if regression not in ("lstsq", "lwr"):
            raise InputError(f"regression must be 'lstsq' (least squares) or 'lwr' (locally weighted); got {regression!r}")
        self.regression, self.overlap = regression, overlap
        self.n_dims, self.n_basis = int(n_dims), int(n_basis)
        self.alpha, self.beta, self.alpha_x = float(alpha), float(beta), float(alpha_x)
        # centres equally spaced in time along the phase; widths from the neighbour spacing
        self.centers = np.exp(-self.alpha_x * np.linspace(0, 1, self.n_basis))
        gaps = np.abs(np.diff(self.centers))
        self.widths = np.log(1.0 / overlap) / np.append(gaps, gaps[-1]) ** 2
        self.weights = None
        # dimensions whose demonstration does not move: their forcing term is not goal-scaled
        self.unscaled = np.zeros(self.n_dims, dtype=bool)

    # -- pieces ------------------------------------------------------------
    def phase(self, t, tau):
        """Canonical system (eq 5.4) in closed form, ``x(t) = exp(-alpha_x t / tau)``, shaped like ``t`` (s).

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.motion import DMP
        >>> np.round(DMP(1).phase([0.0, 0.5, 1.0], tau=1.0), 4)
        array([1.    , 0.6065, 0.3679])
        """
        return np.exp(-self.alpha_x * np.asarray(t, dtype=float) / tau)

    def basis(self, x):
        """Basis activations ``Psi_i(x)`` (eq 5.5) of phases ``x`` (T,): (T, n_basis), 1 at each centre."""
        x = np.asarray(x, dtype=float)[..., None]
        return np.exp(-self.widths * (x - self.centers) ** 2)

    def forcing(self, x, y0, goal):
        """Forcing term f(x) (eq 5.6, normalised by sum Psi_i) of phases ``x`` (T,): (T, n_dims).

        It scales with ``goal - y0`` (each (n_dims,)) and is in the units of ``tau^2 y''`` (m for positions).
        """
        psi = self.basis(x)
        shape = (psi @ self.weights) / psi.sum(axis=1, keepdims=True)
        return shape * np.asarray(x)[:, None] * self._scale(y0, goal)

    def _scale(self, y0, goal):
        # (g - y0) of eq 5.6. A dimension whose *demonstration* does not move is not goal-scaled,
        # or its forcing term could not be learned (Ijspeert et al.'s known degenerate case); a
        # dimension that moved in the demo is scaled as eq 5.6 says, by 0 when the new goal is its
        # start (taking 1 there, as labkit once did, replayed the shape mirrored and magnified by
        # 1 / (g_demo - y0_demo))
        d = np.asarray(goal, dtype=float) - np.asarray(y0, dtype=float)
        return np.where(self.unscaled, 1.0, d)

    # -- learning ------------------------------------------------------------
    def fit(self, t, y, yd=None, ydd=None):
        """Learn the weights from one demonstration, as ``regression`` says. Returns self.

        The target is eqs 5.1-5.2 solved for f along the demonstration,
        ``f_target = tau^2 y'' - alpha (beta (g - y) - tau y')``; each sample weighs by the
        time it covers, so uneven sampling does not bias the fit.

        Parameters
        ----------
        t : array_like, shape (T,)
            Sample times in seconds, strictly increasing (uneven spacing is fine), at least
            ``n_basis`` (and 3) of them.
        y : array_like, shape (T, n_dims)
            Demonstrated positions.
        yd, ydd : array_like, shape (T, n_dims), optional
            Velocities and accelerations; estimated from the samples when omitted.

        Examples
        --------
        Fit a synthetic 3-D reaching demonstration and replay it:

        >>> import numpy as np
        >>> from labkit.motion import DMP, demo_reach
        >>> t, y = demo_reach([0.55, 0.0, 0.5], [0.45, 0.25, 0.12], n=500)   # s, m
        >>> dmp = DMP(3, n_basis=30).fit(t, y)
        >>> t_out, y_out = dmp.rollout()
        >>> bool(np.abs(y_out - y).max() < 0.005)                          # within 5 mm
        True
        """
        t, y = _check_demo(t, y, self.n_dims, self.n_basis)
        if t[-1] - t[0] <= 0:
            raise InputError("the demonstration has zero duration")
        s = t - t[0]
        yd = np.gradient(y, s, axis=0, edge_order=2) if yd is None else np.asarray(yd, dtype=float)
        ydd = np.gradient(yd, s, axis=0, edge_order=2) if ydd is None else np.asarray(ydd, dtype=float)
        if yd.shape != y.shape or ydd.shape != y.shape or not (np.isfinite(yd).all() and np.isfinite(ydd).all()):
            raise InputError(f"yd and ydd must be finite with the shape of y {y.shape}")
        tau = s[-1]
        self.tau_demo, self.t_demo = tau, s
        self.y0_demo, self.goal_demo = y[0].copy(), y[-1].copy()
        self.yd0_demo = yd[0].copy()
        self.unscaled = np.abs(y[-1] - y[0]) < 1e-9
        a, b, g = self.alpha, self.beta, y[-1]
        f_target = tau ** 2 * ydd - a * (b * (g - y) - tau * yd)        # eqs 5.1-5.2 solved for f
        x = self.phase(s, tau)
        scale = self._scale(y[0], g)                                     # (D,)
        psi = self.basis(x)                                              # (T, N)
        dt = np.gradient(s)
        if self.regression == "lwr":                                     # w_i = sum Psi_i xi f / sum Psi_i xi^2
            xi = x[:, None] * scale                                      # (T, D)
            num = psi.T @ (dt[:, None] * xi * f_target)                  # (N, D)
            den = psi.T @ (dt[:, None] * xi ** 2)
            self.weights = num / np.maximum(den, 1e-300)
        else:                                                            # f = (Phi w) (g - y0), all w at once
            Phi = psi * (x / psi.sum(axis=1))[:, None]                   # (T, N)
            A = Phi.T @ (dt[:, None] * Phi)
            A[np.diag_indices_from(A)] += 1e-10 * np.trace(A) / self.n_basis   # a basis no sample reaches gets 0
            self.weights = np.linalg.solve(A, Phi.T @ (dt[:, None] * f_target)) / scale
        return self

    def _need_fit(self):
        if self.weights is None:
            raise InputError("this DMP has not been fitted: call fit(t, y) with a demonstration first")

    # -- generation -------------------------------------------------------------
    def rollout(self, y0=None, goal=None, duration=None, dt=None, yd0=None):
        """Generate a trajectory ``(t, y)``: times (T,) s from 0 to ``duration``, positions (T, n_dims).

        Parameters
        ----------
        y0, goal : array_like (n_dims,), optional
            Start and goal; the demonstration's by default.
        duration : float, optional
            Movement time tau in seconds (temporal scaling); the demonstration's by default.
        dt : float, optional
            Output sampling step (s). By default the demonstration's own sample
            times (scaled to ``duration``) are used.
        yd0 : array_like (n_dims,), optional
            Initial velocity; the demonstration's (time-scaled) by default.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.motion import DMP
        >>> t = np.linspace(0.0, 1.0, 200)
        >>> dmp = DMP(1, n_basis=30).fit(t, 10 * t**3 - 15 * t**4 + 6 * t**5)
        >>> t_out, y_out = dmp.rollout(y0=[0.5], goal=[-1.0], dt=0.01)     # new start and goal
        >>> t_out.shape, np.round(y_out[[0, -1], 0], 3)
        ((101,), array([ 0.5, -1. ]))
        """
        self._need_fit()
        y0 = self.y0_demo if y0 is None else self._vec(y0, "y0")
        goal = self.goal_demo if goal is None else self._vec(goal, "goal")
        tau = self.tau_demo if duration is None else positive(duration, "duration", "s")
        yd0 = self.yd0_demo * self.tau_demo / tau if yd0 is None else self._vec(yd0, "yd0")
        if dt is None:
            t = self.t_demo * (tau / self.tau_demo)
        else:
            dt = step_size(dt, tau)
            t = np.arange(0.0, tau + dt / 2, dt)
        return t, self._solve(t, y0, goal, yd0, tau)

    def rollout_difference(self, x, duration=None, dt=None):
        """Difference-based DMP ([PandaHandover] eq 5.7): from rest at the current state ``x`` (n_dims,)
        to ``x`` plus the demonstrated displacement; ``(t, y)``, ``duration`` and ``dt`` as :meth:`rollout`.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.motion import DMP, demo_reach
        >>> t, y = demo_reach([0.55, 0.0, 0.5], [0.45, 0.25, 0.12], n=500)
        >>> dmp = DMP(3, n_basis=30).fit(t, y)
        >>> _, y_new = dmp.rollout_difference([0.4, 0.0, 0.3])
        >>> np.round(y_new[-1] - [0.4, 0.0, 0.3], 2), np.round(y[-1] - y[0], 2)   # same displacement, m
        (array([-0.1 ,  0.25, -0.38]), array([-0.1 ,  0.25, -0.38]))
        """
        self._need_fit()
        x = self._vec(x, "x")
        return self.rollout(y0=x, goal=x + (self.goal_demo - self.y0_demo), duration=duration, dt=dt,
                            yd0=np.zeros(self.n_dims))

    def _vec(self, v, name):
        a = np.asarray(v, dtype=float).reshape(-1)
        if a.shape != (self.n_dims,) or not np.isfinite(a).all():
            raise InputError(f"{name} must be {self.n_dims} finite numbers; got {v!r}")
        return a

    def _solve(self, t, y0, goal, yd0, tau):
        """Exact solution of tau^2 y'' + alpha tau y' + alpha beta (y - g) = f(x(t)) on times ``t``."""
        a, b = self.alpha, self.beta
        # homogeneous part from (y0 - g, yd0): roots of tau^2 s^2 + a tau s + a b
        e0, v0 = y0 - goal, yd0
        # roots (-a tau +- sqrt(a tau^2 (a - 4 b))) / (2 tau^2): decide "double root" on the
        # discriminant itself (np.roots splits a double root by ~1e-8, ruinous here)
        r = (-a + np.array([-1, 1]) * np.sqrt(complex(a * (a - 4 * b)))) / (2 * tau)
        if abs(a - 4 * b) <= 1e-12 * a:
            s = -a / (2 * tau)
            yh = (e0 + (v0 - s * e0) * t[:, None]) * np.exp(s * t)[:, None]
        else:
            c2 = (v0 - r[0] * e0) / (r[1] - r[0])
            c1 = e0 - c2
            yh = (c1 * np.exp(np.outer(t, [r[0]]))[:, :1] + c2 * np.exp(np.outer(t, [r[1]]))[:, :1]).real
        # forced part from rest, exact for the input interpolated linearly between the
        # points of a uniform grid fine enough for the basis functions: the first-order
        # hold written causally (x_{k+1} = Phi x_k + G0 u_k + G1 (u_{k+1} - u_k)), so the
        # filters start exactly at rest; then sampled at t
        n = max(int(np.ceil(t[-1] / (tau / 2000))), 2)
        grid = np.linspace(0.0, t[-1], n + 1)
        h = grid[1] - grid[0]
        f = self.forcing(self.phase(grid, tau), y0, goal)
        df = np.diff(f, axis=0, append=f[-1:])
        pos, vel = (signal.lfilter(b0, den, f, axis=0) + signal.lfilter(b1, den, df, axis=0)
                    for (b0, b1), den in _foh_filters(float(tau), a, b, float(h)))
        # cubic Hermite between grid points (positions and velocities both exact there)
        yfo = pos if np.array_equal(grid, t) else CubicHermiteSpline(grid, pos, vel, axis=0)(t)
        return goal + yh + yfo


@lru_cache(maxsize=64)
def _foh_filters(tau, alpha, beta, h):
    """Discrete filters of tau^2 y'' + alpha tau y' + alpha beta y = u for a piecewise-linear u,
    from rest: for the position and for the velocity, ``((b0, b1), a)`` such that
    ``out = lfilter(b0, a, u) + lfilter(b1, a, diff(u))``."""
    A = np.array([[0.0, 1.0], [-alpha * beta / tau ** 2, -alpha / tau]])
    B = np.array([0.0, 1.0 / tau ** 2])
    M = np.zeros((4, 4))
    M[:2, :2] = A
    M[:2, 2] = B
    M[2, 3] = 1.0 / h
    E = expm(M * h)
    Phi, G0, G1 = E[:2, :2], E[:2, 2], E[:2, 3]
    filters = []
    for C in (np.array([[1.0, 0.0]]), np.array([[0.0, 1.0]])):
        nums = []
        for G in (G0, G1):
            num, den = signal.ss2tf(Phi, G[:, None], C, np.zeros((1, 1)))
            nums.append(np.ravel(num))
        filters.append((tuple(nums), np.ravel(den)))
    return filters


class DMPSequence:
    """DMP segments run one after another, each starting where the previous ended.

    Parameters
    ----------
    segments : sequence of DMP
        At least one, fitted, all of the same dimension.

    Examples
    --------
    One learned stroke played out and back (time continues across segments):

    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.motion import DMP, DMPSequence
    >>> t = np.linspace(0.0, 1.0, 200)
    >>> stroke = DMP(1, n_basis=30).fit(t, 10 * t**3 - 15 * t**4 + 6 * t**5)
    >>> t_all, y_all = DMPSequence([stroke, stroke]).rollout(goals=[[1.0], [0.0]])
    >>> float(t_all[-1]), rounded(y_all[[0, 199, -1], 0], 3)
    (2.0, array([0., 1., 0.]))
    """

    def __init__(self, segments):
        segments = list(segments)
        if not segments or len({s.n_dims for s in segments}) != 1:
            raise InputError("DMPSequence needs at least one DMP, all with the same n_dims")
        for s in segments:
            s._need_fit()
        self.segments = segments

    def rollout(self, y0=None, goals=None, durations=None, dt=None, difference=False):
        """Chain the segments: ``(t, y)``, times (T,) s continuing across segments, positions (T, n_dims).

        Each joint between two segments appears once; each segment starts at rest.

        Parameters
        ----------
        y0 : array_like, shape (n_dims,), optional
            Start of the first segment; its demonstration's start by default.
        goals, durations : sequence, optional
            One entry per segment: a goal (n_dims,) and a duration (s), or None for the segment's
            demonstrated goal (with ``difference``, its displacement) and duration.
        dt : float, optional
            Output sampling step, s.
        difference : bool
            Play segments without a goal as difference-based DMPs (eq 5.7).

        Examples
        --------
        Two difference-based strokes add up their displacements (0 -> 1 -> 2):

        >>> import numpy as np
        >>> from labkit import rounded
        >>> from labkit.motion import DMP, DMPSequence
        >>> t = np.linspace(0.0, 1.0, 200)
        >>> stroke = DMP(1, n_basis=30).fit(t, 10 * t**3 - 15 * t**4 + 6 * t**5)
        >>> t_all, y_all = DMPSequence([stroke, stroke]).rollout(difference=True)
        >>> rounded(y_all[[0, 199, -1], 0], 3)
        array([0., 1., 2.])
        """
        k = len(self.segments)
        goals = [None] * k if goals is None else list(goals)
        durations = [None] * k if durations is None else list(durations)
        if len(goals) != k or len(durations) != k:
            raise InputError(f"give one goal and one duration (or None) for each of the {k} segments")
        ts, ys, t0 = [], [], 0.0
        cur = self.segments[0].y0_demo if y0 is None else np.asarray(y0, dtype=float)
        for seg, g, d in zip(self.segments, goals, durations):
            if difference and g is None:
                t, y = seg.rollout_difference(cur, duration=d, dt=dt)
            else:
                t, y = seg.rollout(y0=cur, goal=g, duration=d, dt=dt, yd0=np.zeros(seg.n_dims))
            keep = slice(1, None) if ts else slice(None)
            ts.append(t[keep] + t0)
            ys.append(y[keep])
            t0 += t[-1]
            cur = y[-1]
        return np.concatenate(ts), np.concatenate(ys)
