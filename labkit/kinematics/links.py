"""Links of a serial chain in standard or modified Denavit-Hartenberg form, metres and radians.

Standard DH (Robotics Toolbox ``RevoluteDH``):   ``A = Rz(theta) Tz(d) Tx(a) Rx(alpha)``
Modified DH (Craig, ``RevoluteMDH``):            ``A = Rx(alpha) Tx(a) Rz(theta) Tz(d)``

where ``theta = q + offset`` for a revolute joint and ``d = q + offset`` for a prismatic one;
in modified DH ``a`` and ``alpha`` are a_{j-1}, alpha_{j-1}, along and about the previous x.
[PandaHandover] (§3.3, eq 3.5) introduces the Panda's *modified* DH table but prints the
*standard*-DH matrix with i-1 labels; used with Franka's table that matrix puts the flange 0.76 m
away from where it is (lab 01 asks students to find this).

:func:`dh_matrices` is the one written-out formula; :meth:`Link.A` and
:class:`~labkit.kinematics.chain.Chain` (all links at once) use it. This module never imports the chain.
"""

from dataclasses import dataclass

import numpy as np

from labkit.errors import InputError

__all__ = ["Link", "PrismaticDH", "PrismaticMDH", "RevoluteDH", "RevoluteMDH", "dh_matrices", "twist_cos_sin"]


def twist_cos_sin(alpha):
    """cos and sin of link twist(s) ``alpha``, exact 0 / +-1 for multiples of pi/2.

    ``np.cos(np.pi / 2)`` is 6e-17, not 0: snapping it (a change of ~1e-17) keeps
    a quarter-turn twist an exact swap of two frame axes, on every route.
    """
    alpha = np.asarray(alpha, dtype=float)
    cs = np.stack([np.cos(alpha), np.sin(alpha)])
    whole = np.round(cs)
    near = np.abs(cs - whole) < 1e-12
    cs[near] = whole[near]
    return cs[0], cs[1]


def dh_matrices(theta, d, a, alpha, mdh):
    """Link transforms ``S + (4, 4)`` from DH parameters broadcast to a shape ``S``, entry by entry.

    Parameters
    ----------
    theta, d, a, alpha : array_like
        Joint angle (rad), offset along z (m), length along x (m) and twist (rad).
    mdh : bool
        Modified (Craig) rather than standard DH.

    Returns
    -------
    ndarray, shape ``S + (4, 4)``

    Examples
    --------
    The twist comes last in standard DH, first in modified DH:

    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics.links import dh_matrices
    >>> rounded(dh_matrices(theta=0.3, d=0.1, a=0.2, alpha=np.pi / 2, mdh=False)[:3, 3], 4)  # (a cos, a sin, d)
    array([0.1911, 0.0591, 0.1   ])
    >>> rounded(dh_matrices(0.3, 0.1, 0.2, np.pi / 2, mdh=True)[:3, 3], 4)   # (a, -d, 0)
    array([ 0.2, -0.1,  0. ])
    """
    theta, d, a, alpha = (np.asarray(v, dtype=float) for v in (theta, d, a, alpha))
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = twist_cos_sin(alpha)
    A = np.zeros(np.broadcast_shapes(theta.shape, d.shape, a.shape, alpha.shape) + (4, 4))
    A[..., 3, 3] = 1.0
    if mdh:  # Rx(alpha) Tx(a) Rz(theta) Tz(d)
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


@dataclass(frozen=True)
class Link:
    """One joint and the link after it, a frozen dataclass; :func:`RevoluteDH` and its kin build one.

    Parameters
    ----------
    a, alpha, d, theta : float
        DH parameters (m, rad); the one the joint drives (theta or d) is replaced by ``q + offset``.
    offset : float
        Added to the joint variable (rad or m).
    qlim : (float, float) or None
        Joint range (rad or m); None for unlimited.
    revolute, mdh : bool
        Revolute (else prismatic); modified DH (else standard).
    name : str
        Label of the joint (e.g. ``"shoulder"``).

    Examples
    --------
    The desktop arm's shoulder ([DesktopArm] Table 3): ``offset = -90 deg``, so ``q = pi/2`` lays it along x:

    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics import Link
    >>> shoulder = Link(a=0.14, offset=-np.pi / 2, qlim=(-0.26, 1.40), name="shoulder")
    >>> rounded(shoulder.A(np.pi / 2)[:3, 3], 3)       # the next frame's origin, m
    array([0.14, 0.  , 0.  ])
    """

    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    theta: float = 0.0
    offset: float = 0.0
    qlim: tuple | None = None
    revolute: bool = True
    mdh: bool = False
    name: str = ""

    def __post_init__(self):
        for field in ("a", "alpha", "d", "theta", "offset"):
            v = getattr(self, field)
            if not np.isfinite(v):
                raise InputError(f"Link {field} must be finite; got {v}")
        if self.qlim is not None:
            lo, hi = (float(v) for v in self.qlim)
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                raise InputError(f"Link qlim must be finite (low, high) with low < high; got {self.qlim}")
            object.__setattr__(self, "qlim", (lo, hi))

    def A(self, q):
        """Pose(s) (4, 4) or ``S + (4, 4)`` of the frame after the link for joint value(s) ``q`` of shape ``S``.

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.kinematics import PrismaticDH
        >>> rounded(PrismaticDH(qlim=(0.0, 0.2)).A(0.05)[:3, 3], 3)    # slides along z by q + offset
        array([0.  , 0.  , 0.05])
        """
        try:
            q = np.asarray(q, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InputError(f"Link.A needs numeric joint value(s), a scalar or an array; got {q!r}") from exc
        if not np.isfinite(q).all():
            raise InputError(f"Link.A joint value(s) must be finite; got {q.tolist()}")
        if self.revolute:
            return dh_matrices(q + self.offset, self.d, self.a, self.alpha, self.mdh)
        return dh_matrices(self.theta, q + self.offset, self.a, self.alpha, self.mdh)


def RevoluteDH(d=0.0, a=0.0, alpha=0.0, offset=0.0, qlim=None, name=""):
    """Revolute joint, standard DH, ``Rz(q + offset) Tz(d) Tx(a) Rx(alpha)`` (the Robotics Toolbox's name).

    Examples
    --------
    The desktop arm's base joint ([DesktopArm] Table 3) against the product of elementary transforms:

    >>> import numpy as np
    >>> from labkit.kinematics import RevoluteDH, make_pose, rotx, rotz, transl
    >>> base = RevoluteDH(d=0.103, alpha=-np.pi / 2, qlim=(-2.356, 2.356), name="base")
    >>> A = make_pose(rotz(0.3)) @ transl(0, 0, 0.103) @ make_pose(rotx(-np.pi / 2))
    >>> bool(np.allclose(base.A(0.3), A))
    True
    """
    return Link(a=a, alpha=alpha, d=d, offset=offset, qlim=qlim, revolute=True, mdh=False, name=name)


def PrismaticDH(theta=0.0, a=0.0, alpha=0.0, offset=0.0, qlim=None, name=""):
    """Prismatic joint, standard DH, ``Rz(theta) Tz(q + offset) Tx(a) Rx(alpha)``.

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.kinematics import PrismaticDH
    >>> rounded(PrismaticDH(a=0.05, qlim=(0.0, 0.2)).A(0.12)[:3, 3], 3)   # 0.12 m up z, then 0.05 m along x
    array([0.05, 0.  , 0.12])
    """
    return Link(a=a, alpha=alpha, theta=theta, offset=offset, qlim=qlim, revolute=False, mdh=False, name=name)


def RevoluteMDH(d=0.0, a=0.0, alpha=0.0, offset=0.0, qlim=None, name=""):
    """Revolute joint, modified (Craig) DH, ``Rx(alpha) Tx(a) Rz(q + offset) Tz(d)``.

    Examples
    --------
    The Panda's joint 4 (Franka's table, [PandaHandover] §3.3) against the product of elementary transforms:

    >>> import numpy as np
    >>> from labkit.kinematics import RevoluteMDH, make_pose, rotx, rotz, transl
    >>> j4 = RevoluteMDH(a=0.0825, alpha=np.pi / 2, qlim=(-3.0718, -0.0698))
    >>> A = make_pose(rotx(np.pi / 2)) @ transl(0.0825, 0, 0) @ make_pose(rotz(-1.5))
    >>> bool(np.allclose(j4.A(-1.5), A))
    True
    """
    return Link(a=a, alpha=alpha, d=d, offset=offset, qlim=qlim, revolute=True, mdh=True, name=name)


def PrismaticMDH(theta=0.0, a=0.0, alpha=0.0, offset=0.0, qlim=None, name=""):
    """Prismatic joint, modified (Craig) DH, ``Rx(alpha) Tx(a) Rz(theta) Tz(q + offset)``.

    Examples
    --------
    After a quarter-turn twist the slide's z axis is the previous frame's -y:

    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics import PrismaticMDH
    >>> rounded(PrismaticMDH(a=0.1, alpha=np.pi / 2, qlim=(0.0, 0.2)).A(0.05)[:3, 3], 3)
    array([ 0.1 , -0.05,  0.  ])
    """
    return Link(a=a, alpha=alpha, theta=theta, offset=offset, qlim=qlim, revolute=False, mdh=True, name=name)
