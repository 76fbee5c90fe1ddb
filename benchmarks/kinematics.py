"""Kinematics speed and accuracy: labkit next to roboticstoolbox-python, measured in the same run.

    .venv/bin/python benchmarks/kinematics.py [--ik-targets 200] [--analytic 1000000] [--fk-only]

Targets (checked and printed in the table): batched Panda FK <= 1 us/config;
one-configuration Panda FK no slower than roboticstoolbox's C ``ets().fkine``.

Success is *verified* for every solver the same way: FK (labkit's, which the
tests check against roboticstoolbox) at the returned q against the target,
position within 1e-6 m and rotation within 1e-6 rad, and q inside qlim.
"""

import argparse
import time

import numpy as np

from labkit.kinematics import pose_error
from labkit.robots import ParallelScara, desktop_arm, panda

# roboticstoolbox stops at E = e^T e / 2 < tol (default 1e-6, i.e. errors up to ~1.4 mm);
# 1e-12 asks it for the same ~1e-6 accuracy that the verification below checks.
RTB_TOL = 1e-12


def best_of(fn, repeat=3):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def verified(pa, T, Q):
    Q = np.asarray(Q, dtype=float)
    ok = np.isfinite(Q).all(axis=1)
    err = np.full((len(T), 6), np.inf)
    err[ok] = pose_error(T[ok], pa.fkine(Q[ok]))
    return ok & (np.abs(err) <= 1e-6).all(axis=1) & pa.within_limits(np.where(ok[:, None], Q, 0))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ik-targets", type=int, default=200)
    ap.add_argument("--analytic", type=int, default=1_000_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--fk-only", action="store_true", help="measure forward kinematics only")
    args = ap.parse_args()
    rows = []
    pa = panda()
    try:
        import roboticstoolbox as rtb
        ref = rtb.models.DH.Panda()
        ref.tool = np.eye(4)
        ets = ref.ets()
    except ImportError:
        rtb = None

    # -- forward kinematics ------------------------------------------------------
    Q = pa.random_q(10_000, seed=args.seed)
    t = best_of(lambda: pa.fkine(Q), 7) / len(Q) * 1e6
    rows.append(("Panda FK, batch of 10 000", "labkit fkine", f"{t:.2f} us/config",
                 f"target <= 1 us/config: {'met' if t <= 1.0 else 'MISSED'}"))
    if rtb:
        n = 1000
        t = best_of(lambda: ref.fkine(Q[:n]), 1)
        rows.append(("", "rtb DHRobot.fkine", f"{t / n * 1e6:.2f} us/config", "(1 000 configs)"))
        t = best_of(lambda: ets.fkine(Q))
        rows.append(("", "rtb ets().fkine (C)", f"{t / len(Q) * 1e6:.2f} us/config", ""))
    # one configuration per call, 200 different ones, each solver on the same list
    qs = list(Q[:200])
    reps = 10

    def per_call(fn):
        return best_of(lambda: [fn(q) for _ in range(reps) for q in qs], 5) / (reps * len(qs)) * 1e6

    t1 = per_call(pa.fkine)
    worst = max(np.abs(pa.fkine(q) - T).max() for q, T in zip(qs, pa.fkine(np.asarray(qs))))
    single = ["Panda FK, one config", "labkit fkine", f"{t1:.1f} us/call", f"max |one - batched| {worst:.0e}"]
    rows.append(tuple(single))
    if rtb:
        tc = per_call(ets.fkine)
        single[3] += f"; target <= rtb C: {'met' if t1 <= tc else 'MISSED'} ({tc / t1:.1f}x faster)"
        rows[-1] = tuple(single)
        rows.append(("", "rtb ets().fkine (C)", f"{tc:.1f} us/call", ""))
        rows.append(("", "rtb DHRobot.fkine", f"{per_call(ref.fkine):.1f} us/call", ""))
    if args.fk_only:
        return _print(rows)

    # -- numerical IK -------------------------------------------------------------
    N = args.ik_targets
    T = pa.fkine(pa.random_q(N, seed=args.seed + 1))
    single_q, single_t = [], []
    for i in range(N):
        t0 = time.perf_counter()
        r = pa.ikine(T[i], seed=i)
        single_t.append(time.perf_counter() - t0)
        single_q.append(r.q)
    ok = verified(pa, T, single_q)
    rows.append((f"Panda IK, {N} random poses", "labkit ikine, one at a time",
                 f"{np.median(single_t) * 1e3:.2f} ms median", f"verified {ok.mean() * 100:.1f} %"))
    t0 = time.perf_counter()
    res = pa.ikine(T, seed=args.seed)
    tb = time.perf_counter() - t0
    ok = verified(pa, T, res.q)
    agree = np.mean(ok == res.success) * 100
    rows.append(("", "labkit ikine, one batched call", f"{tb / N * 1e3:.3f} ms/target",
                 f"verified {ok.mean() * 100:.1f} % (flag agrees {agree:.0f} %)"))
    if rtb:
        qs, ts, claimed = [], [], []
        for i in range(N):
            t0 = time.perf_counter()
            sol = ref.ikine_LM(T[i], seed=i, tol=RTB_TOL)
            ts.append(time.perf_counter() - t0)
            qs.append(sol.q)
            claimed.append(bool(sol.success))
        ok = verified(pa, T, qs)
        rows.append(("", "rtb ikine_LM (Python)", f"{np.median(ts) * 1e3:.2f} ms median",
                     f"verified {ok.mean() * 100:.1f} % (claims {np.mean(claimed) * 100:.1f} %)"))
        qs, claimed = [], []
        t0 = time.perf_counter()
        for i in range(N):
            sol = ets.ik_LM(T[i], tol=RTB_TOL)
            qs.append(sol.q)
            claimed.append(bool(sol.success))
        tc = time.perf_counter() - t0
        ok = verified(pa, T, qs)
        rows.append(("", "rtb ets().ik_LM (C++)", f"{tc / N * 1e3:.3f} ms/target",
                     f"verified {ok.mean() * 100:.1f} % (claims {np.mean(claimed) * 100:.1f} %)"))

    # -- analytic IK throughput -------------------------------------------------------
    M = args.analytic
    arm = desktop_arm()
    P = arm.sample_workspace(M, seed=args.seed)
    t = best_of(lambda: arm.ikine_geometric(P, errors="mask"), 1)
    q, okm = arm.ikine_geometric(P, errors="mask")
    err = np.abs(arm.fkine(q[okm])[:, :3, 3] - P[okm]).max()
    rows.append((f"Desktop arm geometric IK, {M:,}", "labkit ikine_geometric",
                 f"{M / t / 1e6:.2f} M targets/s", f"max FK error {err:.1e} m"))
    sc = ParallelScara()
    P = sc.sample_workspace(M, seed=args.seed)
    t = best_of(lambda: sc.ikine_geometric(P), 1)
    err = np.abs(sc.fkine(sc.ikine_geometric(P)) - P).max()
    rows.append((f"SCARA IK eq 1, {M:,}", "labkit ParallelScara.ikine_geometric",
                 f"{M / t / 1e6:.2f} M targets/s", f"max FK error {err:.1e} m"))

    _print(rows)


def _print(rows):
    widths = [max(len(r[i]) for r in rows + [("case", "solver", "speed", "accuracy")]) for i in range(4)]
    line = "  ".join(f"{{:<{w}}}" for w in widths)
    print(line.format("case", "solver", "speed", "accuracy"))
    print(line.format(*("-" * w for w in widths)))
    for r in rows:
        print(line.format(*r))


if __name__ == "__main__":
    main()
