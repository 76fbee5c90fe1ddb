"""A planar two-link arm with its full rigid-body dynamics under Cartesian impedance control.

Dynamics ([PandaHandover] eq 3.6, without friction)::

    M(q) q'' + C(q, q') q' + G(q) = tau

Controller ([PandaHandover] eqs 2.1 / 6.1, plus gravity compensation)::

    tau = J^T (-K x~ - B J q') + C(q, q') q' + G(q)

with x~ = x - x_d the end-effector position error (m) in the plane, K (N/m) and
B (N·s/m) 2x2 gains. The arm moves in a vertical plane: joint 1 at the
origin, angles from the +x axis, gravity along -y.

Link model (documented choice): each link is a uniform rod (centre of mass at
half its length, inertia m l^2 / 12 about it), or with ``model="point"`` a
point mass at its tip. ``C`` is built from the Christoffel symbols, so
``M' - 2C`` is skew-symmetric (the property the passivity argument needs).

Integrator: semi-implicit (symplectic) Euler at a fixed step (1 kHz by default):
``q'_{k+1} = q'_k + dt q''_k``, ``q_{k+1} = q_k + dt q'_{k+1}``.

Passivity. Without the C q' feed-forward (``coriolis=False``) the closed loop is
``M q'' + C q' = J^T(-K x~ - B x')`` and the energy ``E = 1/2 q'^T M q' + 1/2 x~^T K x~``
has ``E' = -x'^T B x' <= 0`` because ``q'^T (M' - 2C) q' = 0``. With eq 6.1's
``+C q'`` the loop becomes ``M q'' = J^T(...)`` and ``E' = -x'^T B x' + q'^T C q'``:
no longer sign-definite, though at the speeds of a handover the extra term is small.
"""

import math
from collections import namedtuple

import numpy as np

from labkit._checks import finite, gains, positive, step_size
from labkit.errors import ConvergenceError, InputError

__all__ = ["TwoLinkArm", "ArmResult", "simulate_two_link", "K_T", "K_R", "B_T", "B_R"]

#: [PandaHandover] §3.3 / §5.4.4 impedance gains: translational stiffness (N/m) and damping (N·s/m),
#: rotational stiffness (N·m/rad) and damping (N·m·s/rad; the thesis prints "N/m" and "N·s/m")
K_T, K_R, B_T, B_R = 525.0, 52.5, 35.0, 11.0

ArmResult = namedtuple("ArmResult", "t q qd x x_d force tau")
ArmResult.__doc__ = """A run of an arm simulation (:func:`simulate_two_link`, :func:`~labkit.motion.simulate_panda`).

A named tuple: unpack it or use the fields by name. ``T`` samples, ``n`` joints,
``d`` task dimensions (2 for the planar arm, 3 for the Panda's tool position).

Parameters
----------
t : ndarray, shape (T,)
    Sample times, s.
q, qd : ndarray, shape (T, n)
    Joint angles (rad) and rates (rad/s).
x, x_d : ndarray, shape (T, d)
    Actual and desired end-effector position, m.
force : ndarray, shape (T, d) or (T, 6)
    Commanded Cartesian force ``-K x~ - B x'`` (N); for the Panda the wrench (N and N·m).
tau : ndarray, shape (T, n)
    Joint torques, N·m.

Examples
--------
>>> from labkit.motion import TwoLinkArm, simulate_two_link
>>> run = simulate_two_link(TwoLinkArm(), q0=[0.3, 0.6], x_d=[0.5, 0.2], duration=1.0)
>>> run._fields
('t', 'q', 'qd', 'x', 'x_d', 'force', 'tau')
>>> run.t.shape, run.q.shape, run.x.shape
((1001,), (1001, 2), (1001, 2))
"""


class TwoLinkArm:
    """Planar 2R arm in a vertical plane.

    Parameters
    ----------
    l1, l2 : float
        Link lengths, m.
    m1, m2 : float
        Link masses, kg.
    model : {"rods", "point"}
        Uniform rods, or point masses at the link tips.
    g : float
        Gravity, m/s^2 (acts along -y; 0 for a horizontal plane).

    Raises
    ------
    InputError
        A length or mass is not positive, ``g`` is negative, or ``model`` is unknown.

    Examples
    --------
    The tip position, and the property the passivity argument needs:
    ``M' - 2C`` is skew-symmetric:

    >>> import numpy as np
    >>> from labkit.motion import TwoLinkArm
    >>> arm = TwoLinkArm(l1=0.4, l2=0.3, m1=2.0, m2=1.5)
    >>> q, qd = np.array([0.3, 0.6]), np.array([0.5, -0.2])            # rad, rad/s
    >>> np.round(arm.fkine(q), 4)                                       # m
    array([0.5686, 0.3532])
    >>> S = arm.Mdot(q, qd) - 2 * arm.C(q, qd)
    >>> bool(np.allclose(S, -S.T))
    True
    """

    def __init__(self, l1=0.4, l2=0.3, m1=2.0, m2=1.5, model="rods", g=9.81):
        self.l1, self.l2 = positive(l1, "l1", "m"), positive(l2, "l2", "m")
        self.m1, self.m2 = positive(m1, "m1", "kg"), positive(m2, "m2", "kg")
        self.g = positive(g, "g", "m/s^2", allow_zero=True)
        if model == "rods":
            self.lc1, self.lc2 = self.l1 / 2, self.l2 / 2
            self.I1, self.I2 = self.m1 * self.l1 ** 2 / 12, self.m2 * self.l2 ** 2 / 12
        elif model == "point":
            self.lc1, self.lc2, self.I1, self.I2 = self.l1, self.l2, 0.0, 0.0
        else:
            raise InputError(f"model must be 'rods' or 'point'; got {model!r}")
        self.model = model
        m1, m2, l1, lc1, lc2 = self.m1, self.m2, self.l1, self.lc1, self.lc2
        # M = [[a + 2 c cos q2, b + c cos q2], [b + c cos q2, b]]
        self._a = self.I1 + self.I2 + m1 * lc1 ** 2 + m2 * (l1 ** 2 + lc2 ** 2)
        self._b = self.I2 + m2 * lc2 ** 2
        self._c = m2 * l1 * lc2
        self._g1 = (m1 * lc1 + m2 * l1) * self.g
        self._g2 = m2 * lc2 * self.g

    def __repr__(self):
        return (f"TwoLinkArm(l1={self.l1}, l2={self.l2}, m1={self.m1}, m2={self.m2}, "
                f"model={self.model!r}, g={self.g})")

    def M(self, q):
        """Inertia matrix M(q) (2, 2), kg·m^2, symmetric positive definite, for joint angles (2,) rad.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.motion import TwoLinkArm
        >>> np.round(TwoLinkArm().M([0.3, 0.6]), 4)
        array([[0.5402, 0.1193],
               [0.1193, 0.045 ]])
        """
        c2 = np.cos(q[1])
        m12 = self._b + self._c * c2
        return np.array([[self._a + 2 * self._c * c2, m12], [m12, self._b]])

    def C(self, q, qd):
        """Coriolis/centrifugal matrix C(q, q') (2, 2) from Christoffel symbols: ``C q'`` is the torque, N·m."""
        h = -self._c * np.sin(q[1])
        return np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])

    def Mdot(self, q, qd):
        """dM/dt (2, 2), kg·m^2/s, along the motion (q rad, q' rad/s)."""
        h = -self._c * np.sin(q[1]) * qd[1]
        return np.array([[2 * h, h], [h, 0.0]])

    def G(self, q):
        """Gravity torque G(q) (2,) N·m: what gravity compensation must supply.

        Examples
        --------
        Arm stretched out horizontally: the shoulder holds both rods' weight at their centres:

        >>> from labkit.motion import TwoLinkArm
        >>> G = TwoLinkArm().G([0.0, 0.0])                                  # N·m
        >>> print(f"{G[0]:.3f} {(2.0 * 0.2 + 1.5 * 0.55) * 9.81:.3f}")    # m1 g l1/2 + m2 g (l1 + l2/2)
        12.017 12.017
        """
        c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
        return np.array([self._g1 * c1 + self._g2 * c12, self._g2 * c12])

    def fkine(self, q):
        """Tip position (x, y) (2,) or (N, 2) m for joint angles (2,) or (N, 2) rad (from +x; joint 2 relative to
        link 1).

        Examples
        --------
        >>> import numpy as np
        >>> from labkit import rounded
        >>> from labkit.motion import TwoLinkArm
        >>> rounded(TwoLinkArm(l1=0.4, l2=0.3).fkine([[0.0, 0.0], [0.0, np.pi / 2]]), 3)
        array([[0.7, 0. ],
               [0.4, 0.3]])
        """
        q = np.asarray(q, dtype=float)
        a, b = q[..., 0], q[..., 0] + q[..., 1]
        return np.stack([self.l1 * np.cos(a) + self.l2 * np.cos(b),
                         self.l1 * np.sin(a) + self.l2 * np.sin(b)], axis=-1)

    def jacob0(self, q):
        """Translational Jacobian dx/dq (2, 2): tip velocity (m/s) per joint rate (rad/s).

        Examples
        --------
        Against a finite difference of :meth:`fkine`:

        >>> import numpy as np
        >>> from labkit.motion import TwoLinkArm
        >>> arm, q, h = TwoLinkArm(), np.array([0.3, 0.6]), 1e-7
        >>> fd = np.column_stack([(arm.fkine(q + h * e) - arm.fkine(q)) / h for e in np.eye(2)])
        >>> bool(np.allclose(arm.jacob0(q), fd, atol=1e-6))
        True
        """
        s1, c1 = np.sin(q[0]), np.cos(q[0])
        s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
        return np.array([[-self.l1 * s1 - self.l2 * s12, -self.l2 * s12],
                         [self.l1 * c1 + self.l2 * c12, self.l2 * c12]])

    def kinetic_energy(self, q, qd):
        """Kinetic energy ``1/2 q'^T M(q) q'``, J."""
        qd = np.asarray(qd, dtype=float)
        return 0.5 * qd @ self.M(q) @ qd


def _target(x_d, n_steps, dim):
    """x_d as a constant (dim,) or a per-step (n_steps + 1, dim) array -> (n_steps + 1, dim)."""
    a = finite(x_d, "x_d")
    if a.shape == (dim,):
        return np.broadcast_to(a, (n_steps + 1, dim))
    if a.shape == (n_steps + 1, dim):
        return a
    raise InputError(f"x_d must be one target ({dim},) or one per step ({n_steps + 1}, {dim}); got {a.shape}")


#: joint rate (rad/s) past which :func:`simulate_two_link` calls a run diverged (with |q| > 1000 rad)
MAX_RATE = 1e6


def simulate_two_link(arm, q0, x_d, K=K_T, B=B_T, duration=2.0, dt=1e-3, qd0=None,
                      coriolis=True, gravity_comp=True, f_ext=None):
    """Cartesian impedance control of a :class:`TwoLinkArm` ([PandaHandover] eq 6.1 + gravity compensation).

    Parameters
    ----------
    arm : TwoLinkArm
        The arm's geometry and masses.
    q0 : array_like (2,)
        Initial joint angles, rad.
    x_d : array_like (2,) or (T, 2)
        Target position (m), constant or one per step (``T = round(duration/dt) + 1``).
    K, B : float, (2,) or (2, 2)
        Cartesian stiffness (N/m) and damping (N·s/m); [PandaHandover]'s K_t = 525, B_t = 35 by default.
    duration, dt : float
        Simulated time and fixed step (s).
    qd0 : array_like (2,), optional
        Initial joint rates (rad/s), zero by default.
    coriolis : bool
        Add eq 6.1's ``C(q, q') q'`` feed-forward (True) or leave it out (the textbook passive form).
    gravity_comp : bool
        Add ``G(q)`` to the torque.
    f_ext : array_like (2,), optional
        A constant external force on the end-effector, N.

    Returns
    -------
    ArmResult
        ``T = round(duration/dt) + 1`` samples; ``x``, ``x_d`` and ``force`` are (T, 2).

    Raises
    ------
    InputError
        ``arm`` is not a :class:`TwoLinkArm`, or an argument has the wrong shape or range.
    ConvergenceError
        The simulation diverged (gains too high for ``dt``).

    Examples
    --------
    The arm settles on its target; a constant 5 N push down makes it sag by
    f / K_t = 5 / 525 m, about 9.5 mm (a spring of 525 N/m):

    >>> import numpy as np
    >>> from labkit.motion import TwoLinkArm, simulate_two_link
    >>> arm = TwoLinkArm()
    >>> run = simulate_two_link(arm, q0=[0.3, 0.6], x_d=[0.5, 0.2], duration=2.0)
    >>> np.round(run.x[-1], 4)                                          # m
    array([0.5, 0.2])
    >>> pushed = simulate_two_link(arm, q0=[0.3, 0.6], x_d=[0.5, 0.2], duration=3.0, f_ext=[0.0, -5.0])
    >>> print(f"{(0.2 - pushed.x[-1, 1]) * 1e3:.1f} mm")
    9.5 mm
    """
    if not isinstance(arm, TwoLinkArm):
        raise InputError(f"arm must be a TwoLinkArm; got {type(arm).__name__}")
    duration = positive(duration, "duration", "s")
    dt = step_size(dt, duration)
    n = int(round(duration / dt))
    q = finite(q0, "q0", (2,)).copy()
    qd = np.zeros(2) if qd0 is None else finite(qd0, "qd0", (2,)).copy()
    Kf, Bf = gains(K, 2, "K", "N/m"), gains(B, 2, "B", "N·s/m")
    X_d = _target(x_d, n, 2)
    fe = np.zeros(2) if f_ext is None else finite(f_ext, "f_ext", (2,))
    l1, l2 = arm.l1, arm.l2
    a_, b_, c_, g1, g2 = arm._a, arm._b, arm._c, arm._g1, arm._g2
    k00, k01, k10, k11 = Kf.ravel().tolist()
    d00, d01, d10, d11 = Bf.ravel().tolist()
    fe0, fe1 = fe.tolist()
    Q, QD, X = np.empty((n + 1, 2)), np.empty((n + 1, 2)), np.empty((n + 1, 2))
    F, TAU = np.empty((n + 1, 2)), np.empty((n + 1, 2))
    q1, q2 = q.tolist()
    w1, w2 = qd.tolist()
    xd_list = X_d.tolist()
    cos, sin = math.cos, math.sin  # scalar math: a 2-link step costs a few microseconds
    for i in range(n + 1):
        c1, s1, c12, s12, c2, s2 = cos(q1), sin(q1), cos(q1 + q2), sin(q1 + q2), cos(q2), sin(q2)
        x0, x1 = l1 * c1 + l2 * c12, l1 * s1 + l2 * s12
        j00, j01, j10, j11 = -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12
        v0, v1 = j00 * w1 + j01 * w2, j10 * w1 + j11 * w2
        e0, e1 = x0 - xd_list[i][0], x1 - xd_list[i][1]
        f0 = -(k00 * e0 + k01 * e1) - (d00 * v0 + d01 * v1)
        f1 = -(k10 * e0 + k11 * e1) - (d10 * v0 + d11 * v1)
        t1, t2 = j00 * f0 + j10 * f1, j01 * f0 + j11 * f1
        h = -c_ * s2
        cq1, cq2 = h * w2 * w1 + h * (w1 + w2) * w2, -h * w1 * w1       # C(q, q') q'
        gq1, gq2 = g1 * c1 + g2 * c12, g2 * c12
        if coriolis:
            t1, t2 = t1 + cq1, t2 + cq2
        if gravity_comp:
            t1, t2 = t1 + gq1, t2 + gq2
        Q[i] = q1, q2
        QD[i] = w1, w2
        X[i] = x0, x1
        F[i] = f0, f1
        TAU[i] = t1, t2
        if i == n:
            break
        r1 = t1 - cq1 - gq1 + j00 * fe0 + j10 * fe1
        r2 = t2 - cq2 - gq2 + j01 * fe0 + j11 * fe1
        m11, m12, m22 = a_ + 2 * c_ * c2, b_ + c_ * c2, b_
        det = m11 * m22 - m12 * m12
        a1, a2 = (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det
        w1, w2 = w1 + dt * a1, w2 + dt * a2
        q1, q2 = q1 + dt * w1, q2 + dt * w2
        # an arm that has turned a joint 1000 rad (160 turns) has diverged: the explicit step is unstable (K
        # too stiff for dt: sqrt(K / m) dt > 2); bounding q at 1e6 rad let such a run end at 85 000 rad unnoticed
        if not (abs(w1) < MAX_RATE and abs(w2) < MAX_RATE and abs(q1) < 1e3 and abs(q2) < 1e3):
            raise ConvergenceError(f"the simulation diverged at t = {(i + 1) * dt:.3f} s (joint rates "
                                   f"{w1:.3g}, {w2:.3g} rad/s); lower the gains or dt (sqrt(K/m) dt must stay below 2)")
    return ArmResult(np.arange(n + 1) * dt, Q, QD, X, np.array(X_d), F, TAU)
