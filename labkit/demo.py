"""``labkit demo``: forward and inverse kinematics of the three robots, printed as a short report."""

import numpy as np


def add_parser(sub):
    p = sub.add_parser("demo", help="print FK/IK results for the desktop arm, the Panda and the parallel SCARA")
    p.add_argument("--seed", type=int, default=0, help="seed of the random targets (default 0)")
    p.add_argument("--html", metavar="PATH", help="also write an offline 3-D animation of the three robots "
                                                 "(needs the viz extra)")
    p.set_defaults(func=run)


def _fmt(v, scale=1.0, nd=1):
    return "(" + ", ".join(f"{x * scale:.{nd}f}" for x in np.atleast_1d(v)) + ")"


def run(args):
    from labkit.robots import ParallelScara, desktop_arm, panda

    seed = args.seed
    print("labkit demo: kinematics of the three course robots\n")

    arm = desktop_arm()
    print("Desktop 3-DOF arm (seed 000, Table 3; geometric IK eqs 8-15 with the arccos fix)")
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
    print("\nFranka Emika Panda (seed 001, modified DH): numerical IK, verified by FK")
    T = pa.fkine(pa.random_q(5, seed=seed))
    res = pa.ikine(T, seed=seed)
    for Ti, q, ok, r in zip(T, res.q, res.success, res.residual):
        print(f"  pose at {_fmt(Ti[:3, 3], 1000)} mm -> q {_fmt(q, nd=3)} rad, "
              f"{'success' if ok else 'FAILED'} (residual {r:.1e})")

    sc = ParallelScara()
    print("\nParallel SCARA (seed 002, IK eq 1, FK by circle intersection)")
    P = np.vstack([sc.home, sc.sample_workspace(4, seed=seed)])
    phi = sc.ikine(P)
    back = sc.fkine(phi)
    for p, f, b in zip(P, phi, back):
        print(f"  TCP {_fmt(p, 1000)} mm -> (phi_L, phi_R) {_fmt(np.degrees(f))} deg, "
              f"FK error {np.linalg.norm(b - p):.1e} m")
    print("\nAll results above were checked by forward kinematics.")
    if args.html:
        from labkit.viz import demo_html

        print(f"\n3-D animation of the three robots written to {demo_html(args.html)} (opens offline)")
    return 0
