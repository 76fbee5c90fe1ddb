"""Benchmark: labkit's DMP next to pydmps and movement_primitives, and impedance simulation speed.

Run ``python benchmarks/motion.py``. One table:

- DMP fit + rollout wall time (best of ``--repeat``), reproduction RMSE (same start and goal,
  evaluated at the demonstration's own sample times; a library that returns other times is
  interpolated linearly onto them) and, for a new goal, the distance from the goal at the
  nominal end of the movement (t = demo duration), on a 1-D and a 3-D
  demonstration of 1000 samples, all with 50 basis functions;
- simulated seconds per wall-clock second of the 2-link and the Panda impedance simulations at 1 kHz.

Conventions handled per library:

- labkit: ``DMP(n, 50).fit(t, y)``, ``rollout()`` returns the demo's own times; its weights by least
  squares (the default) and, on the row "labkit (lwr)", by locally weighted regression.
- movement_primitives: ``DMP(n, execution_time=T, dt=dt, n_weights_per_dim=50)``, ``imitate(t, y)``,
  ``open_loop()`` returns times 0, dt, ..., T (its own alpha_y = 25, beta_y = 6.25).
- pydmps: ``DMPs_discrete(n, n_bfs=50, dt=1/1000)`` maps the demo onto its own unit run time
  (demo sample k at k/(N-1)); ``rollout()`` returns the state *after* each step, i.e. at run times
  (k+1) dt, which are scaled back by the demo duration before interpolating.
"""

import argparse
import os
import time

# small matrices (a DMP's 4x4 matrix exponential, 7x7 Jacobians): BLAS threads only add contention,
# and on a busy 2-core machine they made every library several times slower. One thread for all.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402


def demo(n_dims, n=1000, duration=2.0):
    t = np.linspace(0.0, duration, n)
    s = t / duration
    base = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    cols = [0.4 * base + 0.05 * np.sin(3 * np.pi * s) * s,
            0.1 * np.sin(np.pi * s) ** 2 + 0.2 * base,
            0.3 * np.sin(np.pi * s) - 0.1 * base]
    return t, np.column_stack(cols[:n_dims])


def _best(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def run_labkit(t, y, goal, repeat, regression="lstsq"):
    from labkit.motion import DMP

    fit_s, dmp = _best(lambda: DMP(y.shape[1], n_basis=50, regression=regression).fit(t, y), repeat)
    roll_s, (tt, yy) = _best(lambda: dmp.rollout(), repeat)
    _, yg = dmp.rollout(goal=goal)
    return fit_s, roll_s, yy, yg[-1]


def run_mp(t, y, goal, repeat):
    from movement_primitives.dmp import DMP

    T = t[-1] - t[0]
    dt = T / (len(t) - 1)

    def fit():
        d = DMP(n_dims=y.shape[1], execution_time=T, dt=dt, n_weights_per_dim=50)
        d.imitate(t - t[0], y)
        d.configure(start_y=y[0], goal_y=y[-1])
        return d

    fit_s, d = _best(fit, repeat)
    roll_s, (tt, yy) = _best(lambda: d.open_loop(), repeat)
    yy = np.column_stack([np.interp(t - t[0], tt, yy[:, j]) for j in range(y.shape[1])])
    d.configure(goal_y=goal)
    _, yg = d.open_loop()
    return fit_s, roll_s, yy, yg[-1]


def run_pydmps(t, y, goal, repeat):
    import pydmps

    n = len(t)
    T = t[-1] - t[0]

    def fit():
        d = pydmps.dmp_discrete.DMPs_discrete(n_dmps=y.shape[1], n_bfs=50, dt=1.0 / n)
        d.imitate_path(y_des=y.T.copy())
        return d

    fit_s, d = _best(fit, repeat)
    roll_s, (yy, _, _) = _best(lambda: d.rollout(), repeat)
    tt = (np.arange(yy.shape[0]) + 1) * d.dt * T / d.cs.run_time
    yy = np.column_stack([np.interp(t - t[0], np.r_[0.0, tt], np.r_[y[0, j], yy[:, j]])
                          for j in range(y.shape[1])])
    d.goal = np.array(goal, dtype=float)
    yg, _, _ = d.rollout()
    return fit_s, roll_s, yy, yg[-1]


def sim_speed(duration=3.0):
    from labkit.motion import TwoLinkArm, simulate_panda, simulate_two_link
    from labkit.robots import panda

    arm = TwoLinkArm()
    t0 = time.perf_counter()
    simulate_two_link(arm, [0.3, 1.2], [0.45, 0.25], duration=duration)
    two = duration / (time.perf_counter() - t0)
    robot = panda()
    T_d = robot.fkine(robot.qr)
    T_d[:3, 3] += [0.08, -0.1, 0.05]
    t0 = time.perf_counter()
    simulate_panda(T_d, duration=duration)
    pan = duration / (time.perf_counter() - t0)
    return two, pan


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="timing repeats (best of)")
    args = ap.parse_args(argv)
    runners = {"labkit": run_labkit, "labkit (lwr)": lambda *a: run_labkit(*a, regression="lwr"),
               "movement_primitives": run_mp, "pydmps": run_pydmps}
    rows = []
    for n_dims in (1, 3):
        t, y = demo(n_dims)
        goal = y[-1] + np.array([0.2, -0.15, 0.1])[:n_dims]
        for name, fn in runners.items():
            try:
                fit_s, roll_s, yy, yend = fn(t, y, goal, args.repeat)
            except ImportError as exc:
                rows.append((f"{n_dims}-D", name, f"not installed ({exc.name})", "", "", "", ""))
                continue
            rmse = float(np.sqrt(np.mean((yy - y) ** 2)))
            gerr = float(np.linalg.norm(yend - goal))
            rows.append((f"{n_dims}-D", name, f"{fit_s * 1e3:.2f}", f"{roll_s * 1e3:.2f}",
                         f"{(fit_s + roll_s) * 1e3:.2f}", f"{rmse:.2e}", f"{gerr:.1e}"))
    two, pan = sim_speed()
    head = ("demo", "library", "fit ms", "rollout ms", "fit+rollout ms", "RMSE m", "new-goal err at T m")
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]
    line = lambda r: "  ".join(str(c).ljust(w) for c, w in zip(r, widths))  # noqa: E731
    print("DMPs: 1000-sample demonstrations, 50 basis functions (RMSE at the demo's sample times)")
    print(line(head))
    print(line(["-" * w for w in widths]))
    for r in rows:
        print(line(r))
    print()
    print("Impedance simulation at 1 kHz (simulated s per wall-clock s; goal >= 10)")
    print(f"  2-link arm, full M/C/G, eq 6.1 + gravity comp.   {two:8.1f} x real time")
    print(f"  Panda, labkit Jacobian, diagonal-inertia model    {pan:8.1f} x real time")


if __name__ == "__main__":
    main()
