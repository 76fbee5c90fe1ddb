"""Links of a serial chain in standard or modified Denavit-Hartenberg form.

Standard DH (Robotics Toolbox ``RevoluteDH``):   ``A = Rz(theta) Tz(d) Tx(a) Rx(alpha)``
Modified DH (Craig, ``RevoluteMDH``):            ``A = Rx(alpha) Tx(a) Rz(theta) Tz(d)``

[PandaHandover] (§3.3, eq 3.5) introduces the Panda's *modified* DH table but prints
the *standard*-DH matrix with i-1 labels; used with Franka's table that matrix
puts the flange 0.76 m away from where it is (lab 01 asks students to find this).
where, for a revolute joint, ``theta = q + offset`` and, for a prismatic one,
``d = q + offset``. Lengths in metres, angles in radians.
"""

from dataclasses import dataclass

import numpy as np

from labkit.errors import InputError

__all__ = ["Link", "RevoluteDH", "PrismaticDH", "RevoluteMDH", "PrismaticMDH"]


@dataclass(frozen=True)
class Link:
    """One joint and the link after it.

    Attributes
    ----------
    a, alpha, d, theta : float
        DH parameters (m, rad). The one the joint drives (theta for revolute,
        d for prismatic) is a constant ignored in favour of ``q + offset``.
    offset : float
        Added to the joint variable (rad or m).
    qlim : (float, float) or None
        Joint range (rad or m); ``None`` for unlimited.
    revolute : bool
        True for a revolute joint, False for prismatic.
    mdh : bool
        True for modified (Craig) DH, False for standard DH.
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
        """Link transform(s) for joint value(s) ``q``: scalar -> (4, 4), shape (N,) -> (N, 4, 4)."""
        from labkit.kinematics.chain import Chain  # the chain holds the one vectorised DH/MDH formula

        q = np.asarray(q, dtype=float)
        out = Chain([self]).link_transforms(q.reshape(-1, 1))[:, 0]
        return out[0] if q.ndim == 0 else out


def RevoluteDH(d=0.0, a=0.0, alpha=0.0, offset=0.0, qlim=None, name=""):
    """Revolute joint, standard DH (Robotics Toolbox name and argument order)."""
    return Link(a=a, alpha=alpha, d=d, offset=offset, qlim=qlim, revolute=True, mdh=False, name=name)


def PrismaticDH(theta=0.0, a=0.0, alpha=0.0, offset=0.0, qlim=None, name=""):
    """Prismatic joint, standard DH."""
    return Link(a=a, alpha=alpha, theta=theta, offset=offset, qlim=qlim, revolute=False, mdh=False, name=name)


def RevoluteMDH(d=0.0, a=0.0, alpha=0.0, offset=0.0, qlim=None, name=""):
    """Revolute joint, modified (Craig) DH: ``a`` and ``alpha`` are a_{j-1}, alpha_{j-1}."""
    return Link(a=a, alpha=alpha, d=d, offset=offset, qlim=qlim, revolute=True, mdh=True, name=name)


def PrismaticMDH(theta=0.0, a=0.0, alpha=0.0, offset=0.0, qlim=None, name=""):
    """Prismatic joint, modified (Craig) DH."""
    return Link(a=a, alpha=alpha, theta=theta, offset=offset, qlim=qlim, revolute=False, mdh=True, name=name)
