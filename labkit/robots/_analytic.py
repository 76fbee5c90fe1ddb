"""Shared bookkeeping for the analytic IK solvers: per-target failures, raise or mask, or a verified IKResult."""

import numpy as np

from labkit.errors import InputError, JointLimitError, UnreachableError
from labkit.kinematics import IKResult
from labkit.printing import rounded


class Failures:
    """Collects, per target, the first reason it failed (unreachable, or a joint outside its range)."""

    def __init__(self, n_targets):
        self.failed = np.zeros(n_targets, dtype=bool)
        self.first = None  # (index, exception) of the lowest failing index
        self._rules = []   # (targets newly failed, make_error), in the order the checks ran

    def add(self, bad, make_error):
        """Mark targets ``bad`` (bool array) as failed; ``make_error(i)`` builds the exception for target i."""
        new = bad & ~self.failed
        if new.any():
            i = int(np.nonzero(new)[0][0])
            if self.first is None or i < self.first[0]:
                self.first = (i, make_error(i))
            self.failed |= new
            self._rules.append((new, make_error))

    def error(self, i):
        """The exception of the first check target ``i`` failed (None when it did not fail)."""
        for new, make_error in self._rules:
            if new[i]:
                return make_error(i)
        return None

    def finish(self, q, single, errors):
        """Return ``q`` (errors='raise': raise if any failed) or ``(q, ok)`` (errors='mask')."""
        if errors not in ("raise", "mask"):
            raise InputError(f"errors must be 'raise' or 'mask'; got {errors!r}")
        if errors == "raise" and self.failed.any():
            i, exc = self.first
            n_bad = int(self.failed.sum())
            if not single:
                exc.args = (f"{exc.args[0]} [target {i}; {n_bad} of {len(self.failed)} targets failed; "
                            f"pass errors='mask' for a per-target mask]",)
            exc.mask = self.failed[0] if single else self.failed.copy()
            raise exc
        q = q.copy()
        q[self.failed] = np.nan
        ok = ~self.failed
        if errors == "mask":
            return (q[0], bool(ok[0])) if single else (q, ok)
        return q[0] if single else q


def limit_error(robot, joint, value, lo, hi, unit="deg"):
    """JointLimitError naming the joint, the needed value and the allowed range."""
    if unit == "deg":
        msg = (f"{robot}: target needs joint {joint + 1} = {np.degrees(value):.2f} deg "
               f"({value:.4f} rad), outside its range [{np.degrees(lo):.1f}, {np.degrees(hi):.1f}] deg")
    else:
        msg = f"{robot}: target needs joint {joint + 1} = {value:.4f} rad, outside its range [{lo:.4f}, {hi:.4f}] rad"
    return JointLimitError(msg, joint=joint, value=float(value), qlim=(float(lo), float(hi)))


def reach_error(robot, p, dist, lo, hi, what="distance"):
    return UnreachableError(
        f"{robot}: target {rounded(p, 6).tolist()} m is out of reach: {what} {dist:.4f} m, "
        f"reachable {lo:.4f} to {hi:.4f} m"
    )


def point_result(model, P, q, fails, single, tol):
    """The :class:`IKResult` of closed-form answers ``q`` (N, n) to point targets ``P`` (N, k).

    ``success`` is verified, never assumed: the target did not fail in ``fails``, ``model.tool_position``
    of the answer lands within ``tol`` metres of it, and the answer lies inside ``model.qlim``. Failed
    rows of ``q`` are NaN; ``iterations`` 0 and ``searches`` 1 (closed form).
    """
    ok = ~fails.failed
    q = np.where(ok[:, None], q, np.nan)
    reason = np.array([("converged" if k else str(fails.error(i))) for i, k in enumerate(ok)], dtype=object)
    residual = np.full(len(P), np.inf)
    if ok.any():
        residual[ok] = np.linalg.norm(model.tool_position(q[ok]) - P[ok], axis=-1)
    lo, hi = model.qlim
    inside = ((q >= lo - 1e-9) & (q <= hi + 1e-9)).all(axis=1)
    for i in np.nonzero(ok & ~inside)[0]:
        ok[i], reason[i] = False, f"the answer {rounded(q[i], 6).tolist()} rad leaves the joint ranges"
    for i in np.nonzero(ok & (residual > tol))[0]:
        ok[i], reason[i] = False, f"the answer's tool position misses the target by {residual[i]:.3g} m"
    if single:
        return IKResult(q[0], bool(ok[0]), 0, 1, float(residual[0]), str(reason[0]))
    return IKResult(q, ok, np.zeros(len(P), int), np.ones(len(P), int), residual, reason.astype(str))
