"""Cartesian impedance control of the Panda with labkit's Jacobian and a diagonal-inertia model.

Controller ([PandaHandover] eqs 2.1 / 6.1-6.3)::

    tau = J^T (-K x~ - B J q') + C(q, q') q'
    K = diag(K_t, K_r),  B = diag(B_t, B_r)

with ``x~ = (p - p_d, rotvec(R R_d^T))`` the position (m) and orientation (rad)
error in the base frame and ``J`` labkit's geometric Jacobian (6, 7) at the flange
(or the tool, when the chain has one).

Dynamic model — a teaching model, *not* the identified Panda dynamics: the
joint-space inertia is a constant diagonal ``M = diag(PANDA_INERTIA)``
(rough magnitudes of the diagonal of the real M(q) near the ready pose,
kg·m^2), so ``C = 0``; gravity is taken as compensated by the robot (libfranka
adds it, [PandaHandover] §3.2 after eq 3.6), so ``G = 0`` too; a small joint damping
(``joint_damping``, N·m·s/rad) stands in for the friction the real arm has and
damps the 7-DOF arm's null-space self-motion, which the 6-D task gains do not see.

Integrator: semi-implicit (symplectic) Euler at a fixed step, 1 kHz by default.
"""

import math

import numpy as np

from labkit._checks import finite, gains, positive, step_size
from labkit.errors import ConvergenceError, InputError
from labkit.kinematics.rotations import rotvec_from_matrix
from labkit.motion.arm_dynamics import B_R, B_T, K_R, K_T, ArmResult
from labkit.robots import panda

__all__ = ["PANDA_INERTIA", "PandaImpedance", "simulate_panda", "orientation_error"]

#: diagonal joint-space inertia of the teaching model, kg·m^2 (joint 1 ... 7)
PANDA_INERTIA = (0.9, 0.9, 0.6, 0.6, 0.15, 0.15, 0.05)


def orientation_error(R, R_d):
    """Rotation vector (3,) of ``R R_d^T`` in rad: the orientation part of x~ (world frame).

    Parameters
    ----------
    R : ndarray, shape (3, 3)
        Actual orientation (rotation matrix).
    R_d : ndarray, shape (3, 3)
        Desired orientation.

    Returns
    -------
    ndarray, shape (3,)
        Axis times angle (rad) of the rotation that takes ``R_d`` to ``R``.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics import rotx, rotz
    >>> from labkit.motion import orientation_error
    >>> rounded(orientation_error(rotz(0.3), np.eye(3)), 4)
    array([0. , 0. , 0.3])

    A 0.2 rad turn about the desired frame's own x axis comes out in the world frame:

    >>> e = orientation_error(rotz(0.1) @ rotx(0.2), rotz(0.1))
    >>> bool(np.allclose(e, 0.2 * np.array([np.cos(0.1), np.sin(0.1), 0.0])))
    True
    """
    E = R @ R_d.T
    (e00, e01, e02), (e10, e11, e12), (e20, e21, e22) = E.tolist()
    w0, w1, w2 = e21 - e12, e02 - e20, e10 - e01
    s = 0.5 * math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    c = 0.5 * (e00 + e11 + e22 - 1.0)
    if c < -0.99:  # near 180 degrees the skew part loses the axis: use the general routine
        return rotvec_from_matrix(E[None])[0]
    angle = math.atan2(s, c)
    k = 0.5 if s < 1e-12 else angle / (2.0 * s)
    return np.array([k * w0, k * w1, k * w2])


class _FastKinematics:
    """Tool pose and geometric Jacobian of one configuration of an all-revolute MDH chain, in plain
    floats (a 7-joint step costs ~15 us against ~60 us for the batched numpy routines; the
    simulation calls it 1000 times per simulated second). Checked against ``Chain.jacob0`` in the tests.
    """

    def __init__(self, robot):
        self.ok = robot._mdh and bool(robot._rev.all())
        c = robot._const
        self.links = [(float(c["a"][j]), float(robot._ca[j]), float(robot._sa[j]), float(c["d"][j]),
                       float(c["offset"][j])) for j in range(robot.n)]
        self.base = robot.base
        self.tool = robot.tool
        self.has_tool = not np.array_equal(robot.tool, np.eye(4))
        self.robot = robot

    def __call__(self, q):
        if not self.ok:
            J, T = self.robot._jacob0_and_pose(q[None])
            return J[0], T[0]
        B = self.base
        x0, x1, x2 = B[0, 0], B[1, 0], B[2, 0]
        y0, y1, y2 = B[0, 1], B[1, 1], B[2, 1]
        z0, z1, z2 = B[0, 2], B[1, 2], B[2, 2]
        p0, p1, p2 = B[0, 3], B[1, 3], B[2, 3]
        cols = []
        cos, sin = math.cos, math.sin
        for (a, ca, sa, d, off), qj in zip(self.links, q.tolist()):
            if a:
                p0, p1, p2 = p0 + a * x0, p1 + a * x1, p2 + a * x2
            if sa:
                y0, y1, y2, z0, z1, z2 = (ca * y0 + sa * z0, ca * y1 + sa * z1, ca * y2 + sa * z2,
                                          ca * z0 - sa * y0, ca * z1 - sa * y1, ca * z2 - sa * y2)
            elif ca < 0:
                y0, y1, y2, z0, z1, z2 = -y0, -y1, -y2, -z0, -z1, -z2
            th = qj + off
            cj, sj = cos(th), sin(th)
            x0, x1, x2, y0, y1, y2 = (cj * x0 + sj * y0, cj * x1 + sj * y1, cj * x2 + sj * y2,
                                      cj * y0 - sj * x0, cj * y1 - sj * x1, cj * y2 - sj * x2)
            if d:
                p0, p1, p2 = p0 + d * z0, p1 + d * z1, p2 + d * z2
            cols.append((z0, z1, z2, p0, p1, p2))
        T = np.array([[x0, y0, z0, p0], [x1, y1, z1, p1], [x2, y2, z2, p2], [0.0, 0.0, 0.0, 1.0]])
        if self.has_tool:
            T = T @ self.tool
        e0, e1, e2 = T[0, 3], T[1, 3], T[2, 3]
        J = np.array([(a1 * (e2 - o2) - a2 * (e1 - o1), a2 * (e0 - o0) - a0 * (e2 - o2),
                       a0 * (e1 - o1) - a1 * (e0 - o0), a0, a1, a2)
                      for a0, a1, a2, o0, o1, o2 in cols]).T
        return J, T


def _diag6(K, name, unit):
    """(6,) or (6, 6) gains -> (6, 6); a pair (translational, rotational) expands to the 6 entries."""
    a = np.asarray(K, dtype=float)
    if a.shape == (2,):
        a = np.repeat(a, 3)
    return gains(a, 6, name, unit)


class PandaImpedance:
    """The Panda under Cartesian impedance control, stepped one fixed step at a time.

    Parameters
    ----------
    robot : Chain, optional
        Kinematic model; ``labkit.robots.panda()`` by default.
    q0 : array_like (7,), optional
        Initial joint angles (rad); the robot's ``qr`` by default.
    inertia : array_like (7,)
        Diagonal joint inertia (kg·m^2) of the teaching model.
    joint_damping : float
        Joint viscous damping (N·m·s/rad) standing in for friction / null-space damping.
    dt : float
        Fixed step, s.

    Raises
    ------
    InputError
        ``q0`` or ``inertia`` has the wrong length or holds NaN/inf, an inertia
        is not positive, or ``joint_damping`` is negative.

    Examples
    --------
    Half a second of control towards a pose 5 cm to the side of the ready pose,
    one 1 ms step at a time (diagonal gains as (6,) arrays, [PandaHandover]'s values):

    >>> import numpy as np
    >>> from labkit.kinematics import transl
    >>> from labkit.motion import PandaImpedance
    >>> sim = PandaImpedance()
    >>> T_d = transl(0.0, 0.05, 0.0) @ sim.pose()
    >>> K = np.array([525.0] * 3 + [52.5] * 3)                 # N/m, N·m/rad
    >>> B = np.array([35.0] * 3 + [11.0] * 3)                  # N·s/m, N·m·s/rad
    >>> for _ in range(500):
    ...     x, wrench, tau = sim.step(T_d[:3, 3], T_d[:3, :3], K, B)
    >>> bool(np.linalg.norm(sim.pose()[:3, 3] - T_d[:3, 3]) < 1e-3), wrench.shape, tau.shape
    (True, (6,), (7,))
    """

    def __init__(self, robot=None, q0=None, inertia=PANDA_INERTIA, joint_damping=2.0, dt=1e-3):
        if robot is None:
            robot = panda()
        self.robot = robot
        self.dt = step_size(dt)
        inertia = finite(inertia, "inertia", (robot.n,))
        if np.any(inertia <= 0):
            raise InputError(f"inertia must be positive kg·m^2 for every joint; got {inertia}")
        self.inv_inertia = 1.0 / inertia
        self.joint_damping = positive(joint_damping, "joint_damping", "N·m·s/rad", allow_zero=True)
        self.q = finite(robot.qr if q0 is None else q0, "q0", (robot.n,)).copy()
        self.qd = np.zeros(robot.n)
        self.t = 0.0
        self._kin = _FastKinematics(robot)
        self._n = 0

    def pose(self):
        """Current tool pose (4, 4), world from tool (positions in m)."""
        return self.robot.fkine(self.q)

    def step(self, p_d, R_d, K, B, f_ext=None):
        """One step towards the pose (p_d (3,) m, R_d (3, 3)): returns ``x`` (3,) m before it, ``wrench`` (6,) and
        ``tau`` (7,).

        ``K`` (N/m, then N·m/rad) and ``B`` (N·s/m, N·m·s/rad) are (6, 6) or diagonals (6,), of one shape;
        ``f_ext`` (3,) N acts on the tool point (e.g. a held object's weight). ``wrench`` is
        ``-K x~ - B J q'`` (N, N·m), ``tau`` its ``J^T wrench`` minus the joint damping (N·m). Joint rates
        that blow up (checked every 100 steps: gains too high for ``dt``) raise
        :class:`~labkit.errors.ConvergenceError`.
        """
        J, T = self._kin(self.q)
        err = np.concatenate([T[:3, 3] - p_d, orientation_error(T[:3, :3], R_d)])
        Jqd = J @ self.qd
        if K.ndim == 1:   # diagonal gains as vectors: cheaper than 6x6 products
            wrench = -K * err - B * Jqd
        else:
            wrench = -K @ err - B @ Jqd
        tau = J.T @ wrench - self.joint_damping * self.qd      # C = 0 and G = 0 in this model
        if f_ext is not None:
            tau = tau + J[:3].T @ f_ext
        self.qd = self.qd + self.dt * self.inv_inertia * tau
        self.q = self.q + self.dt * self.qd
        self.t += self.dt
        self._n += 1
        if self._n % 100 == 0 and not (np.abs(self.qd).max() < 1e3):
            raise ConvergenceError(f"the Panda simulation diverged at t = {self.t:.3f} s; lower the gains or dt")
        return T[:3, 3].copy(), wrench, tau


def simulate_panda(T_d, q0=None, K=(K_T, K_R), B=(B_T, B_R), duration=2.0, dt=1e-3, robot=None,
                   inertia=PANDA_INERTIA, joint_damping=2.0):
    """Drive the Panda to the pose ``T_d`` (4, 4) under eq 6.1 impedance control.

    Parameters
    ----------
    T_d : array_like (4, 4) or (T, 4, 4)
        Target pose, constant or one per step (``T = round(duration/dt) + 1``).
    q0 : array_like (7,), optional
        Initial joints (rad), the ready pose by default.
    K, B : pair, (6,) or (6, 6)
        Stiffness (N/m, N·m/rad) and damping (N·s/m, N·m·s/rad); a pair means
        (translational, rotational). [PandaHandover]'s 525 / 52.5 and 35 / 11 by default.
    duration, dt : float
        Simulated time and fixed step (s).
    robot : Chain, optional
        Kinematic model; ``labkit.robots.panda()`` by default.
    inertia : array_like (7,)
        Diagonal joint inertia of the teaching model, kg·m^2.
    joint_damping : float
        Joint viscous damping, N·m·s/rad.

    Returns
    -------
    ArmResult
        ``x`` and ``x_d`` are tool positions (T, 3); ``force`` the commanded wrench (T, 6).

    Raises
    ------
    InputError
        ``T_d`` or a gain has the wrong shape or holds NaN/inf, or a time is not positive.
    ConvergenceError
        The simulation diverged (gains too high for ``dt``).

    Examples
    --------
    A 5 cm move sideways from the ready pose, with [PandaHandover]'s gains:

    >>> import numpy as np
    >>> from labkit.kinematics import transl
    >>> from labkit.motion import simulate_panda
    >>> from labkit.robots import panda
    >>> robot = panda()
    >>> T_d = transl(0.0, 0.05, 0.0) @ robot.fkine(robot.qr)
    >>> run = simulate_panda(T_d, duration=1.0)
    >>> run.q.shape, run.force.shape
    ((1001, 7), (1001, 6))
    >>> bool(np.linalg.norm(run.x[-1] - T_d[:3, 3]) < 1e-3)        # within 1 mm after 1 s
    True
    """
    duration = positive(duration, "duration", "s")
    dt = step_size(dt, duration)
    n = int(round(duration / dt))
    Td = finite(T_d, "T_d")
    if Td.shape == (4, 4):
        Td = np.broadcast_to(Td, (n + 1, 4, 4))
    elif Td.shape != (n + 1, 4, 4):
        raise InputError(f"T_d must be one pose (4, 4) or one per step ({n + 1}, 4, 4); got {Td.shape}")
    Kf, Bf = _diag6(K, "K", "N/m and N·m/rad"), _diag6(B, "B", "N·s/m and N·m·s/rad")
    if np.count_nonzero(Kf - np.diag(np.diag(Kf))) == 0 and np.count_nonzero(Bf - np.diag(np.diag(Bf))) == 0:
        Kf, Bf = np.diag(Kf).copy(), np.diag(Bf).copy()
    sim = PandaImpedance(robot=robot, q0=q0, inertia=inertia, joint_damping=joint_damping, dt=dt)
    nq = sim.robot.n
    Q, QD, TAU = np.empty((n + 1, nq)), np.empty((n + 1, nq)), np.empty((n + 1, nq))
    X, F = np.empty((n + 1, 3)), np.empty((n + 1, 6))
    P_d, R_d = np.ascontiguousarray(Td[:, :3, 3]), np.ascontiguousarray(Td[:, :3, :3])
    for i in range(n + 1):
        Q[i], QD[i] = sim.q, sim.qd
        X[i], F[i], TAU[i] = sim.step(P_d[i], R_d[i], Kf, Bf)
    return ArmResult(np.arange(n + 1) * dt, Q, QD, X, np.array(Td[:, :3, 3]), F, TAU)
