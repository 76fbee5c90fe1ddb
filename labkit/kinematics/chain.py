"""A serial chain of DH / modified-DH links: forward kinematics, the Jacobian, numerical IK.

Joint values ``q`` are rad (m for a prismatic joint), lengths metres. Everything is vectorised
over a leading batch axis: ``q`` of shape ``(n,)`` gives one result, ``(N, n)`` gives ``N``.
Three routes give the same poses: plain floats for one configuration (numpy's per-call overhead
dominates 4x4 products), per-link 4x4 products for small batches, column operations over the
batch for large ones.
"""

import math

import numpy as np

from labkit._checks import as_point_batch, as_pose
from labkit.errors import InputError, JointLimitError
from labkit.kinematics.ik import ikine_lm
from labkit.kinematics.links import Link, dh_matrices, twist_cos_sin

__all__ = ["Chain"]

_EYE3 = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


class Chain:
    """Serial robot built from :class:`~labkit.kinematics.links.Link` objects, from the base outwards.

    Parameters
    ----------
    links : sequence of Link
        All standard or all modified DH.
    base, tool : array_like (4, 4), optional
        World-from-base and flange-from-tool transforms (identity by default).
    name : str
        Shown in error messages and ``repr``.
    qz, qr : array_like (n,), optional
        The zero and "ready" configurations (Robotics Toolbox names).

    Examples
    --------
    A planar 2R arm (0.4 m and 0.3 m links) with its elbow bent 90 deg puts its tip at (0.4, 0.3, 0) m:

    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics import Chain, RevoluteDH
    >>> arm = Chain([RevoluteDH(a=0.4), RevoluteDH(a=0.3)], name="planar 2R")
    >>> arm
    Chain('planar 2R', 2 joints, standard DH)
    >>> rounded(arm.fkine([0.0, np.pi / 2])[:3, 3], 3)
    array([0.4, 0.3, 0. ])
    """

    #: its key in ``labkit.robots.MODELS`` (None: a chain no entry names, drawn as a chain)
    model_key = None
    #: the base-frame coordinates of the tool that :meth:`tool_position` and :meth:`ikine_point` use
    task_axes = ("x", "y", "z")

    def __init__(self, links, base=None, tool=None, name="robot", qz=None, qr=None):
        links = list(links)
        if not links or not all(isinstance(l, Link) for l in links):
            raise InputError("Chain needs a non-empty sequence of Link objects")
        if len({l.mdh for l in links}) != 1:
            raise InputError("Chain links must all be standard DH or all modified DH, not a mix")
        self.links = links
        self._mdh = links[0].mdh
        self._rev = np.array([l.revolute for l in links])
        self._const = {k: np.array([getattr(l, k) for l in links], dtype=float)
                       for k in ("a", "alpha", "d", "theta", "offset")}
        self._ca, self._sa = twist_cos_sin(self._const["alpha"])
        # per-link constants for the one-configuration route, as Python floats
        self._steps = tuple(
            (l.revolute, float(l.offset), float(l.theta), float(l.d), float(l.a), float(ca), float(sa))
            for l, ca, sa in zip(links, self._ca, self._sa))
        # both routes apply the links as one sequence of elementary steps (j, about_z): standard DH is
        # Rz(theta) Tz(d) then Tx(a) Rx(alpha) per link, modified DH the x step first; link j is done
        # after its second step
        self._order = tuple((j, about_z) for j in range(len(links))
                            for about_z in ((False, True) if self._mdh else (True, False)))
        self.name = name
        self.base = np.eye(4) if base is None else as_pose(base, "base")
        self.tool = np.eye(4) if tool is None else as_pose(tool, "tool")
        self.qz = np.zeros(self.n) if qz is None else np.asarray(qz, dtype=float)
        self.qr = self.qz.copy() if qr is None else np.asarray(qr, dtype=float)

    @property
    def n(self):
        """Number of joints."""
        return len(self.links)

    @property
    def qlim(self):
        """Joint limits, shape ``(2, n)``: row 0 low, row 1 high (``-inf``/``inf`` when unlimited)."""
        lim = np.empty((2, self.n))
        for j, l in enumerate(self.links):
            lim[:, j] = l.qlim if l.qlim is not None else (-np.inf, np.inf)
        return lim

    @property
    def revolute(self):
        """Boolean mask, shape ``(n,)``: True where the joint is revolute."""
        return np.array([l.revolute for l in self.links])

    def __repr__(self):
        kind = "modified DH" if self.links[0].mdh else "standard DH"
        return f"Chain({self.name!r}, {self.n} joints, {kind})"

    # -- input handling -----------------------------------------------------
    def _q(self, q, name="q"):
        return as_point_batch(q, name, self.n)

    def check_limits(self, q, tol=1e-9):
        """Raise :class:`~labkit.errors.JointLimitError` naming the first joint of ``q`` outside ``qlim`` (+ ``tol``).

        The exception's ``mask`` (N,) marks every configuration outside.

        Examples
        --------
        >>> from labkit.robots import desktop_arm
        >>> arm = desktop_arm()
        >>> arm.check_limits(arm.qr)                       # silent: inside every range
        >>> arm.check_limits([[0.0, 0.5, 0.5, 0.0], [0.0, 1.6, 0.0, 0.0]])
        Traceback (most recent call last):
        ...
        labkit.errors.JointLimitError: joint 2 of desktop arm is 1.6, outside its range [-0.261799, 1.39626] (configuration 1)
        """
        qa, single = self._q(q)
        lim = self.qlim
        bad = (qa < lim[0] - tol) | (qa > lim[1] + tol)
        if bad.any():
            row, j = (int(v) for v in np.argwhere(bad)[0])
            where = "" if single else f" (configuration {row})"
            raise JointLimitError(
                f"joint {j + 1} of {self.name} is {qa[row, j]:.6g}, outside its range "
                f"[{lim[0, j]:.6g}, {lim[1, j]:.6g}]{where}",
                joint=j, value=float(qa[row, j]), qlim=(float(lim[0, j]), float(lim[1, j])),
                mask=bad.any(axis=1),
            )

    def within_limits(self, q, tol=1e-9):
        """Whether every joint lies inside ``qlim`` (+ ``tol``): bool, or (N,) for a batch.

        Examples
        --------
        >>> from labkit.robots import desktop_arm
        >>> desktop_arm().within_limits([[0.0, 0.5, 0.5, 0.0], [0.0, 1.6, 0.0, 0.0]])   # shoulder max 80 deg
        array([ True, False])
        """
        qa, single = self._q(q)
        lim = self.qlim
        ok = ((qa >= lim[0] - tol) & (qa <= lim[1] + tol)).all(axis=1)
        return bool(ok[0]) if single else ok

    # -- forward kinematics -------------------------------------------------
    def link_transforms(self, qa):
        """Link transforms (N, n, 4, 4) of an unchecked batch ``qa`` (N, n): ``A[k, j]``, link j at configuration k."""
        c = self._const
        th = np.where(self._rev, qa + c["offset"], c["theta"])
        d = np.where(self._rev, c["d"], qa + c["offset"])
        return dh_matrices(th, d, c["a"], c["alpha"], self._mdh)

    def _columns(self, qa, keep_all):
        """Frame axes and origins as columns with the batch last (fast for large batches).

        Returns a list of (X, Y, Z, P), each (3, N), for frames 0..n (or only the
        last one when ``keep_all`` is False). Each link's transform is applied as
        a few column operations (rotate about z, shift along z, shift along x,
        rotate about x) instead of a 4x4 product per configuration.
        """
        c = self._const
        th = np.where(self._rev, qa + c["offset"], c["theta"]).T
        dd = np.where(self._rev, c["d"], qa + c["offset"]).T
        ct, st = np.cos(th), np.sin(th)
        N = qa.shape[0]
        B = self.base
        X, Y, Z, P = (np.repeat(B[:3, k:k + 1], N, axis=1) for k in range(4))
        out = [(X, Y, Z, P)] if keep_all else []
        for j, about_z in self._order:
            if about_z:                 # Rz(theta) Tz(d)
                cj, sj = ct[j], st[j]
                X, Y = cj * X + sj * Y, cj * Y - sj * X
                P = P + dd[j] * Z
            else:                       # Tx(a) Rx(alpha)
                a, ca, sa = c["a"][j], self._ca[j], self._sa[j]
                if a:
                    P = P + a * X
                if not ca:  # quarter turn: swap the axes
                    Y, Z = (Z, -Y) if sa > 0 else (-Z, Y)
                elif sa:
                    Y, Z = ca * Y + sa * Z, ca * Z - sa * Y
                elif ca < 0:
                    Y, Z = -Y, -Z
            if keep_all and about_z == self._mdh:   # link j done
                out.append((X, Y, Z, P))
        return out if keep_all else [(X, Y, Z, P)]

    @staticmethod
    def _stack_columns(cols, out):
        """Write (X, Y, Z, P) columns into the (N, 4, 4) array ``out``."""
        for k, v in enumerate(cols):
            out[:, :3, k] = v.T
        out[:, 3, :3] = 0.0
        out[:, 3, 3] = 1.0
        return out

    def _frames(self, qa):
        """World poses of frames 0..n (frame 0 = base) for ``qa`` (N, n) -> (N, n+1, 4, 4); no tool."""
        N = qa.shape[0]
        F = np.empty((N, self.n + 1, 4, 4))
        if N >= 24:
            for j, cols in enumerate(self._columns(qa, keep_all=True)):
                self._stack_columns(cols, F[:, j])
            return F
        A = self.link_transforms(qa)
        F[:, 0] = self.base
        for j in range(self.n):
            np.matmul(F[:, j], A[:, j], out=F[:, j + 1])
        return F

    def _single_q(self, q):
        """``q`` as a list of ``n`` finite floats when it is one configuration, else None."""
        try:
            a = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            return None  # as_point_batch names the problem
        if a.shape != (self.n,):
            return None
        qs = a.tolist()
        return qs if all(map(math.isfinite, qs)) else None

    def _fkine_one(self, qs):
        """Tool pose of one configuration ``qs`` (list of n floats) in plain floats.

        The same column operations as :meth:`_columns` (so the same rounding,
        up to the last bit of ``math.cos`` against ``np.cos``), on 12 scalars
        instead of (3, N) arrays: numpy costs ~1 us per call on tiny arrays.
        """
        cos, sin = math.cos, math.sin
        (x0, y0, z0, p0), (x1, y1, z1, p1), (x2, y2, z2, p2) = self.base[:3].tolist()
        steps = self._steps
        for j, about_z in self._order:
            rev, off, th, d, a, ca, sa = steps[j]
            if about_z:                 # Rz(theta) Tz(d)
                if rev:
                    th = qs[j] + off
                else:
                    d = qs[j] + off
                cj, sj = cos(th), sin(th)
                x0, x1, x2, y0, y1, y2 = (cj * x0 + sj * y0, cj * x1 + sj * y1, cj * x2 + sj * y2,
                                          cj * y0 - sj * x0, cj * y1 - sj * x1, cj * y2 - sj * x2)
                if d:
                    p0, p1, p2 = p0 + d * z0, p1 + d * z1, p2 + d * z2
            else:                       # Tx(a) Rx(alpha)
                if a:
                    p0, p1, p2 = p0 + a * x0, p1 + a * x1, p2 + a * x2
                if not ca:  # quarter turn: swap the axes
                    if sa > 0:
                        y0, y1, y2, z0, z1, z2 = z0, z1, z2, -y0, -y1, -y2
                    else:
                        y0, y1, y2, z0, z1, z2 = -z0, -z1, -z2, y0, y1, y2
                elif sa:
                    y0, y1, y2, z0, z1, z2 = (ca * y0 + sa * z0, ca * y1 + sa * z1, ca * y2 + sa * z2,
                                              ca * z0 - sa * y0, ca * z1 - sa * y1, ca * z2 - sa * y2)
                elif ca < 0:
                    y0, y1, y2, z0, z1, z2 = -y0, -y1, -y2, -z0, -z1, -z2
        (r00, r01, r02, t0), (r10, r11, r12, t1), (r20, r21, r22, t2) = self.tool[:3].tolist()
        if t0 or t1 or t2:  # tool origin: P + R t
            p0, p1, p2 = (p0 + x0 * t0 + y0 * t1 + z0 * t2, p1 + x1 * t0 + y1 * t1 + z1 * t2,
                          p2 + x2 * t0 + y2 * t1 + z2 * t2)
        if (r00, r01, r02, r10, r11, r12, r20, r21, r22) != _EYE3:  # tool rotation: R Rt, column by column
            x0, y0, z0 = (x0 * r00 + y0 * r10 + z0 * r20, x0 * r01 + y0 * r11 + z0 * r21,
                          x0 * r02 + y0 * r12 + z0 * r22)
            x1, y1, z1 = (x1 * r00 + y1 * r10 + z1 * r20, x1 * r01 + y1 * r11 + z1 * r21,
                          x1 * r02 + y1 * r12 + z1 * r22)
            x2, y2, z2 = (x2 * r00 + y2 * r10 + z2 * r20, x2 * r01 + y2 * r11 + z2 * r21,
                          x2 * r02 + y2 * r12 + z2 * r22)
        return np.array([x0, y0, z0, p0, x1, y1, z1, p1, x2, y2, z2, p2, 0.0, 0.0, 0.0, 1.0]).reshape(4, 4)

    def fkine(self, q):
        """Tool pose(s) in the world, (4, 4) or (N, 4, 4), positions in m.

        Examples
        --------
        The desktop arm ([DesktopArm] Table 3) at its ready pose and straight up:

        >>> from labkit import rounded
        >>> from labkit.robots import desktop_arm
        >>> arm = desktop_arm()
        >>> rounded(arm.fkine(arm.qr)[:3, 3], 3)                    # gripper centre, m
        array([0.308, 0.   , 0.122])
        >>> rounded(arm.fkine(arm.qz)[:3, 3], 3)                    # 0.103 + 0.37 m
        array([0.   , 0.   , 0.473])
        """
        qs = self._single_q(q)
        if qs is not None:
            return self._fkine_one(qs)
        qa, single = self._q(q)
        N = qa.shape[0]
        if N >= 24:
            T = self._stack_columns(self._columns(qa, keep_all=False)[0], np.empty((N, 4, 4)))
        else:
            A = self.link_transforms(qa)
            T = self.base @ A[:, 0]
            for j in range(1, self.n):
                np.matmul(T, A[:, j], out=T)
        if not np.array_equal(self.tool, np.eye(4)):
            T = (T.reshape(-1, 4) @ self.tool).reshape(N, 4, 4)
        return T[0] if single else T

    def fkine_all(self, q):
        """World poses of frames 0 (the base) to n, ``(n+1, 4, 4)`` or ``(N, n+1, 4, 4)``, without the tool.

        Examples
        --------
        The origins of the desktop arm's frames at the ready pose (what a 3-D view draws):

        >>> from labkit import rounded
        >>> from labkit.robots import desktop_arm
        >>> arm = desktop_arm()
        >>> rounded(arm.fkine_all(arm.qr)[:, :3, 3], 3)             # m
        array([[0.   , 0.   , 0.   ],
               [0.   , 0.   , 0.103],
               [0.099, 0.   , 0.202],
               [0.238, 0.   , 0.122],
               [0.308, 0.   , 0.122]])
        """
        qa, single = self._q(q)
        F = self._frames(qa)
        return F[0] if single else F

    # -- differential kinematics -------------------------------------------
    def _jacob0_frames(self, F):
        """Geometric Jacobian (N, 6, n) and tool pose (N, 4, 4) from frames ``F``."""
        Te = F[:, -1] @ self.tool
        if self.links[0].mdh:
            axes = F[:, 1:]  # MDH: joint j moves about z of frame j
        else:
            axes = F[:, :-1]  # DH: joint j moves about z of frame j-1
        z = axes[:, :, :3, 2]
        r = Te[:, None, :3, 3] - axes[:, :, :3, 3]
        # component-first views (3, N, n) of the joint axes and of the lever arms to the tool point
        return self._geometric_jacobian(np.moveaxis(z, -1, 0), np.moveaxis(r, -1, 0)), Te

    def _jacob0_and_pose(self, qa):
        """Geometric Jacobian (N, 6, n) and tool pose (N, 4, 4); skips 4x4 frames for big batches."""
        N = qa.shape[0]
        if N < 24:
            return self._jacob0_frames(self._frames(qa))
        cols = self._columns(qa, keep_all=True)
        X, Y, Z, P = cols[-1]
        Rt, pt = self.tool[:3, :3], self.tool[:3, 3]
        # tool pose: columns R @ Rt and origin P + R @ pt
        Xe = X * Rt[0, 0] + Y * Rt[1, 0] + Z * Rt[2, 0]
        Ye = X * Rt[0, 1] + Y * Rt[1, 1] + Z * Rt[2, 1]
        Ze = X * Rt[0, 2] + Y * Rt[1, 2] + Z * Rt[2, 2]
        Pe = P + X * pt[0] + Y * pt[1] + Z * pt[2]
        Te = self._stack_columns((Xe, Ye, Ze, Pe), np.empty((N, 4, 4)))
        frames = cols[1:] if self._mdh else cols[:-1]
        z = np.stack([f[2] for f in frames], axis=-1)       # (3, N, n)
        r = Pe[:, :, None] - np.stack([f[3] for f in frames], axis=-1)
        return self._geometric_jacobian(z, r), Te

    def _geometric_jacobian(self, z, r):
        """J (N, 6, n) from joint axes ``z`` and lever arms ``r`` = tool point - axis origin, both (3, N, n)."""
        J = np.empty((z.shape[1], 6, self.n))
        # z x r written out: np.cross costs more than the rest of the Jacobian for small batches
        J[:, 0] = z[1] * r[2] - z[2] * r[1]
        J[:, 1] = z[2] * r[0] - z[0] * r[2]
        J[:, 2] = z[0] * r[1] - z[1] * r[0]
        J[:, 3:] = np.moveaxis(z, 0, 1)
        if not self._rev.all():  # a prismatic joint moves the tool along its axis and turns nothing
            pr = ~self._rev
            J[:, :3, pr] = J[:, 3:, pr]
            J[:, 3:, pr] = 0.0
        return J

    def jacob0(self, q):
        """Geometric Jacobian, base frame, (6, n) or (N, 6, n): vx, vy, vz (m), wx, wy, wz (rad) per unit joint rate.

        Examples
        --------
        ``J q'`` is the tool's velocity; against a finite difference of :meth:`fkine`:

        >>> import numpy as np
        >>> from labkit.robots import desktop_arm
        >>> arm = desktop_arm()
        >>> qd, h = np.array([0.1, -0.2, 0.3, 0.0]), 1e-6              # rad/s, s
        >>> v = (arm.fkine(arm.qr + h * qd)[:3, 3] - arm.fkine(arm.qr)[:3, 3]) / h
        >>> bool(np.allclose(arm.jacob0(arm.qr)[:3] @ qd, v, atol=1e-6))
        True
        """
        qa, single = self._q(q)
        J, _ = self._jacob0_and_pose(qa)
        return J[0] if single else J

    def jacobe(self, q):
        """:meth:`jacob0` with its linear and angular rows rotated into the tool frame.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import panda
        >>> robot = panda()
        >>> R = robot.fkine(robot.qr)[:3, :3]                           # world from tool
        >>> Je, J0 = robot.jacobe(robot.qr), robot.jacob0(robot.qr)
        >>> bool(np.allclose(Je[:3], R.T @ J0[:3]) and np.allclose(Je[3:], R.T @ J0[3:]))
        True
        """
        qa, single = self._q(q)
        J, Te = self._jacob0_frames(self._frames(qa))
        Rt = np.swapaxes(Te[:, :3, :3], 1, 2)
        Je = np.concatenate([Rt @ J[:, :3], Rt @ J[:, 3:]], axis=1)
        return Je[0] if single else Je

    def manipulability(self, q, axes="all"):
        """Yoshikawa manipulability ``sqrt(det(J J^T))`` of :meth:`jacob0`'s rows ``axes`` ("all", "trans", "rot").

        Examples
        --------
        At the Panda's zero pose joints 1 and 3 (and 5 and 7) line up, a singularity:

        >>> from labkit import rounded
        >>> from labkit.robots import panda
        >>> robot = panda()
        >>> rounded(robot.manipulability(robot.qr), 4), rounded(robot.manipulability(robot.qz), 4)
        (0.0838, 0.0)
        """
        rows = {"all": slice(0, 6), "trans": slice(0, 3), "rot": slice(3, 6)}
        if axes not in rows:
            raise InputError(f"axes must be 'all', 'trans' or 'rot'; got {axes!r}")
        J = np.asarray(self.jacob0(q))[..., rows[axes], :]
        return np.sqrt(np.maximum(np.linalg.det(J @ np.swapaxes(J, -1, -2)), 0.0))

    # -- inverse kinematics ---------------------------------------------------
    def ikine(self, T, q0=None, **kwargs):
        """:func:`~labkit.kinematics.ikine_lm` for tool pose(s) (4, 4) / (N, 4, 4) or positions (3,) / (N, 3) m.

        Examples
        --------
        The pose of the Panda's ready configuration, solved back:

        >>> import numpy as np
        >>> from labkit.robots import panda
        >>> robot = panda()
        >>> T = robot.fkine(robot.qr)
        >>> sol = robot.ikine(T, seed=1)
        >>> sol.reason, bool(np.allclose(robot.fkine(sol.q), T, atol=1e-6))
        ('converged', True)
        """
        return ikine_lm(self, T, q0=q0, **kwargs)

    def tool_position(self, q):
        """The translation of :meth:`fkine`: (3,) or (N, 3) m.

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.robots import desktop_arm
        >>> arm = desktop_arm()
        >>> rounded(arm.tool_position(arm.qz), 3)      # all links straight up: d1 + a1 + a2 + a3
        array([0.   , 0.   , 0.473])
        """
        return self.fkine(q)[..., :3, 3]

    def ikine_point(self, p, q0=None, **kwargs):
        """:meth:`ikine` for tool position(s) ``p`` (3,) or (N, 3) m, orientation free.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import panda
        >>> pa = panda()
        >>> res = pa.ikine_point([0.4, 0.1, 0.5], seed=0)
        >>> bool(res.success), bool(np.allclose(pa.tool_position(res.q), [0.4, 0.1, 0.5], atol=1e-6))
        (True, True)
        """
        P, single = as_point_batch(p, "p", 3)
        return ikine_lm(self, P[0] if single else P, q0=q0, **kwargs)

    def random_q(self, n=None, seed=None):
        """Uniform configurations (n_joints,) or (n, n_joints) inside ``qlim`` (±pi for an unlimited revolute joint).

        Examples
        --------
        >>> from labkit.robots import desktop_arm
        >>> arm = desktop_arm()
        >>> Q = arm.random_q(100, seed=0)
        >>> Q.shape, bool(arm.within_limits(Q).all())
        ((100, 4), True)
        """
        rng = np.random.default_rng(seed)
        lo, hi = self.qlim
        lo = np.where(np.isfinite(lo), lo, -np.pi)
        hi = np.where(np.isfinite(hi), hi, np.pi)
        shape = (self.n,) if n is None else (int(n), self.n)
        return lo + (hi - lo) * rng.random(shape)
