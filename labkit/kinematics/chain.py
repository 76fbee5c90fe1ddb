"""A serial chain of DH / modified-DH links: forward kinematics and the Jacobian.

Everything is vectorised over a leading batch axis: ``q`` of shape ``(n,)``
gives one result, ``(N, n)`` gives ``N`` results computed together.
"""

import numpy as np

from labkit.errors import InputError, JointLimitError
from labkit.kinematics._checks import as_points
from labkit.kinematics.links import Link

__all__ = ["Chain"]


def _as_pose(T, name):
    if T is None:
        return np.eye(4)
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4) or not np.isfinite(T).all():
        raise InputError(f"{name} must be a finite 4x4 homogeneous transform; got shape {T.shape}")
    return T.copy()


class Chain:
    """Serial robot built from :class:`~labkit.kinematics.links.Link` objects.

    Parameters
    ----------
    links : sequence of Link
        From the base outwards.
    base, tool : array_like (4, 4), optional
        World-from-base and flange-from-tool transforms (identity by default).
    name : str
    qz, qr : array_like (n,), optional
        Named configurations: zero and "ready" (Robotics Toolbox names).
    """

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
        self._ca, self._sa = np.cos(self._const["alpha"]), np.sin(self._const["alpha"])
        self.name = name
        self.base = _as_pose(base, "base")
        self.tool = _as_pose(tool, "tool")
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
        return as_points(q, self.n, name)

    def check_limits(self, q, tol=1e-9):
        """Raise :class:`JointLimitError` naming the first joint of ``q`` outside ``qlim``."""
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
        """Boolean, shape ``()`` or ``(N,)``: True where every joint lies inside ``qlim``."""
        qa, single = self._q(q)
        lim = self.qlim
        ok = ((qa >= lim[0] - tol) & (qa <= lim[1] + tol)).all(axis=1)
        return bool(ok[0]) if single else ok

    # -- forward kinematics -------------------------------------------------
    def link_transforms(self, qa):
        """All link transforms at once: ``qa`` (N, n) -> (N, n, 4, 4) (vectorised over links too)."""
        c = self._const
        th = np.where(self._rev, qa + c["offset"], c["theta"])
        d = np.where(self._rev, c["d"], qa + c["offset"])
        ct, st = np.cos(th), np.sin(th)
        ca, sa, a = self._ca, self._sa, c["a"]
        A = np.zeros(qa.shape + (4, 4))
        A[..., 3, 3] = 1.0
        if self._mdh:  # Rx(alpha) Tx(a) Rz(theta) Tz(d)
            A[..., 0, 0] = ct
            A[..., 0, 1] = -st
            A[..., 0, 3] = a
            A[..., 1, 0] = st * ca
            A[..., 1, 1] = ct * ca
            A[..., 1, 2] = -sa
            A[..., 1, 3] = -sa * d
            A[..., 2, 0] = st * sa
            A[..., 2, 1] = ct * sa
            A[..., 2, 2] = ca
            A[..., 2, 3] = ca * d
        else:  # Rz(theta) Tz(d) Tx(a) Rx(alpha)
            A[..., 0, 0] = ct
            A[..., 0, 1] = -st * ca
            A[..., 0, 2] = st * sa
            A[..., 0, 3] = a * ct
            A[..., 1, 0] = st
            A[..., 1, 1] = ct * ca
            A[..., 1, 2] = -ct * sa
            A[..., 1, 3] = a * st
            A[..., 2, 1] = sa
            A[..., 2, 2] = ca
            A[..., 2, 3] = d
        return A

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
        for j in range(self.n):
            a, ca, sa = c["a"][j], self._ca[j], self._sa[j]
            if self._mdh:  # Rx(alpha) Tx(a) first
                if a:
                    P = P + a * X
                if sa:
                    Y, Z = ca * Y + sa * Z, ca * Z - sa * Y
                elif ca < 0:
                    Y, Z = -Y, -Z
            cj, sj = ct[j], st[j]
            X, Y = cj * X + sj * Y, cj * Y - sj * X
            P = P + dd[j] * Z
            if not self._mdh:  # then Tx(a) Rx(alpha)
                if a:
                    P = P + a * X
                if sa:
                    Y, Z = ca * Y + sa * Z, ca * Z - sa * Y
                elif ca < 0:
                    Y, Z = -Y, -Z
            if keep_all:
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

    def fkine(self, q):
        """End-effector pose(s): world from tool.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            Joint values (rad for revolute, m for prismatic).

        Returns
        -------
        T : ndarray, shape (4, 4) or (N, 4, 4)
        """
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
        """Poses of every link frame: shape ``(n+1, 4, 4)`` or ``(N, n+1, 4, 4)``.

        Index 0 is the base frame, index ``j`` the frame after joint ``j``; the
        tool transform is not applied (use :meth:`fkine` for the tool pose).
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
        """Geometric Jacobian in the world (base) frame.

        Returns
        -------
        J : ndarray, shape (6, n) or (N, 6, n)
            Rows: linear velocity (vx, vy, vz) in m/s, angular velocity (wx, wy, wz)
            in rad/s, of the tool point, per unit joint rate.
        """
        qa, single = self._q(q)
        J, _ = self._jacob0_and_pose(qa)
        return J[0] if single else J

    def jacobe(self, q):
        """Geometric Jacobian expressed in the tool frame: ``(6, n)`` or ``(N, 6, n)``."""
        qa, single = self._q(q)
        J, Te = self._jacob0_frames(self._frames(qa))
        Rt = np.swapaxes(Te[:, :3, :3], 1, 2)
        Je = np.concatenate([Rt @ J[:, :3], Rt @ J[:, 3:]], axis=1)
        return Je[0] if single else Je

    def manipulability(self, q, axes="all"):
        """Yoshikawa manipulability ``sqrt(det(J J^T))``; ``axes`` 'all', 'trans' or 'rot'."""
        rows = {"all": slice(0, 6), "trans": slice(0, 3), "rot": slice(3, 6)}
        if axes not in rows:
            raise InputError(f"axes must be 'all', 'trans' or 'rot'; got {axes!r}")
        J = np.asarray(self.jacob0(q))[..., rows[axes], :]
        return np.sqrt(np.maximum(np.linalg.det(J @ np.swapaxes(J, -1, -2)), 0.0))

    # -- inverse kinematics ---------------------------------------------------
    def ikine(self, T, q0=None, **kwargs):
        """Numerical inverse kinematics (damped least squares / Levenberg-Marquardt).

        See :func:`labkit.kinematics.ik.ikine_lm` for the parameters; the result's
        ``success`` is checked against FK and ``qlim``, never assumed.
        """
        from labkit.kinematics.ik import ikine_lm

        return ikine_lm(self, T, q0=q0, **kwargs)

    def random_q(self, n=None, seed=None):
        """Uniformly random configurations inside ``qlim`` (±pi for unlimited revolute joints)."""
        rng = np.random.default_rng(seed)
        lo, hi = self.qlim
        lo = np.where(np.isfinite(lo), lo, -np.pi)
        hi = np.where(np.isfinite(hi), hi, np.pi)
        shape = (self.n,) if n is None else (int(n), self.n)
        return lo + (hi - lo) * rng.random(shape)
