"""The small parallel (five-bar) SCARA of [ParallelScara].

Geometry ([ParallelScara] Fig 2): motors O_L = (-e, 0) and O_R = (e, 0); proximal
arms of length l1 at angles phi_L, phi_R from the x axis put the elbows at
A_L = O_L + l1 (cos phi_L, sin phi_L) and A_R = O_R + l1 (cos phi_R, sin phi_R);
distal arms of length l2 meet at the tool centre point (TCP). All lengths in
metres, angles in radians, positions ``(..., 2)`` as (x, y).
"""

import numpy as np

from labkit._checks import as_point_batch, as_points
from labkit.errors import InputError, UnreachableError
from labkit.printing import rounded
from labkit.robots._analytic import Failures, limit_error, point_result, reach_error

__all__ = ["ParallelScara"]


def _angle_between(u, v):
    """Unsigned angle between 2-D vectors (..., 2), in [0, pi]."""
    cross = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    return np.abs(np.arctan2(cross, np.einsum("...i,...i->...", u, v)))


class ParallelScara:
    """[ParallelScara]'s parallel SCARA: closed-form IK (eq 1), FK by circle intersection, workspace.

    Parameters
    ----------
    l1, l2 : float
        Proximal and distal arm lengths, m (the paper's 75 and 95 mm).
    e : float
        Half the distance between the motor axes, m (22.5 mm).
    qlim : ((lo_L, hi_L), (lo_R, hi_R))
        Motor ranges, rad, that keep the proximal arms off the body ([ParallelScara] §2).
    min_distal_angle, min_elbow_angle : float
        Collision margins, rad: between the distal arms at the TCP, and between proximal and distal
        arm at each elbow.
    min_y : float
        The TCP stays in front of the motor axes (y > min_y, m). The motor ranges alone admit a small
        island below the axis line, around (0, -0.035) m, that Fig 3 does not show.

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.robots import ParallelScara
    >>> sc = ParallelScara()
    >>> phi = sc.ikine_geometric([0.0, 0.10])      # TCP (x, y) m -> motor angles (phi_L, phi_R) rad
    >>> rounded(phi, 4), rounded(sc.fkine(phi), 4)
    (array([2.4398, 0.7018]), array([0. , 0.1]))
    >>> sc.in_workspace([[0.0, 0.10], [0.0, -0.035]]).tolist()   # the island below the axes is refused
    [True, False]
    """

    def __init__(self, l1=0.075, l2=0.095, e=0.0225, qlim=((0.62, 3.87), (-0.73, 2.51)),
                 min_distal_angle=0.51, min_elbow_angle=0.37, min_y=0.0):
        for name, v in (("l1", l1), ("l2", l2), ("e", e)):
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a positive length in metres; got {v!r}")
        self.l1, self.l2, self.e = float(l1), float(l2), float(e)
        self.qlim = np.array(qlim, dtype=float).T  # (2, 2): row 0 low, row 1 high; columns L, R
        self.min_distal_angle = float(min_distal_angle)
        self.min_elbow_angle = float(min_elbow_angle)
        self.min_y = float(min_y)
        self.name = "parallel SCARA"
        self.n = 2
        #: all-zero motor angles, as every labkit robot has (outside the motor ranges: both arms along +x)
        self.qz = np.zeros(2)

    def __repr__(self):
        return f"ParallelScara(l1={self.l1}, l2={self.l2}, e={self.e})"

    @property
    def home_p(self):
        """The paper's initial TCP position (x = 0, y = 29.3 mm), metres; :attr:`qr` are its motor angles."""
        return np.array([0.0, 0.0293])

    @property
    def qr(self):
        """The ready pose: motor angles (2,) rad of :attr:`home_p`, eq 1's branch, no workspace check
        (NaN where a model with other lengths cannot reach the paper's home)."""
        return self.ikine_geometric(self.home_p, errors="mask", check_workspace=False)[0]

    # -- inverse kinematics ------------------------------------------------
    def _ik_raw(self, P, branch):
        x, y = P[..., 0], P[..., 1]
        l1, l2, e = self.l1, self.l2, self.e
        rR = np.hypot(x - e, y)
        rL = np.hypot(x + e, y)
        with np.errstate(invalid="ignore", divide="ignore"):
            cR = (rR ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rR)
            cL = (rL ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rL)
        sign = 1.0 if branch == "out" else -1.0
        phi_R = np.arctan2(y, x - e) - sign * np.arccos(np.clip(cR, -1, 1))
        phi_L = np.arctan2(y, x + e) + sign * np.arccos(np.clip(cL, -1, 1))
        return np.stack([phi_L, phi_R], axis=-1), rL, rR

    def ikine_point(self, p, branch="out", tol=1e-9):
        """:meth:`ikine_geometric`, every check on, as the :class:`~labkit.kinematics.IKResult` every model returns.

        ``success`` is verified: FK of the answer within ``tol`` m of the target, the angles inside the motor ranges.

        Examples
        --------
        >>> from labkit.robots import ParallelScara
        >>> res = ParallelScara().ikine_point([[0.0, 0.10], [0.0, 0.5]])
        >>> res.success.tolist(), res.reason[1][:40]
        ([True, False], 'parallel SCARA: target [0.0, 0.5] m is o')
        """
        if branch not in ("out", "in"):
            raise InputError(f"branch must be 'out' or 'in'; got {branch!r}")
        P, single = as_point_batch(p, "p", 2)
        phi, fails = self._solve(P, branch, check_workspace=True)
        return point_result(self, P, phi, fails, single, tol)

    def ikine_geometric(self, p, branch="out", errors="raise", check_workspace=True):
        """Motor angles (phi_L, phi_R) (..., 2) rad from +x that put the TCP at ``p`` (..., 2) m: eq 1.

        ``branch="out"`` is the paper's (elbows outside the TCP). ``errors`` as in
        :meth:`DesktopArm.ikine_geometric <labkit.robots.DesktopArm.ikine_geometric>`. Reach is always
        checked; ``check_workspace`` also refuses a motor range (:class:`~labkit.errors.JointLimitError`),
        a collision margin or the other working mode (:class:`~labkit.errors.UnreachableError`,
        :meth:`in_workspace`). Eq 1 prints "cos" in front of the fraction; it is arccos (law of
        cosines in the triangle O, A, TCP). Angles are wrapped by 2 pi into the motor ranges where a copy fits.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import ParallelScara
        >>> sc = ParallelScara()
        >>> np.round(sc.ikine_geometric([0.0, 0.10]), 4)       # symmetric target: phi_L = pi - phi_R
        array([2.4398, 0.7018])
        >>> sc.ikine_geometric([0.0, 0.5])
        Traceback (most recent call last):
        ...
        labkit.errors.UnreachableError: parallel SCARA: target [0.0, 0.5] m is out of reach: distance from the left motor axis 0.5005 m, reachable 0.0200 to 0.1700 m
        """
        if branch not in ("out", "in"):
            raise InputError(f"branch must be 'out' or 'in'; got {branch!r}")
        P = as_points(p, "p", 2, allow_empty=False)
        shape = P.shape[:-1]
        phi, fails = self._solve(P.reshape(-1, 2), branch, check_workspace)
        single = P.ndim == 1
        out = fails.finish(phi, single, errors)
        if single or len(shape) == 1:
            return out
        if errors == "mask":
            return out[0].reshape(shape + (2,)), out[1].reshape(shape)
        return out.reshape(shape + (2,))

    def _solve(self, Pf, branch, check_workspace):
        """Eq 1 for targets ``Pf`` (N, 2): the angles (N, 2), wrapped into the motor ranges where a copy
        fits, and the :class:`Failures` of the reach check (and, with ``check_workspace``, the workspace's)."""
        phi, rL, rR = self._ik_raw(Pf, branch)
        lo_r, hi_r = abs(self.l1 - self.l2), self.l1 + self.l2
        fails = Failures(len(Pf))
        for r, side in ((rL, "left"), (rR, "right")):
            bad = (r > hi_r + 1e-12) | (r < lo_r - 1e-12)
            fails.add(bad, lambda i, r=r, side=side: reach_error(
                self.name, Pf[i], r[i], lo_r, hi_r, f"distance from the {side} motor axis"))
        # wrap each angle by 2 pi into its motor range when one of the copies fits
        mid = self.qlim.mean(axis=0)
        phi = phi - 2 * np.pi * np.round((phi - mid) / (2 * np.pi))
        if check_workspace:
            self._check_ranges(phi, fails, 1e-12)
            self._check_margins(phi, Pf, self.arm_angles(phi), fails, 1e-12)
        return phi, fails

    def _check_ranges(self, phi, fails, tol):
        """Mark in ``fails`` the rows of ``phi`` (N, 2) outside a motor range (``tol`` rad of slack)."""
        for j in range(2):
            bad = (phi[:, j] < self.qlim[0, j] - tol) | (phi[:, j] > self.qlim[1, j] + tol)
            fails.add(bad, lambda i, j=j: limit_error(
                self.name, j, phi[i, j], self.qlim[0, j], self.qlim[1, j], unit="rad"))

    def _check_margins(self, phi, P, ang, fails, tol):
        """Mark in ``fails`` the rows whose arm angles ``ang`` (:meth:`arm_angles` of ``phi`` (N, 2)) break a
        collision margin (``tol`` rad of slack), or whose TCP ``P`` (N, 2) lies behind the motor axes or in
        the other working mode."""
        for key, limit, what in (("distal", self.min_distal_angle, "the distal arms would collide"),
                                 ("elbow_L", self.min_elbow_angle, "left arms would collide at the elbow"),
                                 ("elbow_R", self.min_elbow_angle, "right arms would collide at the elbow")):
            bad = ang[key] < limit - tol
            fails.add(bad, lambda i, key=key, limit=limit, what=what: _margin_error(
                self.name, P[i], what, ang[key][i], limit))
        fails.add(P[:, 1] <= self.min_y, lambda i: _margin_error(
            self.name, P[i], f"the TCP would be behind the motor axes (y <= {self.min_y} m: the body)", 0, 0))
        fails.add(self._tcp_side(phi, P) <= 0, lambda i: _margin_error(
            self.name, P[i], "the TCP would be on the base side of the elbows (other working mode)", 0, 0))

    # -- forward kinematics -----------------------------------------------
    def elbows(self, phi):
        """Elbow positions A_L, A_R (..., 2) m, ``O + l1 (cos phi, sin phi)``, for motor angles (..., 2).

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import ParallelScara
        >>> AL, AR = ParallelScara().elbows([np.pi / 2, np.pi / 2])          # both proximal arms straight up
        >>> np.round(AL, 4), np.round(AR, 4)
        (array([-0.0225,  0.075 ]), array([0.0225, 0.075 ]))
        """
        phi = as_points(phi, "phi", 2, allow_empty=False)
        c, s = np.cos(phi), np.sin(phi)
        AL = np.stack([-self.e + self.l1 * c[..., 0], self.l1 * s[..., 0]], axis=-1)
        AR = np.stack([self.e + self.l1 * c[..., 1], self.l1 * s[..., 1]], axis=-1)
        return AL, AR

    def fkine(self, phi):
        """TCP position (..., 2) m for motor angles (..., 2) rad: where the circles of radius l2 about the elbows meet.

        The meeting point away from the motors (left of A_L -> A_R) is the paper's working mode. Eqs 2-3
        agree with it when gamma_R is measured from the -x axis; their slips are in the names (phi_P means
        phi_R, "gamma_T, gamma_P" mean gamma_L, gamma_R). Elbows more than 2 l2 apart raise
        :class:`~labkit.errors.UnreachableError`.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit import rounded
        >>> from labkit.robots import ParallelScara
        >>> sc = ParallelScara()
        >>> rounded(sc.fkine(sc.qr), 4)                         # the paper's home, y = 29.3 mm
        array([0.    , 0.0293])
        >>> sc.fkine([np.pi, 0.0])                               # both arms folded outward
        Traceback (most recent call last):
        ...
        labkit.errors.UnreachableError: parallel SCARA: motor angles [3.14159..., 0.0] rad put the elbows 0.1950 m apart; ...
        """
        AL, AR = self.elbows(phi)
        d_vec = AR - AL
        d = np.linalg.norm(d_vec, axis=-1)
        h2 = self.l2 ** 2 - (d / 2) ** 2
        if (h2 < -1e-15).any() or (d < 1e-12).any():
            bad = np.nonzero(((h2 < -1e-15) | (d < 1e-12)).reshape(-1))[0]
            raise UnreachableError(
                f"{self.name}: motor angles {np.asarray(phi).reshape(-1, 2)[bad[0]].tolist()} rad put the elbows "
                f"{d.reshape(-1)[bad[0]]:.4f} m apart; the distal arms close only up to 2*l2 = {2 * self.l2:.4f} m "
                f"(and not at 0)", mask=(h2 < -1e-15) | (d < 1e-12))
        h = np.sqrt(np.maximum(h2, 0.0))
        n = np.stack([-d_vec[..., 1], d_vec[..., 0]], axis=-1) / d[..., None]
        return (AL + AR) / 2 + h[..., None] * n

    def _tcp_side(self, phi, P):
        AL, AR = self.elbows(phi)
        u, v = AR - AL, P - AL
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    def arm_angles(self, phi, p=None):
        """The angles the collision margins limit, rad in [0, pi]: ``distal``, ``elbow_L``, ``elbow_R``.

        ``distal`` lies between the distal arms at the TCP, ``elbow_*`` between proximal and distal arm.
        [ParallelScara] lists the limits with their operators lost in extraction; in the paper's branch
        they read ``pi - gamma_L - gamma_R >= 0.51``, ``gamma_R + phi_R >= 0.37`` and
        ``gamma_L + pi - phi_L >= 0.37`` (gamma as in eq 3). ``p``, the TCP, is computed by FK when None.

        Examples
        --------
        >>> from labkit.robots import ParallelScara
        >>> sc = ParallelScara()
        >>> ang = sc.arm_angles(sc.ikine_geometric([0.0, 0.10]))
        >>> {k: round(float(v), 3) for k, v in ang.items()}      # all clear of 0.51 and 0.37 rad
        {'distal': 1.994, 'elbow_L': 1.276, 'elbow_R': 1.276}
        """
        AL, AR = self.elbows(phi)
        if p is None:
            with np.errstate(invalid="ignore"):
                d = np.linalg.norm(AR - AL, axis=-1)
                h = np.sqrt(np.maximum(self.l2 ** 2 - (d / 2) ** 2, 0))
                n = np.stack([-(AR - AL)[..., 1], (AR - AL)[..., 0]], axis=-1) / np.maximum(d, 1e-300)[..., None]
                p = (AL + AR) / 2 + h[..., None] * n
        OL = np.array([-self.e, 0.0])
        OR = np.array([self.e, 0.0])
        return {
            "distal": _angle_between(AL - p, AR - p),
            "elbow_L": _angle_between(OL - AL, p - AL),
            "elbow_R": _angle_between(OR - AR, p - AR),
        }

    # -- workspace ------------------------------------------------------------
    def in_workspace(self, p, branch="out"):
        """Where :meth:`ikine_geometric` solves ``p`` (..., 2) m with every check: bool (...).

        Examples
        --------
        >>> from labkit.robots import ParallelScara
        >>> ParallelScara().in_workspace([[0.0, 0.10], [0.0, 0.5], [0.05, 0.12]]).tolist()
        [True, False, True]
        """
        _, ok = self.ikine_geometric(p, branch=branch, errors="mask")
        return ok

    def workspace_map(self, xlim=(-0.2, 0.2), ylim=(-0.05, 0.2), resolution=0.002, branch="out"):
        """:meth:`in_workspace` on a grid: ``X, Y, inside``, each (ny, nx), ``np.meshgrid`` order, metres.

        Examples
        --------
        >>> from labkit.robots import ParallelScara
        >>> X, Y, inside = ParallelScara().workspace_map(resolution=0.01)   # 1 cm grid
        >>> X.shape, int(inside.sum())       # e.g. plt.contourf(X, Y, inside)
        ((26, 41), 260)
        """
        if not resolution > 0:
            raise InputError(f"resolution must be a positive step in metres; got {resolution!r}")
        xs = np.arange(xlim[0], xlim[1] + resolution / 2, resolution)
        ys = np.arange(ylim[0], ylim[1] + resolution / 2, resolution)
        X, Y = np.meshgrid(xs, ys)
        inside = self.in_workspace(np.stack([X, Y], axis=-1), branch=branch)
        return X, Y, inside

    def sample_workspace(self, n, seed=None, branch="out"):
        """``n`` random TCP positions (n, 2) m passing :meth:`in_workspace` (rejection sampling).

        Examples
        --------
        >>> from labkit.robots import ParallelScara
        >>> sc = ParallelScara()
        >>> P = sc.sample_workspace(50, seed=0)
        >>> P.shape, bool(sc.in_workspace(P).all())
        ((50, 2), True)
        """
        rng = np.random.default_rng(seed)
        reach = self.l1 + self.l2
        out = np.empty((0, 2))
        tries = 0
        while len(out) < n:
            m = max(4 * (n - len(out)), 256)
            P = np.column_stack([rng.uniform(-reach, reach, m), rng.uniform(-0.02, reach, m)])
            hit = P[self.in_workspace(P, branch=branch)]
            tries = tries + 1 if len(hit) == 0 else 0
            if tries >= 20:
                raise UnreachableError(
                    f"{self.name}: no workspace found for branch {branch!r} with these ranges and margins "
                    f"(20 x {m} random points, none inside)")
            out = np.concatenate([out, hit])
        return out[:n]

    def jacob0(self, phi):
        """d(x, y)/d(phi_L, phi_R) (..., 2, 2) m/rad, by implicit differentiation of the loop closure.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import ParallelScara
        >>> sc = ParallelScara()
        >>> phi = sc.ikine_geometric([0.0, 0.10])
        >>> J = sc.jacob0(phi)
        >>> dp = sc.fkine(phi + [1e-6, 0.0]) - sc.fkine(phi)      # finite difference, left motor
        >>> np.round(J, 4), bool(np.allclose(dp / 1e-6, J[:, 0], atol=1e-5))
        (array([[-0.0427, -0.0427],
               [-0.0661,  0.0661]]), True)
        """
        AL, AR = self.elbows(phi)
        P = self.fkine(phi)
        phi = np.asarray(phi, dtype=float)
        # constraints |P - A_k|^2 = l2^2  ->  (P - A_k) . dP = (P - A_k) . dA_k/dphi_k dphi_k
        uL, uR = P - AL, P - AR
        dAL = self.l1 * np.stack([-np.sin(phi[..., 0]), np.cos(phi[..., 0])], axis=-1)
        dAR = self.l1 * np.stack([-np.sin(phi[..., 1]), np.cos(phi[..., 1])], axis=-1)
        A = np.stack([uL, uR], axis=-2)
        B = np.zeros(A.shape)
        B[..., 0, 0] = np.einsum("...i,...i->...", uL, dAL)
        B[..., 1, 1] = np.einsum("...i,...i->...", uR, dAR)
        return np.linalg.solve(A, B)

    #: its key in labkit.robots.MODELS, and the tool coordinates it moves in
    model_key = "parallel_scara"
    task_axes = ("x", "y")

    # -- what the robot runtime (labkit.hardware.Robot) needs ---------------------
    #: the motors the runtime drives (both joints are motors)
    motor_count = 2
    #: no floor to keep the tool above: the TCP moves in the table plane
    floor_z = None

    def joints_from_motors(self, qm):
        """Model joints (..., 2) from motor angles: the same (both joints are driven).

        Examples
        --------
        >>> from labkit.robots import ParallelScara
        >>> ParallelScara().joints_from_motors([2.44, 0.70]).tolist()
        [2.44, 0.7]
        """
        return np.asarray(qm, dtype=float)

    def motors_from_joints(self, q):
        """Motor angles (..., 2) from model joints: the same.

        Examples
        --------
        >>> from labkit.robots import ParallelScara
        >>> ParallelScara().motors_from_joints([2.44, 0.70]).tolist()
        [2.44, 0.7]
        """
        return np.asarray(q, dtype=float)

    def tool_position(self, q):
        """:meth:`fkine`: the TCP (..., 2) m.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import ParallelScara
        >>> sc = ParallelScara()
        >>> np.round(sc.tool_position(sc.ikine_geometric([0.03, 0.12])), 4)
        array([0.03, 0.12])
        """
        return self.fkine(q)

    def motor_ikine(self, p):
        """:meth:`ikine_geometric` of one target (2,) m with every workspace check.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import ParallelScara
        >>> np.round(ParallelScara().motor_ikine([0.0, 0.10]), 4)
        array([2.4398, 0.7018])
        """
        return self.ikine_geometric(p)

    def check_motors(self, qm):
        """Refuse motor angles (2,) rad the mechanism cannot take; return them as the model joints.

        Checked on the angles, without IK: :meth:`ikine_geometric`'s conditions (motor ranges, the arms
        closing, margins, in front of the axes, working mode).

        Examples
        --------
        >>> from labkit.robots import ParallelScara
        >>> ParallelScara().check_motors([0.0, 0.0])
        Traceback (most recent call last):
        ...
        labkit.errors.JointLimitError: parallel SCARA: target needs joint 1 = 0.0000 rad, outside its range [0.6200, 3.8700] rad
        """
        q = np.asarray(qm, dtype=float).reshape(2)
        Q, fails = q[None], Failures(1)
        self._check_ranges(Q, fails, 1e-9)
        fails.finish(Q, True, "raise")                       # a range first: the arms may not close
        p = self.fkine(Q)                                    # raises when the distal arms cannot close
        self._check_margins(Q, p, self.arm_angles(Q, p), fails, 1e-9)
        fails.finish(Q, True, "raise")
        return q


def _margin_error(robot, p, what, value, limit):
    extra = f" ({value:.3f} rad < {limit:.2f} rad)" if limit else ""
    return UnreachableError(f"{robot}: target {rounded(p, 6).tolist()} m: {what}{extra}")
