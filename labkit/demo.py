"""``labkit demo``: the course's end-to-end job, simulated on a laptop or a Pi.

1. Kinematics of the three robots: FK/IK results, each checked by forward kinematics.
2. [ParallelScara]'s sorting cell: synthetic camera -> detection -> crops -> defect classifier
   (ONNX through OpenCV, no torch) -> the parallel SCARA on mock GPIO sorts good and
   defective parts into two trays.
3. Offline HTML: the three robots animated, and a replay of the sorting run.
"""

import os

import numpy as np


def add_parser(sub):
    p = sub.add_parser("demo", help="kinematics of the three robots, then the simulated pick-and-sort cell")
    p.add_argument("--seed", type=int, default=0, help="seed of the random targets and the worktable (default 0)")
    p.add_argument("--out", metavar="DIR", default="labkit-demo",
                   help="folder for the offline HTML views (default ./labkit-demo)")
    p.add_argument("--no-html", action="store_true", help="print only, write no HTML")
    p.add_argument("--parts", type=int, default=8, help="parts on the worktable (default 8)")
    p.add_argument("--kinematics-only", action="store_true", help="skip the sorting cell")
    p.set_defaults(func=run)


def _fmt(v, scale=1.0, nd=1):
    return "(" + ", ".join(f"{x * scale:.{nd}f}" for x in np.atleast_1d(v)) + ")"


def kinematics_report(seed):
    from labkit.robots import ParallelScara, desktop_arm, panda

    print("== 1. Kinematics of the three course robots\n")
    arm = desktop_arm()
    print("Desktop 3-DOF arm ([DesktopArm], Table 3; geometric IK eqs 8-15 with the arccos fix)")
    P = arm.sample_workspace(5, seed=seed)
    Q = arm.ikine_geometric(P)
    err = np.linalg.norm(arm.fkine(Q)[:, :3, 3] - P, axis=1)
    for p, q, e in zip(P, Q, err):
        print(f"  target {_fmt(p, 1000)} mm -> q {_fmt(np.degrees(q))} deg, FK error {e:.1e} m")
    far = np.array([0.6, 0.0, 0.1])
    try:
        arm.ikine_geometric(far)
    except ValueError as exc:
        print(f"  target {_fmt(far, 1000)} mm -> refused: {exc}")

    pa = panda()
    print("\nFranka Emika Panda ([PandaHandover], modified DH): numerical IK, verified by FK")
    T = pa.fkine(pa.random_q(5, seed=seed))
    res = pa.ikine(T, seed=seed)
    for Ti, q, ok, r in zip(T, res.q, res.success, res.residual):
        print(f"  pose at {_fmt(Ti[:3, 3], 1000)} mm -> q {_fmt(q, nd=3)} rad, "
              f"{'success' if ok else 'FAILED'} (residual {r:.1e})")

    sc = ParallelScara()
    print("\nParallel SCARA ([ParallelScara], IK eq 1, FK by circle intersection)")
    P = np.vstack([sc.home, sc.sample_workspace(4, seed=seed)])
    phi = sc.ikine(P)
    back = sc.fkine(phi)
    for p, f, b in zip(P, phi, back):
        print(f"  TCP {_fmt(p, 1000)} mm -> (phi_L, phi_R) {_fmt(np.degrees(f))} deg, "
              f"FK error {np.linalg.norm(b - p):.1e} m")
    print("\nAll results above were checked by forward kinematics.")
    return bool(np.all(res.success))


def run(args):
    ok = kinematics_report(args.seed)
    html_dir = None if args.no_html else args.out
    if html_dir:
        os.makedirs(html_dir, exist_ok=True)
    if not args.kinematics_only:
        from labkit.hardware.configs import robot_config
        from labkit.learn.sorting import run_sorting_demo

        print("\n== 2. [ParallelScara]'s sorting cell: camera -> detection -> classifier -> SCARA (mock GPIO)\n")
        summary = run_sorting_demo(seed=args.seed, n_parts=args.parts, robot_config=robot_config("parallel_scara"),
                                   html=os.path.join(html_dir, "sorting.html") if html_dir else None)
        print(summary.table())
        ok = ok and not summary.errors and summary.placed == summary.found > 0
    if html_dir:
        from labkit.viz import demo_html

        path = demo_html(os.path.join(html_dir, "robots.html"))
        print(f"\n== 3. Offline 3-D views in {html_dir}/: robots.html (the three robots animated)"
              + ("" if args.kinematics_only else ", sorting.html (the sorting run replayed)"))
        print(f"   open {os.path.abspath(path)} in a browser; no network needed")
    return 0 if ok else 1
