"""The desktop 3-DOF stepper arm of [DesktopArm] (Table 3, eqs 8-15), standard DH, metres and radians.

Joint variables as in the paper's IK (eqs 13-15): ``theta2 = 0`` holds the upper arm vertical and
positive ``theta2``, ``theta3``, ``theta4`` all pitch the arm forward/down, so
``theta4 = pi/2 - theta2 - theta3`` keeps the gripper link horizontal.

====  ========  ======  =======  ========  ==================
link  d (m)     a (m)   alpha    offset    range (Table 3)
====  ========  ======  =======  ========  ==================
1     0.103     0       -pi/2    0         -135 .. 135 deg
2     0         0.140   0        -pi/2     -15 .. 80 deg
3     0         0.160   0        0         -20 .. 95 deg
4     0         0.070   0        0         -90 .. 90 deg
====  ========  ======  =======  ========  ==================

Table 3's extracted twist column reads (0, 90, 0, 0) deg, i.e. Craig-style
alpha_{i-1}, and its link-length columns were lost; in standard DH the twist
sits on link 1, and its sign (-90 deg) is the one that makes positive theta2
pitch forward as eqs 13-15 require. The text names the second link length "b2 = 160 mm"; it is a2.
"""

import numpy as np

from labkit.errors import InputError, JointLimitError
from labkit.kinematics import Chain, RevoluteDH
from labkit._checks import as_point_batch
from labkit.robots._analytic import Failures, limit_error, point_result, reach_error

__all__ = ["DesktopArm", "desktop_arm", "DESKTOP_ARM"]

#: [DesktopArm] Table 3 dimensions (m) and joint ranges (deg)
DESKTOP_ARM = {
    "d1": 0.103, "a1": 0.140, "a2": 0.160, "a3": 0.070,
    "qlim_deg": ((-135, 135), (-15, 80), (-20, 95), (-90, 90)),
}


class DesktopArm(Chain):
    """[DesktopArm]'s desktop arm: a :class:`Chain` (base yaw, shoulder, elbow, gripper pitch) plus its geometric IK.

    The gripper pitch is passive on the real arm: three motors drive joints 1-3 and joint 4 follows eq 15.

    Parameters
    ----------
    d1, a1, a2, a3 : float
        Shoulder height above the base plane, upper arm, forearm (the paper's "b2") and gripper link, metres.
    qlim_deg : sequence of 4 (low, high) pairs
        Joint ranges, degrees; stored as :attr:`qlim` (2, 4) in radians.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.robots import DesktopArm
    >>> arm = DesktopArm()
    >>> q = arm.ikine_geometric([0.30, 0.05, 0.10])        # metres -> radians (4,)
    >>> np.round(arm.fkine(q)[:3, 3], 4)                   # FK gives the target back
    array([0.3 , 0.05, 0.1 ])
    """

    def __init__(self, d1=DESKTOP_ARM["d1"], a1=DESKTOP_ARM["a1"], a2=DESKTOP_ARM["a2"],
                 a3=DESKTOP_ARM["a3"], qlim_deg=DESKTOP_ARM["qlim_deg"]):
        lim = [tuple(np.radians(r)) for r in qlim_deg]
        links = [
            RevoluteDH(d=d1, alpha=-np.pi / 2, qlim=lim[0], name="base"),
            RevoluteDH(a=a1, offset=-np.pi / 2, qlim=lim[1], name="shoulder"),
            RevoluteDH(a=a2, qlim=lim[2], name="elbow"),
            RevoluteDH(a=a3, qlim=lim[3], name="gripper_pitch"),
        ]
        qr = np.radians([0.0, 45.0, 75.0, -30.0])
        super().__init__(links, name="desktop arm", qz=np.zeros(4), qr=qr)
        self.d1, self.a1, self.a2, self.a3 = d1, a1, a2, a3

    def ikine_geometric(self, p, elbow="up", errors="raise"):
        """Joint angles (4,) or (N, 4) rad putting the gripper centre at ``p`` (3,) or (N, 3) m, eqs 8-15.

        ``elbow="up"`` is the paper's solution (eq 13 subtracts theta_BOA). ``errors="raise"`` raises
        :class:`~labkit.errors.UnreachableError` (wrist beyond ``a1 + a2`` or inside ``|a1 - a2|``) or
        :class:`~labkit.errors.JointLimitError` for the first failing target, the exception's ``mask``
        marking all; ``errors="mask"`` returns ``(q, ok)`` with failed rows NaN.

        The wrist point is the target pulled back by the gripper link, ``x1 = hypot(x, y) - a3``,
        ``z1 = z - d1``; eqs 9-10 use atan2, and eq 11 arccos (the law of cosines) where the paper writes arctan.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import desktop_arm
        >>> arm = desktop_arm()
        >>> np.round(arm.ikine_geometric([0.30, 0.05, 0.10]), 4)      # q[3] = pi/2 - q[1] - q[2]
        array([ 0.1651,  0.853 ,  1.3542, -0.6364])
        >>> Q, ok = arm.ikine_geometric([[0.30, 0.05, 0.10], [1.0, 0.0, 0.1]], errors="mask")
        >>> ok.tolist(), bool(np.isnan(Q[1]).all())
        ([True, False], True)
        """
        P, single = as_point_batch(p, "p", 3)
        q, fails = self._solve(P, elbow)
        return fails.finish(q, single, errors)

    def ikine_point(self, p, elbow="up", tol=1e-9):
        """:meth:`ikine_geometric` as the :class:`~labkit.kinematics.IKResult` every model returns.

        ``success`` is verified: FK of the answer within ``tol`` m of the target, the angles inside Table 3.

        Examples
        --------
        >>> from labkit.robots import desktop_arm
        >>> res = desktop_arm().ikine_point([[0.30, 0.05, 0.10], [1.0, 0.0, 0.1]])
        >>> res.success.tolist(), res.reason[1][:47]
        ([True, False], 'desktop arm: target [1.0, 0.0, 0.1] m is out of')
        """
        P, single = as_point_batch(p, "p", 3)
        q, fails = self._solve(P, elbow)
        return point_result(self, P, q, fails, single, tol)

    def _solve(self, P, elbow):
        """Eqs 8-15 for targets ``P`` (N, 3): the angles (N, 4) and the :class:`Failures` of reach and ranges."""
        if elbow not in ("up", "down"):
            raise InputError(f"elbow must be 'up' or 'down'; got {elbow!r}")
        x, y, z = P.T
        L2, L3 = self.a1, self.a2
        th1 = np.arctan2(y, x)                                   # eq 9
        x1 = np.hypot(x, y) - self.a3
        z1 = z - self.d1
        D2 = x1 ** 2 + z1 ** 2
        D = np.sqrt(D2)
        fails = Failures(len(P))
        lo, hi = abs(L2 - L3), L2 + L3
        bad = (D > hi + 1e-12) | (D < lo - 1e-12)
        fails.add(bad, lambda i: reach_error(self.name, P[i], D[i], lo, hi, "wrist distance from shoulder"))
        with np.errstate(invalid="ignore", divide="ignore"):
            th_aoc = np.arctan2(z1, x1)                          # eq 10
            th_boa = np.arccos(np.clip((L2 ** 2 + D2 - L3 ** 2) / (2 * L2 * D), -1, 1))   # eq 11 (arccos)
            th_oba = np.arccos(np.clip((L2 ** 2 + L3 ** 2 - D2) / (2 * L2 * L3), -1, 1))  # eq 12
        if elbow == "up":
            th2 = np.pi / 2 - th_aoc - th_boa                    # eq 13
            th3 = np.pi - th_oba                                 # eq 14
        else:
            th2 = np.pi / 2 - th_aoc + th_boa
            th3 = -(np.pi - th_oba)
        th4 = np.pi / 2 - th2 - th3                              # eq 15
        q = np.stack([th1, th2, th3, th4], axis=1)
        qlim = self.qlim
        for j in range(4):
            bad = (q[:, j] < qlim[0, j] - 1e-12) | (q[:, j] > qlim[1, j] + 1e-12)
            fails.add(bad, lambda i, j=j: limit_error(self.name, j, q[i, j], qlim[0, j], qlim[1, j]))
        return q, fails

    #: its key in labkit.robots.MODELS (its tool moves in Chain's task axes x, y, z)
    model_key = "desktop_arm"

    # -- what the robot runtime (labkit.hardware.Robot) needs ---------------------
    #: three motors drive joints 1-3; joint 4, the gripper link, is passive (kept level by eq 15)
    motor_count = 3
    #: the base plane the arm stands on: the tool never goes below it (m)
    floor_z = 0.0

    def joints_from_motors(self, qm):
        """Model joints (..., 4) from motor angles (..., 3) rad: the passive joint 4 is pi/2 - q2 - q3 (eq 15).

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.robots import desktop_arm
        >>> rounded(desktop_arm().joints_from_motors([0.0, 0.5, 0.3]), 4)   # 0.7708 = pi/2 - 0.8
        array([0.    , 0.5   , 0.3   , 0.7708])
        """
        qm = np.asarray(qm, dtype=float)
        return np.concatenate([qm, (np.pi / 2 - qm[..., 1] - qm[..., 2])[..., None]], axis=-1)

    def motors_from_joints(self, q):
        """Motor angles (..., 3) from model joints (..., 4): the passive joint 4 dropped.

        Examples
        --------
        >>> from labkit.robots import desktop_arm
        >>> desktop_arm().motors_from_joints([0.1, 0.2, 0.3, 0.4]).tolist()
        [0.1, 0.2, 0.3]
        """
        return np.asarray(q, dtype=float)[..., :3]

    def motor_ikine(self, p):
        """The three motor angles of :meth:`ikine_geometric`'s answer for ``p`` (3,) m.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import desktop_arm
        >>> np.round(desktop_arm().motor_ikine([0.30, 0.05, 0.10]), 4)
        array([0.1651, 0.853 , 1.3542])
        """
        return self.ikine_geometric(p)[:3]

    def check_motors(self, qm):
        """The joints (4,) of motor angles (3,) rad; refuses a passive joint 4 (eq 15) outside Table 3's range.

        Each motor's own range is the runtime's soft limit; only the model knows that shoulder + elbow
        fix the gripper link's angle (:class:`~labkit.errors.JointLimitError` otherwise).

        Examples
        --------
        >>> from labkit.robots import desktop_arm
        >>> desktop_arm().check_motors([0.0, -0.2, -0.3])              # shoulder + elbow = -28.6 deg
        Traceback (most recent call last):
        ...
        labkit.errors.JointLimitError: shoulder + elbow = -28.648 deg puts the passive gripper link at 118.648 deg, ...
        """
        q = self.joints_from_motors(np.asarray(qm, dtype=float).reshape(3))
        lo, hi = self.qlim[:, 3]
        if not lo - 1e-9 <= q[3] <= hi + 1e-9:
            raise JointLimitError(f"shoulder + elbow = {np.degrees(q[1] + q[2]):.3f} deg puts the passive gripper "
                                  f"link at {np.degrees(q[3]):.3f} deg, outside [{np.degrees(lo):.1f}, "
                                  f"{np.degrees(hi):.1f}] deg (Table 3)", joint=3, value=float(q[3]),
                                  qlim=(float(lo), float(hi)))
        return q

    def sample_workspace(self, n, seed=None, return_q=False):
        """``n`` random gripper positions (n, 3) m reached with the gripper link horizontal (and their q (n, 4)).

        Joints 1-3 are drawn uniformly inside Table 3's ranges; draws whose joint 4 (eq 15) leaves its
        range are rejected.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import desktop_arm
        >>> arm = desktop_arm()
        >>> p, q = arm.sample_workspace(100, seed=0, return_q=True)
        >>> Q, ok = arm.ikine_geometric(p, errors="mask")           # every sample is reachable
        >>> p.shape, bool(ok.all()), bool(np.allclose(arm.tool_position(Q), p))
        ((100, 3), True, True)
        """
        rng = np.random.default_rng(seed)
        lo, hi = self.qlim
        out = np.empty((0, 4))
        while len(out) < n:
            m = max(2 * (n - len(out)), 64)
            q = lo + (hi - lo) * rng.random((m, 4))
            q[:, 3] = np.pi / 2 - q[:, 1] - q[:, 2]
            out = np.concatenate([out, q[(q[:, 3] >= lo[3]) & (q[:, 3] <= hi[3])]])
        q = out[:n]
        p = self.fkine(q)[:, :3, 3]
        return (p, q) if return_q else p


def desktop_arm():
    """[DesktopArm]'s arm with Table 3's dimensions; ``qr`` is (0, 45, 75, -30) deg.

    Examples
    --------
    >>> from labkit import rounded
    >>> from labkit.robots import desktop_arm
    >>> arm = desktop_arm()
    >>> rounded(arm.fkine(arm.qr)[:3, 3], 4)              # gripper centre in the ready pose (m)
    array([0.3076, 0.    , 0.122 ])
    """
    return DesktopArm()
