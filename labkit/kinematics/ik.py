"""Numerical inverse kinematics for any :class:`~labkit.kinematics.chain.Chain`.

Levenberg-Marquardt with error-dependent damping in the manner of Sugihara
(``lambda = s E + lambda_bar``, ``E = e^T W e / 2``), vectorised over a batch
of targets. The solver iterates *candidates* (a target and a configuration)
all at once:

- a small batch starts ``restart_width`` candidates per target (rounds, not
  arithmetic, bound its cost), a large one starts one per target;
- a candidate that has converged solves its target and retires its siblings;
- a candidate still far off (E > 1e-2) after a quarter of ``ilimit`` is
  dropped, one that reaches ``ilimit`` is dropped unless it is already close
  (E < 1e-8: slow linear convergence near a singular pose), then up to
  ``4 * ilimit``;
- a target left without candidates restarts with twice as many as the time
  before (random inside ``qlim``; the first one warm-started from the answer
  of the nearest solved target), up to ``slimit`` starts in all.

Joint limits are enforced by projection after each step (revolute joints
first wrapped by 2*pi towards the middle of their range). Success is decided
afterwards, independently, by calling ``chain.fkine`` at the answer and
comparing with the target, and by checking ``qlim``: it is never taken from
the solver's own bookkeeping.
"""

from dataclasses import dataclass

import numpy as np

from labkit._checks import as_point_batch, as_transforms
from labkit.errors import InputError
from labkit.kinematics.rotations import rotvec_from_matrix

__all__ = ["IKResult", "ikine_lm", "pose_error"]


@dataclass
class IKResult:
    """Result of a numerical or closed-form IK solve: one target, or a batch along axis 0.

    ``bool(result)`` is True when every target succeeded.

    Parameters
    ----------
    q : ndarray, (n,) or (N, n)
        Joint values found (the best iterate where a target failed).
    success : bool or ndarray of bool, (N,)
        FK at ``q`` matches the target within ``ptol``/``rtol`` on the masked components and ``q``
        lies inside ``qlim``, verified after solving.
    iterations, searches : int or ndarray (N,)
        LM steps taken, and starting configurations tried (1: the first start converged).
    residual : float or ndarray (N,)
        Norm of the masked pose error at ``q`` (m and rad mixed, as weighted).
    reason : str or ndarray of str (N,)
        ``"converged"``, or what failed.

    Examples
    --------
    >>> from labkit.robots import desktop_arm
    >>> res = desktop_arm().ikine([0.25, 0.05, 0.15], seed=0)          # a position target, m
    >>> res.success, res.reason, bool(res)
    (True, 'converged', True)
    """

    q: np.ndarray
    success: object
    iterations: object
    searches: object
    residual: object
    reason: object

    def __bool__(self):
        return bool(np.all(self.success))


def pose_error(T_target, T):
    """Pose error (..., 6), world frame: position (m), then the rotation vector of R_t R^T (rad).

    Parameters
    ----------
    T_target, T : ndarray, shape (..., 4, 4)
        Target and actual pose(s), broadcastable.

    Returns
    -------
    ndarray, shape (..., 6)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit import rounded
    >>> from labkit.kinematics import make_pose, pose_error, rotz
    >>> target = make_pose(rotz(0.1), [0.01, 0.0, 0.0])          # 1 cm along x, 0.1 rad about z
    >>> rounded(pose_error(target, np.eye(4)), 4)
    array([0.01, 0.  , 0.  , 0.  , 0.  , 0.1 ])
    """
    e = np.empty(T.shape[:-2] + (6,))
    e[..., :3] = T_target[..., :3, 3] - T[..., :3, 3]
    e[..., 3:] = rotvec_from_matrix(T_target[..., :3, :3] @ np.swapaxes(T[..., :3, :3], -1, -2))
    return e


def _targets(T):
    """Target(s) as (N, 4, 4) plus (single, position_only)."""
    a = np.asarray(T, dtype=float) if not isinstance(T, np.ndarray) else T
    if a.shape[-1:] == (3,) and a.ndim in (1, 2):
        p, single = as_point_batch(a, "target position", 3)
        Tt = np.broadcast_to(np.eye(4), (p.shape[0], 4, 4)).copy()
        Tt[:, :3, 3] = p
        return Tt, single, True
    Tt, single = as_transforms(a, "target pose")
    return Tt, single, False


def _project(chain, q, lo, hi, mid):
    """Wrap revolute joints by 2*pi towards the middle of their range, then clip to qlim."""
    rev = chain.revolute & np.isfinite(mid)
    if rev.any():
        q[:, rev] -= 2 * np.pi * np.round((q[:, rev] - mid[rev]) / (2 * np.pi))
    np.clip(q, lo, hi, out=q)
    return q


def _nearest(Ta, Tb, chunk=256):
    """Index into Tb of the pose nearest each pose of Ta (position in m + 0.1 m per rad of rotation)."""
    out = np.empty(len(Ta), dtype=int)
    for i in range(0, len(Ta), chunk):
        A = Ta[i:i + chunk]
        dp = np.linalg.norm(A[:, None, :3, 3] - Tb[None, :, :3, 3], axis=-1)
        cos = (np.einsum("aij,bij->ab", A[:, :3, :3], Tb[:, :3, :3]) - 1) / 2
        out[i:i + chunk] = np.argmin(dp + 0.1 * np.arccos(np.clip(cos, -1, 1)), axis=1)
    return out


def _random_start(chain, rng, count, joint_limits):
    if joint_limits:
        return chain.random_q(count, seed=rng)
    return rng.uniform(-np.pi, np.pi, (count, chain.n))


def ikine_lm(chain, T, q0=None, mask=None, ilimit=30, slimit=100, tol=1e-14,
             ptol=1e-6, rtol=1e-6, lambda_bar=1e-5, lambda_scale=0.1, seed=None, joint_limits=True, restart_width=4):
    """Joint values that put the chain's tool at the target pose(s) (the module docstring's solver).

    Parameters
    ----------
    chain : Chain
        The robot, e.g. :func:`labkit.robots.panda`.
    T : array_like, (4, 4) / (N, 4, 4) poses, or (3,) / (N, 3) positions (m)
        A position target solves for position only (unless ``mask`` says otherwise).
    q0 : array_like (n,) or (N, n), optional
        First guess; later searches start at random. Default: random inside ``qlim``.
    mask : array_like (6,), optional
        Weights of the (x, y, z, rx, ry, rz) errors, zero to ignore one; default all ones for poses,
        ``[1, 1, 1, 0, 0, 0]`` for positions.
    ilimit, slimit : int
        Iterations per search, and searches (random restarts) per target.
    tol : float
        A search also stops once E = e^T W e / 2 is below ``tol``; it normally stops earlier, when
        every masked error component is within half of ``ptol``/``rtol``.
    ptol, rtol : float
        The position (m) and rotation-vector (rad) errors that ``success`` accepts.
    lambda_bar, lambda_scale : float
        Damping ``lambda = lambda_scale * E + lambda_bar`` (Sugihara 2011 uses scale 1; 0.1 converges
        in fewer steps from random starts on the Panda).
    seed : int or None
        Seed of the random restarts.
    joint_limits : bool
        Enforce ``qlim`` while solving and when verifying.
    restart_width : int
        Random starts tried side by side when a target's current ones stall.

    Returns
    -------
    IKResult
        Scalars for a single target, arrays of length N for a batch. An unreachable target does not
        raise: its ``success`` is False and ``reason`` says why.

    Examples
    --------
    Three position targets for the desktop arm, the last one 1 m away (out of reach):

    >>> import numpy as np
    >>> from labkit.kinematics import ikine_lm
    >>> from labkit.robots import desktop_arm
    >>> arm = desktop_arm()
    >>> targets = np.array([[0.25, 0.05, 0.15], [0.20, -0.10, 0.10], [1.0, 0.0, 0.0]])   # m
    >>> res = ikine_lm(arm, targets, seed=0)
    >>> res.success
    array([ True,  True, False])
    >>> print(res.reason[2])
    no solution within tolerance after the allowed searches (slimit=100, ilimit=30)
    """
    Tt, single, position_only = _targets(T)
    N, n = Tt.shape[0], chain.n
    if mask is None:
        mask = [1, 1, 1, 0, 0, 0] if position_only else [1] * 6
    w = np.asarray(mask, dtype=float)
    if w.shape != (6,) or not np.isfinite(w).all() or (w < 0).any() or not w.any():
        raise InputError(f"mask must be 6 non-negative finite weights, not all zero; got {mask!r}")
    for name, v in (("ilimit", ilimit), ("slimit", slimit)):
        if int(v) != v or v < 1:
            raise InputError(f"{name} must be a positive integer; got {v!r}")
    rng = np.random.default_rng(seed)
    comp_tol = np.array([ptol] * 3 + [rtol] * 3)
    lim = chain.qlim if joint_limits else np.full((2, n), [[-np.inf], [np.inf]])
    lo, hi = lim
    mid = (lo + hi) / 2

    if q0 is None:
        q_start = _random_start(chain, rng, N, joint_limits)
    else:
        q0a, _ = as_point_batch(q0, "q0", n)
        if q0a.shape[0] not in (1, N):
            raise InputError(f"q0 must have shape ({n},) or ({N}, {n}) for {N} targets; got {q0a.shape}")
        q_start = np.broadcast_to(q0a, (N, n)).copy()

    # Candidates: (target index, configuration, iterations in this search). Every
    # target starts with one; a target whose candidates all stalled gets
    # ``restart_width`` new random ones at once, so restarts cost rounds in
    # parallel rather than one after another.
    # Small batches are bound by rounds, not arithmetic: they start wide at once.
    width0 = restart_width if N * restart_width <= 64 else 1
    ct = np.repeat(np.arange(N), width0)
    cq = np.repeat(q_start, width0, axis=0)
    if width0 > 1:
        extra = np.ones(len(ct), dtype=bool)
        extra[::width0] = False
        cq[extra] = _random_start(chain, rng, int(extra.sum()), joint_limits)
    cq = _project(chain, cq, lo, hi, mid)
    cit = np.zeros(len(ct), dtype=int)
    q = _project(chain, q_start.copy(), lo, hi, mid)  # answer per target (best seen where it failed)
    best_E = np.full(N, np.inf)
    solved = np.zeros(N, dtype=bool)
    iters = np.zeros(N, dtype=int)
    searches = np.full(N, width0)
    restarts = np.zeros(N, dtype=int)
    eye = np.eye(n)
    while ct.size:
        J, Te = chain._jacob0_and_pose(cq)
        e = pose_error(Tt[ct], Te)
        E = 0.5 * np.einsum("ki,i,ki->k", e, w, e)
        better = E < best_E[ct]
        if better.any():  # remember each target's best iterate (what a failure reports)
            order = np.argsort(-E[better])  # so the smallest E is written last
            rows, tq = ct[better][order], cq[better][order]
            q[rows], best_E[rows] = tq, E[better][order]
        conv = (E < tol) | ((np.abs(e) <= 0.5 * comp_tol) | (w == 0)).all(axis=1)
        if conv.any():
            solved[ct[conv]] = True
        # a candidate stops at ilimit unless it is already close (slow, linear convergence
        # near a singular pose), which may go on to 4 * ilimit; one still far off after
        # a quarter of ilimit is dropped early (it rarely converges)
        live = (~solved[ct] & ((cit < ilimit) | ((E < 1e-8) & (cit < 4 * ilimit)))
                & ~((cit == max(ilimit // 4, 1)) & (E > 1e-2)))
        # targets left with no live candidate restart (up to slimit searches)
        present = np.bincount(ct, minlength=N) > 0
        orphan = np.nonzero(present & ~solved & (np.bincount(ct[live], minlength=N) == 0)
                            & (searches < slimit))[0]
        ct, cq, cit, J, e, E = ct[live], cq[live], cit[live], J[live], e[live], E[live]
        if ct.size:
            JtW = np.swapaxes(J, 1, 2) * w
            A = JtW @ J + (lambda_scale * E + lambda_bar)[:, None, None] * eye
            g = np.einsum("kij,kj->ki", JtW, e)
            dq = np.linalg.solve(A, g[..., None])[..., 0]
            cq = _project(chain, cq + dq, lo, hi, mid)
            cit += 1
            np.add.at(iters, ct, 1)
        if orphan.size:
            # each further restart of the same target doubles its width: hard targets get
            # many parallel starts within a few rounds instead of a long sequential tail
            k = np.minimum(restart_width * 2 ** np.minimum(restarts[orphan], 8), slimit - searches[orphan])
            restarts[orphan] += 1
            new_t = np.repeat(orphan, k)
            new_q = _random_start(chain, rng, new_t.size, joint_limits)
            done = np.nonzero(solved)[0]
            if done.size:
                # warm start: the first new candidate of each target starts from the
                # answer of the nearest solved target (targets in a batch are often related)
                first = np.concatenate([[0], np.cumsum(k)[:-1]])
                new_q[first] = q[done[_nearest(Tt[orphan], Tt[done])]]
            searches[orphan] += k
            ct = np.concatenate([ct, new_t])
            cq = np.concatenate([cq, new_q])
            cit = np.concatenate([cit, np.zeros(new_t.size, dtype=int)])

    # independent verification through the public FK
    Tq = chain.fkine(q)
    Tq = Tq[None] if Tq.ndim == 2 else Tq
    err = pose_error(Tt, Tq)
    pose_ok = ((np.abs(err) <= comp_tol) | (w == 0)).all(axis=1)
    in_lim = ((q >= lim[0] - 1e-12) & (q <= lim[1] + 1e-12)).all(axis=1)
    success = pose_ok & in_lim
    residual = np.sqrt(np.einsum("ki,i,ki->k", err, w, err))
    reason = np.where(success, "converged",
                      np.where(~in_lim, "outside joint limits",
                               f"no solution within tolerance after the allowed searches "
                               f"(slimit={slimit}, ilimit={ilimit})"))
    if single:
        return IKResult(q[0], bool(success[0]), int(iters[0]), int(searches[0]),
                        float(residual[0]), str(reason[0]))
    return IKResult(q, success, iters, searches, residual, reason)
