"""Write the kinematics tutorials and graded labs (notebooks/0[1-3]_*, solutions/lab0[1-3]_*).

Usage::

    python tools/make_labs.py            # (re)write the six notebooks in place
    python tools/make_labs.py OUTDIR     # write them under OUTDIR/notebooks, OUTDIR/solutions
    python tools/make_labs.py --check    # exit 1 if a committed notebook differs from what this writes

Cells are built with nbformat; ids are derived from the cell's grade_id (graded
notebooks) or its position, so the JSON is the same every time. Notebooks are
written without outputs. The content is one plain function per notebook (below),
so each notebook's text reads top to bottom.

Graded cells follow nbgrader's schema 3:

- answer cell:  solution=True,  grade=False, locked=False, with ``### BEGIN SOLUTION`` / ``### END SOLUTION``
- test cell:    solution=False, grade=True,  locked=True,  points=k, visible asserts then
  ``### BEGIN HIDDEN TESTS`` / ``### END HIDDEN TESTS``
- reflection:   markdown, solution=True, grade=True, points=2 (manually graded; the model answer is the cell)
- everything else in a lab (instructions, setup, demos): read-only, solution=False, grade=False, locked=True
"""

import sys
import textwrap
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

ROOT = Path(__file__).resolve().parents[1]

KERNELSPEC = {"name": "python3", "display_name": "Python 3", "language": "python"}
LANGUAGE_INFO = {"name": "python", "file_extension": ".py", "mimetype": "text/x-python",
                 "pygments_lexer": "ipython3", "codemirror_mode": {"name": "ipython", "version": 3},
                 "nbconvert_exporter": "python"}


def _src(text):
    return textwrap.dedent(text).strip("\n")


def join(*parts):
    """Code made of separately indented pieces, each dedented, one blank line pair between them."""
    return "\n\n\n".join(_src(p) for p in parts)


class Builder:
    """Collects the cells of one notebook; ``graded`` adds nbgrader metadata."""

    def __init__(self, prefix, graded):
        self.prefix = prefix
        self.graded = graded
        self.cells = []
        self._n = 0

    def _auto_id(self, kind):
        self._n += 1
        return f"{self.prefix}-{kind}-{self._n:02d}"

    def _meta(self, grade_id, grade, solution, locked, points=None):
        meta = {"schema_version": 3, "grade_id": grade_id, "grade": grade, "solution": solution,
                "locked": locked, "task": False}
        if grade:
            meta["points"] = points
        return {"nbgrader": meta}

    def _add(self, cell, cid, meta=None):
        cell["id"] = cid
        if meta:
            cell["metadata"].update(meta)
        self.cells.append(cell)

    # plain / read-only cells
    def md(self, text):
        cid = self._auto_id("md")
        meta = self._meta(cid, False, False, True) if self.graded else None
        self._add(new_markdown_cell(_src(text)), cid, meta)

    def code(self, text):
        cid = self._auto_id("code")
        meta = self._meta(cid, False, False, True) if self.graded else None
        self._add(new_code_cell(_src(text)), cid, meta)

    # graded cells
    def answer(self, grade_id, text):
        assert self.graded
        src = _src(text)
        assert src.count("### BEGIN SOLUTION") == 1 and src.count("### END SOLUTION") == 1, grade_id
        self._add(new_code_cell(src), grade_id, self._meta(grade_id, False, True, False))

    def test(self, grade_id, points, visible, hidden):
        assert self.graded
        src = _src(visible) + "\n\n### BEGIN HIDDEN TESTS\n" + _src(hidden) + "\n### END HIDDEN TESTS"
        self._add(new_code_cell(src), grade_id, self._meta(grade_id, True, False, True, points))

    def written(self, grade_id, points, model_answer):
        assert self.graded
        self._add(new_markdown_cell(_src(model_answer)), grade_id,
                  self._meta(grade_id, True, True, False, points))

    def notebook(self):
        nb = new_notebook(cells=self.cells)
        nb.metadata["kernelspec"] = dict(KERNELSPEC)
        nb.metadata["language_info"] = dict(LANGUAGE_INFO)
        nbformat.validate(nb)
        return nb


# Shared bits of the graded labs ---------------------------------------------------------------
RAISES_HELPER = '''
def expect_raises(exc_type, fn, *args, **kwargs):
    """Call fn(*args, **kwargs); return the exception if it is an exc_type, else fail the test."""
    try:
        fn(*args, **kwargs)
    except exc_type as exc:
        return exc
    raise AssertionError(f"{getattr(fn, '__name__', fn)} should raise {exc_type.__name__} here")
'''


# ---------------------------------------------------------------------------------------------
# 01 frames and DH: tutorial
# ---------------------------------------------------------------------------------------------
STICK_FIGURE = r'''
def draw_frames(ax, frames, label, color):
    """3-D stick figure: joint origins of a chain joined by straight links, plus the tool z axis."""
    P = frames[:, :3, 3]
    ax.plot(P[:, 0], P[:, 1], P[:, 2], "-o", color=color, label=label, lw=2, ms=4)
    z = frames[-1, :3, 2] * 0.05
    ax.quiver(*P[-1], *z, color=color, lw=1)


def set_equal_3d(ax, points):
    """Equal scale on the three axes (matplotlib does not do this by itself)."""
    pts = np.asarray(points).reshape(-1, 3)
    centre = (pts.max(0) + pts.min(0)) / 2
    half = (pts.max(0) - pts.min(0)).max() / 2 + 0.02
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(max(0, centre[2] - half), centre[2] + half)
    ax.set_xlabel("x (m)"); ax.set_ylabel("y (m)"); ax.set_zlabel("z (m)")
'''


def tutorial_01():
    b = Builder("t01", graded=False)
    b.md(r'''
    # 01 — Frames, homogeneous transforms, DH and modified DH

    **What you will learn**

    - what a 4×4 homogeneous transform holds, how transforms compose and how to invert one;
    - the two Denavit–Hartenberg conventions — standard DH (the Robotics Toolbox `RevoluteDH`)
      and modified/Craig DH (`RevoluteMDH`, the one Franka publishes for the Panda) — and why the
      same physical arm gets different tables in the two;
    - forward kinematics (FK) of a serial chain as a product of link transforms, single and batched;
    - Euler angles and quaternions, with the orientation example of seed 001 §3.3.7 and its sign slip.

    **The robots**

    - the *desktop arm* of seed 000 (`000_5b62f0e223a446df.txt`, Table 3): three stepper joints plus a
      gripper-pitch joint that keeps the gripper link horizontal; d = 103 mm, a1 = 140 mm,
      a2 = 160 mm, a3 = 70 mm;
    - the *Franka Emika Panda* of seed 001 (`001_7cf8bce9db3b297d.txt`, §3.1.1, eqs 3.1–3.5):
      7 revolute joints, modified DH.

    The graded lab `solutions/lab01_frames_dh.ipynb` asks you to rebuild what this notebook uses.
    ''')
    b.code(r'''
    %matplotlib inline
    import numpy as np
    import matplotlib.pyplot as plt

    from labkit.kinematics import (Chain, RevoluteDH, RevoluteMDH, euler_to_matrix, euler_to_quat,
                                   make_pose, matrix_to_quat, quat_to_euler, quat_to_matrix,
                                   rotx, roty, rotz, transl)
    from labkit.robots import PANDA_MDH, desktop_arm, panda

    np.set_printoptions(precision=4, suppress=True)
    ''')
    b.md(r'''
    ## 1. Homogeneous transforms

    A frame's pose relative to another is a rotation $R$ (3×3, orthonormal, det +1) and a
    translation $p$ (3,). Seed 001 eq 3.2 packs both into one 4×4 matrix

    $$T = \begin{bmatrix} R & p \\ 0\;0\;0 & 1 \end{bmatrix},$$

    whose columns are the new frame's x, y, z axes and origin expressed in the old frame (eqs 3.3–3.4).
    A point $x$ in the new frame is $T\,[x;1]$ in the old one, and a chain of frames composes by
    matrix products (eq 3.1): $T^0_n = T^0_1 T^1_2 \cdots T^{n-1}_n$.
    ''')
    b.code(r'''
    T_a = make_pose(rotz(np.pi / 2), [0.3, 0.0, 0.1])   # turn 90 deg about z, then sit at (0.3, 0, 0.1)
    print(T_a)
    x_local = np.array([0.1, 0.0, 0.0, 1.0])           # 10 cm along the new frame's x axis
    print("in the old frame:", (T_a @ x_local)[:3])    # new x is old y: (0.3, 0.1, 0.1)
    ''')
    b.md(r'''
    Order matters: $T_a T_b$ means "do $T_b$ in the frame that $T_a$ produced". Rotating then
    translating is not translating then rotating:
    ''')
    b.code(r'''
    R90 = make_pose(rotz(np.pi / 2))
    move = transl(0.2, 0.0, 0.0)
    print("R then move (move along the rotated x):", (R90 @ move)[:3, 3])
    print("move then R (rotate about the old origin):", (move @ R90)[:3, 3])
    ''')
    b.md(r'''
    The inverse of a rigid transform needs no general matrix inverse: undo the rotation with its
    transpose and move back, $T^{-1} = \begin{bmatrix} R^\top & -R^\top p \\ 0 & 1 \end{bmatrix}$.
    It is exact (the last row stays exactly `[0, 0, 0, 1]`) and cheaper than `np.linalg.inv`.
    ''')
    b.code(r'''
    R, p = T_a[:3, :3], T_a[:3, 3]
    T_inv = make_pose(R.T, -R.T @ p)
    print(np.allclose(T_inv @ T_a, np.eye(4)), np.allclose(T_inv, np.linalg.inv(T_a)))
    ''')
    b.md(r'''
    ## 2. Standard DH and modified DH

    A Denavit–Hartenberg table describes each link by four numbers: $\theta$ (joint angle),
    $d$ (offset along z), $a$ (length along x) and $\alpha$ (twist about x). The two conventions
    apply the same four elementary motions in a different order, and attach frame $i$ to a
    different end of the link:

    | | link transform | frame $i$ sits on |
    |---|---|---|
    | standard DH (`RevoluteDH`) | $A_i = R_z(\theta_i)\,T_z(d_i)\,T_x(a_i)\,R_x(\alpha_i)$ | the *far* end of link $i$ (joint $i+1$'s axis is $z_i$) |
    | modified DH, Craig (`RevoluteMDH`; seed 001 Fig 3.3) | $A_i = R_x(\alpha_{i-1})\,T_x(a_{i-1})\,R_z(\theta_i)\,T_z(d_i)$ | the *near* end (joint $i$'s axis is $z_i$) |

    Written out, standard DH is

    $$A = \begin{bmatrix} c_\theta & -s_\theta c_\alpha & s_\theta s_\alpha & a c_\theta\\
    s_\theta & c_\theta c_\alpha & -c_\theta s_\alpha & a s_\theta\\ 0 & s_\alpha & c_\alpha & d\\ 0&0&0&1\end{bmatrix}
    \qquad\text{and modified DH is}\qquad
    A = \begin{bmatrix} c_\theta & -s_\theta & 0 & a\\
    s_\theta c_\alpha & c_\theta c_\alpha & -s_\alpha & -s_\alpha d\\ s_\theta s_\alpha & c_\theta s_\alpha & c_\alpha & c_\alpha d\\ 0&0&0&1\end{bmatrix}.$$

    For a revolute joint $\theta = q + \text{offset}$. labkit builds both:
    ''')
    b.code(r'''
    link_dh = RevoluteDH(d=0.1, a=0.2, alpha=np.pi / 2)
    link_mdh = RevoluteMDH(d=0.1, a=0.2, alpha=np.pi / 2)
    q = 0.3
    print("standard DH\n", link_dh.A(q))
    print("modified DH\n", link_mdh.A(q))
    print("batched: A(q) for 5 angles ->", link_dh.A(np.linspace(0, 1, 5)).shape)
    ''')
    b.md(r'''
    The two matrices differ for the same four numbers — because the numbers *mean* different
    things. The same physical arm needs a different table in each convention: in modified DH the
    $a$ and $\alpha$ of a row describe the link *before* the joint, so they move down one row.
    A planar two-link arm (links 0.3 m and 0.2 m) shows it: standard DH puts $a_1 = 0.3, a_2 = 0.2$ on
    joints 1 and 2; modified DH puts $a_0 = 0$ on joint 1, $a_1 = 0.3$ on joint 2, and the last
    0.2 m becomes a tool transform because there is no row after the last joint.
    ''')
    b.code(r'''
    planar_dh = Chain([RevoluteDH(a=0.3), RevoluteDH(a=0.2)])
    planar_mdh = Chain([RevoluteMDH(a=0.0), RevoluteMDH(a=0.3)], tool=transl(0.2, 0, 0))
    qs = np.random.default_rng(0).uniform(-np.pi, np.pi, (1000, 2))
    print("same tip poses for 1000 random q:", np.allclose(planar_dh.fkine(qs), planar_mdh.fkine(qs)))
    ''')
    b.md(r'''
    ### A slip in seed 001 eq 3.5

    Seed 001 introduces the *modified* convention (its Fig 3.3 and the list of definitions use
    $\alpha_{i-1}$ and $a_{i-1}$), but the matrix it prints as eq 3.5 is the **standard**-DH matrix
    with the indices relabelled: its last column is $(a\cos\theta, a\sin\theta, d)$ and its third row
    $(0, s_\alpha, c_\alpha, d)$, where Craig's matrix has $(a, -s_\alpha d, c_\alpha d)$. Fed with Franka's
    modified-DH table, eq 3.5 puts the Panda's flange in the wrong place — the graded lab asks how far.
    labkit's `RevoluteMDH` implements Craig's matrix.

    ## 3. Forward kinematics of the desktop arm (seed 000)

    Seed 000 Table 3 lists the joint ranges (−135…135°, −15…80°, −20…95°, −90…90°) and a twist column
    reading (0, 90, 0, 0)° — Craig-style $\alpha_{i-1}$; its link-length columns were lost in extraction
    and the text gives d = 103 mm, a1 = 140 mm, "b2 = 160 mm" (a slip: it is the second link length
    a2) and a3 = 70 mm. labkit's standard-DH model uses the joint variables of the paper's IK
    (eqs 13–15): $\theta_2 = 0$ holds the upper arm vertical and positive $\theta_2, \theta_3, \theta_4$ pitch the
    arm forward and down. In standard DH that needs the twist on link 1 as −90° and an offset of −90°
    on joint 2:
    ''')
    b.code(r'''
    arm = desktop_arm()
    print(arm)
    print(" link        d       a    alpha(deg) offset(deg)  range(deg)")
    for l in arm.links:
        print(f" {l.name:13s} {l.d:.3f}  {l.a:.3f}  {np.degrees(l.alpha):7.1f}  {np.degrees(l.offset):7.1f}"
              f"      {np.degrees(l.qlim[0]):6.1f} .. {np.degrees(l.qlim[1]):5.1f}")
    ''')
    b.md(r'''
    `fkine(q)` multiplies the link transforms (seed 001 eq 3.1). At $q = 0$ the arm stands straight
    up: the tip is at height $d + a_1 + a_2 + a_3 = 0.473$ m. The ready pose `qr` has the gripper
    link horizontal: $\theta_4 = \pi/2 - \theta_2 - \theta_3$ (seed 000 eq 15), so the tool x axis has no
    vertical component.
    ''')
    b.code(r'''
    print("q = 0 :", arm.fkine(arm.qz)[:3, 3])
    T_r = arm.fkine(arm.qr)
    print("q = qr:", T_r[:3, 3], " tool x axis:", T_r[:3, 0])
    print("theta4 = pi/2 - theta2 - theta3 ?", np.isclose(arm.qr[3], np.pi / 2 - arm.qr[1] - arm.qr[2]))
    ''')
    b.md(r'''
    Everything in labkit takes a batch along the first axis: 10 000 configurations go through FK
    in one call (no Python loop), which is what a workspace plot needs.
    ''')
    b.code(r'''
    Q = arm.random_q(10000, seed=1)
    Q[:, 3] = np.pi / 2 - Q[:, 1] - Q[:, 2]           # gripper link horizontal
    Q = Q[arm.within_limits(Q)]
    P = arm.fkine(Q)[:, :3, 3]
    print(Q.shape, "->", P.shape)

    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    axs[0].scatter(P[:, 0], P[:, 1], s=1, alpha=0.3); axs[0].set_aspect("equal")
    axs[0].set(xlabel="x (m)", ylabel="y (m)", title="reachable gripper points, top view")
    r = np.hypot(P[:, 0], P[:, 1])
    axs[1].scatter(r, P[:, 2], s=1, alpha=0.3); axs[1].set_aspect("equal")
    axs[1].set(xlabel="distance from the base axis (m)", ylabel="z (m)", title="side view (radial)")
    plt.tight_layout(); plt.show()
    ''')
    b.md(r'''
    `fkine_all` returns every frame on the way (frame 0 is the base), which is all a stick figure
    needs:
    ''')
    b.code(join(STICK_FIGURE, r'''

    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    poses = {"q = 0": arm.qz, "qr": arm.qr, "reach forward": np.radians([30, 60, 40, -10])}
    pts = []
    for (label, q), c in zip(poses.items(), ["grey", "C0", "C1"]):
        F = arm.fkine_all(q)
        draw_frames(ax, F, label, c)
        pts.append(F[:, :3, 3])
    set_equal_3d(ax, np.concatenate(pts))
    ax.set_title("desktop arm (seed 000)"); ax.legend(); plt.show()
    '''))
    b.md(r'''
    ## 4. The Panda: a modified-DH table

    Franka Emika publish the Panda's kinematics as a Craig table $(a_{i-1}, d_i, \alpha_{i-1})$, plus a
    flange 0.107 m along $z_7$ (labkit folds it into the tool transform). `labkit.robots.PANDA_MDH`
    holds the table with the joint limits:
    ''')
    b.code(r'''
    robot = panda()
    print(robot)
    print(" joint   a_{i-1}    d_i   alpha_{i-1}(deg)")
    for j, (a, d, alpha, lim) in enumerate(PANDA_MDH, start=1):
        print(f"   {j}    {a:7.4f}  {d:6.3f}   {np.degrees(alpha):6.1f}")
    print("flange at qr:", robot.fkine(robot.qr)[:3, 3])
    ''')
    b.code(join(STICK_FIGURE, r'''

    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    pts = []
    for label, q, c in (("qr (ready)", robot.qr, "C0"), ("random", robot.random_q(seed=3), "C1")):
        F = np.concatenate([robot.fkine_all(q), robot.fkine(q)[None]])   # frames + flange
        draw_frames(ax, F, label, c)
        pts.append(F[:, :3, 3])
    set_equal_3d(ax, np.concatenate(pts))
    ax.set_title("Panda (seed 001), modified DH"); ax.legend(); plt.show()
    '''))
    b.md(r'''
    ## 5. Orientation: Euler angles and quaternions (seed 001 §3.3.7)

    To grasp fruit, seed 001 rotates the Panda's hand by {170, 80, 30}° about the X, Y and Z axes and
    converts that to a quaternion $q = w + x\,i + y\,j + z\,k$ for franka-ros. labkit follows scipy's
    naming: lower-case `"xyz"` means rotations about the **fixed** (extrinsic) axes — first x, then y,
    then z, all of the base frame — so $R = R_z(\gamma) R_y(\beta) R_x(\alpha)$. Quaternions are
    returned in an explicit `order` (`"wxyz"` here, scalar first) with $w \ge 0$.
    ''')
    b.code(r'''
    q_wxyz = euler_to_quat([170, 80, 30], seq="xyz", degrees=True, order="wxyz")
    print("labkit (w, x, y, z):", q_wxyz)
    R = euler_to_matrix([170, 80, 30], seq="xyz", degrees=True)
    Rz, Ry, Rx = (f(np.radians(a)) for f, a in ((rotz, 30), (roty, 80), (rotx, 170)))
    print("R = Rz Ry Rx ?", np.allclose(R, Rz @ Ry @ Rx))
    ''')
    b.md(r'''
    The thesis prints $\{0.23, 0.723, 0.252, 0.601\}$ — the last component has the wrong sign.
    A quaternion's sign as a whole does not matter ($q$ and $-q$ are the same rotation), but one
    component's sign does: the printed quaternion is a completely different orientation.
    ''')
    b.code(r'''
    q_printed = np.array([0.23, 0.723, 0.252, 0.601])
    print("same rotation as -q:", np.allclose(quat_to_matrix(q_wxyz), quat_to_matrix(-q_wxyz)))
    print("printed quaternion as fixed-axis Euler angles (deg):", quat_to_euler(q_printed, "xyz", degrees=True))
    dot = abs(q_wxyz @ q_printed) / np.linalg.norm(q_printed)
    print(f"angle between the intended and the printed orientation: {np.degrees(2 * np.arccos(dot)):.1f} deg")
    ''')
    b.md(r'''
    Why the printed value can fool a reader: it is still (almost) a unit quaternion, so nothing
    downstream complains — franka-ros would simply turn the hand to another orientation, about 148° away.
    Round trips through labkit's conversions are exact, and a check like the one above (convert back
    and compare) is how you catch such slips.
    ''')
    b.code(r'''
    rng = np.random.default_rng(7)
    E = rng.uniform(-np.pi, np.pi, (1000, 3)) * [1, 0.5, 1]     # keep pitch inside (-pi/2, pi/2)
    Qs = euler_to_quat(E, "xyz")
    print("quaternion -> matrix -> quaternion:", np.allclose(matrix_to_quat(quat_to_matrix(Qs)), Qs))
    print("Euler -> quaternion -> Euler:", np.allclose(quat_to_euler(Qs, "xyz"), E))
    ''')
    b.md(r'''
    ## Summary

    - A pose is a 4×4 transform; chains compose by products (seed 001 eq 3.1) and invert as $[R^\top, -R^\top p]$.
    - Standard and modified DH order the same four motions differently; a table only makes sense with
      its convention. Seed 001 eq 3.5 prints the standard matrix for the modified convention.
    - `Chain.fkine` / `fkine_all` give FK for one configuration or a batch.
    - Fixed-axis "xyz" Euler angles are $R_z R_y R_x$; seed 001's quaternion should read
      $(0.230, 0.723, 0.252, -0.601)$.

    Next: `02_inverse_kinematics.ipynb` goes the other way — from a target to joint angles.
    ''')
    return b


# ---------------------------------------------------------------------------------------------
# lab 01 frames and DH: graded
# ---------------------------------------------------------------------------------------------
def lab_01():
    b = Builder("lab01", graded=True)
    b.md(r'''
    # Lab 01 — Frames, DH and modified DH, quaternions

    **Learning objectives.** After this lab you can

    1. invert a homogeneous transform without a general matrix inverse;
    2. write the standard-DH and the modified-DH (Craig) link transforms and tell them apart;
    3. chain link transforms into forward kinematics for the desktop arm (seed 000) and the Panda (seed 001);
    4. convert fixed-axis Euler angles to a quaternion, and spot the sign slip of seed 001 §3.3.7.

    **Robots.** The desktop arm of seed 000 (`000_5b62f0e223a446df.txt`, Table 3; d = 103 mm,
    a1 = 140 mm, a2 = 160 mm, a3 = 70 mm) and the Franka Emika Panda of seed 001
    (`001_7cf8bce9db3b297d.txt`, eqs 3.1–3.5, modified DH as published by Franka).

    **How this lab is graded.** 20 points. Write your code between the marked lines of each answer
    cell, then run the test cell under it. The visible checks catch typos and shapes; more checks
    run when the lab is graded. Later questions use labkit's reference functions as input, so a
    mistake early on does not cost you the rest. Read `notebooks/01_frames_and_dh.ipynb` first.

    | question | points |
    |---|---|
    | 1 inverse transform | 1 |
    | 2 standard-DH link transform | 2 + 1 (batch) |
    | 3 modified-DH link transform | 2 + 1 (batch) |
    | 4 the slip in seed 001 eq 3.5 | 1 |
    | 5 the desktop arm's DH table | 2 |
    | 6 chain FK: desktop arm, Panda | 2 + 2 |
    | 7 Euler → quaternion | 2 + 1 (batch) |
    | 8 the sign slip of seed 001 §3.3.7 | 1 |
    | 9 reflection | 2 |
    ''')
    b.code(join(r'''
    import numpy as np
    import matplotlib.pyplot as plt

    from labkit.kinematics import (Chain, RevoluteDH, RevoluteMDH, euler_to_quat, make_pose,
                                   quat_to_euler, quat_to_matrix, rotx, roty, rotz, transl)
    from labkit.robots import PANDA_FLANGE, PANDA_MDH, desktop_arm, panda

    np.set_printoptions(precision=4, suppress=True)
    arm = desktop_arm()      # seed 000, standard DH
    robot = panda()          # seed 001, modified DH, flange 0.107 m along z7


    def ref_dh(theta, d, a, alpha):
        """labkit's standard-DH link transform (the reference later questions use)."""
        return RevoluteDH(d=d, a=a, alpha=alpha).A(theta)


    def ref_mdh(theta, d, a, alpha):
        """labkit's modified-DH link transform."""
        return RevoluteMDH(d=d, a=a, alpha=alpha).A(theta)
    ''', RAISES_HELPER))
    b.md(r'''
    ## 1. Inverting a homogeneous transform (1 point)

    A rigid transform $T = \begin{bmatrix} R & p \\ 0 & 1\end{bmatrix}$ (seed 001 eq 3.2) has the inverse
    $T^{-1} = \begin{bmatrix} R^\top & -R^\top p \\ 0 & 1\end{bmatrix}$. Write `invert_transform(T)` for a
    single (4, 4) transform using this formula — not `np.linalg.inv`, which is slower and leaves
    round-off in the last row.
    ''')
    b.answer("invert_transform", r'''
    def invert_transform(T):
        """Inverse of a rigid 4x4 homogeneous transform, as [[R^T, -R^T p], [0, 1]]."""
        ### BEGIN SOLUTION
        T = np.asarray(T, dtype=float)
        R, p = T[:3, :3], T[:3, 3]
        out = np.eye(4)
        out[:3, :3] = R.T
        out[:3, 3] = -R.T @ p
        return out
        ### END SOLUTION
    ''')
    b.test("test_invert_transform", 1, r'''
    T = make_pose(rotz(0.5) @ rotx(-0.3), [0.1, -0.2, 0.3])
    Ti = invert_transform(T)
    assert Ti.shape == (4, 4), f"expected a 4x4 matrix, got shape {np.shape(Ti)}"
    assert np.allclose(Ti @ T, np.eye(4)), "invert_transform(T) @ T should be the identity"
    ''', r'''
    rng = np.random.default_rng(101)
    for _ in range(20):
        ang = rng.uniform(-np.pi, np.pi, 3)
        T = make_pose(rotz(ang[0]) @ roty(ang[1]) @ rotx(ang[2]), rng.uniform(-1, 1, 3))
        Ti = invert_transform(T)
        assert np.allclose(Ti, np.linalg.inv(T), atol=1e-12)
        assert np.array_equal(Ti[3], [0, 0, 0, 1]), "the last row must be exactly [0, 0, 0, 1]"
    assert np.allclose(invert_transform(transl(1, 2, 3)), transl(-1, -2, -3))
    T = make_pose(rotz(1.0), [0.5, 0, 0])
    Tc = T.copy()
    invert_transform(T)
    assert np.array_equal(T, Tc), "invert_transform must not modify its input"
    ''')
    b.md(r'''
    ## 2. The standard-DH link transform (2 + 1 points)

    Standard DH (the Robotics Toolbox's `RevoluteDH`) moves from frame $i-1$ to frame $i$ by
    $A_i = R_z(\theta_i)\,T_z(d_i)\,T_x(a_i)\,R_x(\alpha_i)$:

    $$A = \begin{bmatrix} c_\theta & -s_\theta c_\alpha & s_\theta s_\alpha & a c_\theta\\
    s_\theta & c_\theta c_\alpha & -c_\theta s_\alpha & a s_\theta\\ 0 & s_\alpha & c_\alpha & d\\ 0&0&0&1\end{bmatrix}$$

    Write `dh_transform(theta, d, a, alpha)`: `theta` a float gives a (4, 4) array. For the extra
    point, a 1-D array of N angles (d, a, alpha still scalars) gives shape (N, 4, 4) — build the
    entries with numpy arrays, no Python loop needed.
    ''')
    b.answer("dh_transform", r'''
    def dh_transform(theta, d, a, alpha):
        """Standard-DH link transform Rz(theta) Tz(d) Tx(a) Rx(alpha): (4, 4), or (N, 4, 4) for N angles."""
        ### BEGIN SOLUTION
        th = np.asarray(theta, dtype=float)
        ct, st = np.cos(th), np.sin(th)
        ca, sa = np.cos(alpha), np.sin(alpha)
        A = np.zeros(th.shape + (4, 4))
        A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, a * ct
        A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, -ct * sa, a * st
        A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
        A[..., 3, 3] = 1.0
        return A
        ### END SOLUTION
    ''')
    b.test("test_dh_transform", 2, r'''
    assert np.shape(dh_transform(0.3, 0.1, 0.2, 0.4)) == (4, 4)
    assert np.allclose(dh_transform(0.0, 0.0, 0.0, 0.0), np.eye(4))
    for args in [(0.3, 0.1, 0.2, 0.4), (-1.2, 0.0, 0.14, -np.pi / 2), (2.0, 0.333, 0.0, np.pi / 2)]:
        assert np.allclose(dh_transform(*args), ref_dh(*args)), f"dh_transform{args} differs from labkit"
    ''', r'''
    rng = np.random.default_rng(102)
    for _ in range(25):
        th, al = rng.uniform(-np.pi, np.pi, 2)
        d, a = rng.uniform(-0.5, 0.5, 2)
        A = dh_transform(th, d, a, al)
        assert np.allclose(A, ref_dh(th, d, a, al), atol=1e-12), (th, d, a, al)
        R = A[:3, :3]
        assert np.allclose(R @ R.T, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0)
    # order of the motions: Rz Tz Tx Rx, and not Craig's Rx Tx Rz Tz
    assert not np.allclose(dh_transform(0.7, 0.1, 0.2, 0.5), ref_mdh(0.7, 0.1, 0.2, 0.5))
    ''')
    b.test("test_dh_transform_batch", 1, r'''
    th = np.linspace(-1, 1, 5)
    A = dh_transform(th, 0.1, 0.2, 0.3)
    assert np.shape(A) == (5, 4, 4), f"5 angles should give shape (5, 4, 4), got {np.shape(A)}"
    ''', r'''
    th = np.random.default_rng(103).uniform(-np.pi, np.pi, 40)
    assert np.allclose(dh_transform(th, 0.05, -0.1, 1.1), ref_dh(th, 0.05, -0.1, 1.1))
    assert np.shape(dh_transform(np.array([0.2]), 0.0, 0.1, 0.0)) == (1, 4, 4)
    ''')
    b.md(r'''
    ## 3. The modified-DH (Craig) link transform (2 + 1 points)

    Modified DH — the convention of seed 001 (Fig 3.3 and its definitions: $\alpha_{i-1}$, $a_{i-1}$
    measured along $X_{i-1}$, $d_i$, $\theta_i$ about $Z_i$) and of Franka's Panda table — applies
    $A_i = R_x(\alpha_{i-1})\,T_x(a_{i-1})\,R_z(\theta_i)\,T_z(d_i)$. Multiply the four elementary
    transforms out on paper (or let numpy do it once to check yourself), then write
    `mdh_transform(theta, d, a, alpha)` with the same signature and batch behaviour as question 2,
    where `a` and `alpha` are $a_{i-1}$ and $\alpha_{i-1}$.
    ''')
    b.answer("mdh_transform", r'''
    def mdh_transform(theta, d, a, alpha):
        """Modified-DH link transform Rx(alpha) Tx(a) Rz(theta) Tz(d): (4, 4), or (N, 4, 4) for N angles."""
        ### BEGIN SOLUTION
        th = np.asarray(theta, dtype=float)
        ct, st = np.cos(th), np.sin(th)
        ca, sa = np.cos(alpha), np.sin(alpha)
        A = np.zeros(th.shape + (4, 4))
        A[..., 0, 0], A[..., 0, 1], A[..., 0, 3] = ct, -st, a
        A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st * ca, ct * ca, -sa, -sa * d
        A[..., 2, 0], A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = st * sa, ct * sa, ca, ca * d
        A[..., 3, 3] = 1.0
        return A
        ### END SOLUTION
    ''')
    b.test("test_mdh_transform", 2, r'''
    assert np.shape(mdh_transform(0.3, 0.1, 0.2, 0.4)) == (4, 4)
    assert np.allclose(mdh_transform(0.0, 0.0, 0.0, 0.0), np.eye(4))
    for args in [(0.3, 0.1, 0.2, 0.4), (-1.2, 0.316, 0.0, np.pi / 2), (2.0, 0.384, -0.0825, -np.pi / 2)]:
        assert np.allclose(mdh_transform(*args), ref_mdh(*args)), f"mdh_transform{args} differs from labkit"
    ''', r'''
    rng = np.random.default_rng(104)
    for _ in range(25):
        th, al = rng.uniform(-np.pi, np.pi, 2)
        d, a = rng.uniform(-0.5, 0.5, 2)
        assert np.allclose(mdh_transform(th, d, a, al), ref_mdh(th, d, a, al), atol=1e-12), (th, d, a, al)
    # Craig's matrix, not the standard one relabelled (the slip of seed 001 eq 3.5)
    assert not np.allclose(mdh_transform(0.7, 0.1, 0.2, 0.5), ref_dh(0.7, 0.1, 0.2, 0.5))
    ''')
    b.test("test_mdh_transform_batch", 1, r'''
    th = np.linspace(-1, 1, 5)
    assert np.shape(mdh_transform(th, 0.1, 0.2, 0.3)) == (5, 4, 4)
    ''', r'''
    th = np.random.default_rng(105).uniform(-np.pi, np.pi, 40)
    assert np.allclose(mdh_transform(th, 0.05, -0.1, 1.1), ref_mdh(th, 0.05, -0.1, 1.1))
    assert np.shape(mdh_transform(np.array([0.2]), 0.0, 0.1, 0.0)) == (1, 4, 4)
    ''')
    b.md(r'''
    ## 4. A slip in seed 001 eq 3.5 (1 point)

    Seed 001 defines the *modified* convention, but the matrix printed as eq 3.5 is the
    *standard*-DH matrix with relabelled indices (last column $(a_{i-1}\cos\theta_i,\ a_{i-1}\sin\theta_i,\ d_i)$).
    What does that cost? Build, **with labkit only** (so this answer does not depend on questions 2–3),
    a chain that feeds Franka's modified-DH table `PANDA_MDH` (rows `(a, d, alpha, qlim)`) to standard-DH
    links, with the same flange tool `transl(0, 0, PANDA_FLANGE)`, and set `eq35_flange_error_m` to the
    distance (metres) between its flange position and the true one, `robot.fkine(robot.qr)`, at the
    ready pose `robot.qr`.
    ''')
    b.answer("eq35_slip", r'''
    ### BEGIN SOLUTION
    eq35_chain = Chain([RevoluteDH(d=d, a=a, alpha=alpha) for (a, d, alpha, _) in PANDA_MDH],
                       tool=transl(0, 0, PANDA_FLANGE))
    eq35_flange_error_m = float(np.linalg.norm(eq35_chain.fkine(robot.qr)[:3, 3] - robot.fkine(robot.qr)[:3, 3]))
    ### END SOLUTION
    print(f"eq 3.5 as printed misplaces the Panda's flange by {eq35_flange_error_m:.3f} m at qr")
    ''')
    b.test("test_eq35_slip", 1, r'''
    assert np.ndim(eq35_flange_error_m) == 0 and np.isfinite(eq35_flange_error_m)
    assert eq35_flange_error_m > 0, "the two conventions should not agree on the Panda's table"
    ''', r'''
    _c = Chain([RevoluteDH(d=d, a=a, alpha=al) for (a, d, al, _) in PANDA_MDH], tool=transl(0, 0, PANDA_FLANGE))
    _ref = np.linalg.norm(_c.fkine(robot.qr)[:3, 3] - robot.fkine(robot.qr)[:3, 3])
    assert np.isclose(eq35_flange_error_m, _ref, atol=1e-6), (eq35_flange_error_m, _ref)
    ''')
    b.md(r'''
    ## 5. The desktop arm's DH table (2 points)

    Seed 000 Table 3 came out of extraction with the link lengths lost and a twist column reading
    (0, 90, 0, 0)° — Craig-style $\alpha_{i-1}$ values. The text gives d = 103 mm, a1 = 140 mm,
    "b2 = 160 mm" (a slip: there is no *b* in a DH table; it is the second link length a2) and
    a3 = 70 mm. We want a **standard-DH** table whose joint variables are the ones of the paper's
    IK (eqs 13–15):

    - at $q = 0$ the arm stands straight up (the tip at height d + a1 + a2 + a3);
    - positive $\theta_2$ pitches the upper arm forward (towards +x when $\theta_1 = 0$) and down;
    - so the 90° twist belongs to link 1 (standard DH puts the twist between $z_{i-1}$ and $z_i$ on
      link $i$), its sign must make positive $\theta_2$ pitch forward, and joint 2 needs an offset of
      ±90° so that $\theta_2 = 0$ is vertical.

    Fill in `DESKTOP_DH`, shape (4, 4), one row per joint: `(d, a, alpha, offset)` in **metres and
    radians**. Try the signs with the self-check below: build a labkit `Chain` from your rows and
    look where the tip goes.
    ''')
    b.answer("desktop_dh_table", r'''
    ### BEGIN SOLUTION
    DESKTOP_DH = np.array([
        # d (m)  a (m)   alpha (rad)   offset (rad)
        [0.103, 0.000, -np.pi / 2, 0.0],
        [0.000, 0.140, 0.0, -np.pi / 2],
        [0.000, 0.160, 0.0, 0.0],
        [0.000, 0.070, 0.0, 0.0],
    ])
    ### END SOLUTION
    mine = Chain([RevoluteDH(d=d, a=a, alpha=al, offset=off) for d, a, al, off in DESKTOP_DH])
    print("tip at q = 0:          ", mine.fkine([0, 0, 0, 0])[:3, 3])
    print("tip at theta2 = 0.3 rad:", mine.fkine([0, 0.3, 0, 0])[:3, 3])
    ''')
    b.test("test_desktop_dh_table", 2, r'''
    DESKTOP_DH = np.asarray(DESKTOP_DH, dtype=float)
    assert DESKTOP_DH.shape == (4, 4), f"one row (d, a, alpha, offset) per joint: shape (4, 4), got {DESKTOP_DH.shape}"
    assert np.abs(DESKTOP_DH[:, :2]).max() < 1, "lengths in metres, please (103 mm = 0.103 m)"
    _mine = Chain([RevoluteDH(d=d, a=a, alpha=al, offset=off) for d, a, al, off in DESKTOP_DH])
    assert np.allclose(_mine.fkine(np.zeros(4))[:3, 3], [0, 0, 0.473]), "at q = 0 the arm should stand straight up"
    assert _mine.fkine([0, 0.3, 0, 0])[0, 3] > 0, "positive theta2 should move the tip forward (+x)"
    ''', r'''
    _Q = arm.random_q(50, seed=106)
    assert np.allclose(_mine.fkine(_Q), arm.fkine(_Q), atol=1e-9), "the table does not give the desktop arm's FK"
    ''')
    b.md(r'''
    ## 6. Chain forward kinematics (2 + 2 points)

    Forward kinematics is the product of the link transforms (seed 001 eq 3.1),
    $T = A_1(\theta_1) A_2(\theta_2)\cdots A_n(\theta_n)\; T_\text{tool}$ with $\theta_i = q_i + \text{offset}_i$.
    Write `fk(table, q, transform, tool=None)`:

    - `table`: shape (n, 4), rows `(d, a, alpha, offset)`;
    - `q`: shape (n,), joint angles in radians;
    - `transform`: the link-transform function to use, called as `transform(theta, d, a, alpha)`;
    - `tool`: a (4, 4) transform applied after the last link (`None` = identity).

    The tests call your `fk` with labkit's `ref_dh` / `ref_mdh`, so this question does not depend on
    questions 2–3. `ARM_DH` and `PANDA_TABLE` below are labkit's tables for the two robots.
    ''')
    b.code(r'''
    ARM_DH = np.array([[l.d, l.a, l.alpha, l.offset] for l in arm.links])
    PANDA_TABLE = np.array([[d, a, alpha, 0.0] for (a, d, alpha, _) in PANDA_MDH])
    PANDA_TOOL = transl(0, 0, PANDA_FLANGE)
    print(PANDA_TABLE)
    ''')
    b.answer("chain_fk", r'''
    def fk(table, q, transform, tool=None):
        """Tool pose (4, 4) of a serial chain: product of transform(q_i + offset_i, d_i, a_i, alpha_i), then tool."""
        ### BEGIN SOLUTION
        T = np.eye(4)
        for (d, a, alpha, offset), qi in zip(np.asarray(table, dtype=float), np.asarray(q, dtype=float)):
            T = T @ transform(qi + offset, d, a, alpha)
        return T if tool is None else T @ np.asarray(tool, dtype=float)
        ### END SOLUTION
    ''')
    b.test("test_fk_desktop_arm", 2, r'''
    T = fk(ARM_DH, arm.qr, ref_dh)
    assert np.shape(T) == (4, 4)
    assert np.allclose(T, arm.fkine(arm.qr)), "fk of the desktop arm at qr differs from arm.fkine"
    assert np.allclose(fk(ARM_DH, np.zeros(4), ref_dh)[:3, 3], [0, 0, 0.473])
    ''', r'''
    for q in arm.random_q(30, seed=107):
        assert np.allclose(fk(ARM_DH, q, ref_dh), arm.fkine(q), atol=1e-12), q
    ''')
    b.test("test_fk_panda", 2, r'''
    T = fk(PANDA_TABLE, robot.qr, ref_mdh, tool=PANDA_TOOL)
    assert np.allclose(T, robot.fkine(robot.qr)), "fk of the Panda at qr differs from robot.fkine"
    ''', r'''
    for q in robot.random_q(30, seed=108):
        assert np.allclose(fk(PANDA_TABLE, q, ref_mdh, tool=PANDA_TOOL), robot.fkine(q), atol=1e-12), q
        assert np.allclose(fk(PANDA_TABLE, q, ref_mdh), robot.fkine_all(q)[-1], atol=1e-12), "tool=None is the identity"
    ''')
    b.md(r'''
    Your `fk` with your own link transforms draws the desktop arm (if questions 2 and 6 are right, the
    two stick figures coincide with labkit's):
    ''')
    b.code(r'''
    def frames(table, q, transform):
        out = [np.eye(4)]
        for (d, a, alpha, off), qi in zip(table, q):
            out.append(out[-1] @ transform(qi + off, d, a, alpha))
        return np.array(out)

    fig = plt.figure(figsize=(5, 4))
    ax = fig.add_subplot(projection="3d")
    for q, c in ((arm.qr, "C0"), (np.radians([40, 60, 30, 0]), "C1")):
        P = arm.fkine_all(q)[:, :3, 3]
        ax.plot(*P.T, "o-", color=c, lw=3, alpha=0.4, label="labkit")
        try:
            P2 = frames(ARM_DH, q, dh_transform)[:, :3, 3]
            ax.plot(*P2.T, "k--", lw=1, label="yours")
        except Exception as exc:           # not answered yet
            print("your dh_transform is not ready:", type(exc).__name__)
    ax.set(xlabel="x", ylabel="y", zlabel="z", title="desktop arm")
    ax.legend(); plt.show()
    ''')
    b.md(r'''
    ## 7. Euler angles to a quaternion (2 + 1 points)

    Seed 001 §3.3.7 turns the hand by {170, 80, 30}° about the X, Y, Z axes, i.e. about the **fixed**
    axes in that order: $R = R_z(\gamma)\,R_y(\beta)\,R_x(\alpha)$ (labkit/scipy `seq="xyz"`). A rotation by
    $\theta$ about the unit axis $u$ is the quaternion $(\cos\tfrac\theta2,\ u\sin\tfrac\theta2)$, and composing
    rotations multiplies quaternions in the same order, $q = q_z \otimes q_y \otimes q_x$. With
    $c_k = \cos(\cdot/2)$, $s_k = \sin(\cdot/2)$ of $\alpha, \beta, \gamma$ ($k = 1, 2, 3$) this gives

    $$w = c_1c_2c_3 + s_1s_2s_3,\quad x = s_1c_2c_3 - c_1s_2s_3,\quad y = c_1s_2c_3 + s_1c_2s_3,\quad z = c_1c_2s_3 - s_1s_2c_3.$$

    $q$ and $-q$ are the same rotation; return the one with $w \ge 0$ (as labkit does). Write
    `euler_xyz_to_quat_wxyz(angles)`: angles in **radians**, shape (3,) → (4,) as (w, x, y, z);
    for the extra point, shape (N, 3) → (N, 4).
    ''')
    b.answer("euler_to_quat", r'''
    def euler_xyz_to_quat_wxyz(angles):
        """Fixed-axis x, y, z Euler angles (rad) -> unit quaternion (w, x, y, z) with w >= 0."""
        ### BEGIN SOLUTION
        a = np.asarray(angles, dtype=float)
        c, s = np.cos(a / 2), np.sin(a / 2)
        c1, c2, c3 = c[..., 0], c[..., 1], c[..., 2]
        s1, s2, s3 = s[..., 0], s[..., 1], s[..., 2]
        q = np.stack([c1 * c2 * c3 + s1 * s2 * s3,
                      s1 * c2 * c3 - c1 * s2 * s3,
                      c1 * s2 * c3 + s1 * c2 * s3,
                      c1 * c2 * s3 - s1 * s2 * c3], axis=-1)
        return np.where(q[..., :1] < 0, -q, q)
        ### END SOLUTION
    ''')
    b.test("test_euler_to_quat", 2, r'''
    assert np.allclose(euler_xyz_to_quat_wxyz([0, 0, 0]), [1, 0, 0, 0])
    assert np.allclose(euler_xyz_to_quat_wxyz([0, 0, np.pi / 2]), [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    q = euler_xyz_to_quat_wxyz(np.radians([170, 80, 30]))
    print("seed 001 example:", np.round(q, 3))
    assert np.allclose(q, [0.230, 0.723, 0.252, -0.601], atol=1e-3)
    ''', r'''
    rng = np.random.default_rng(109)
    for e in rng.uniform(-np.pi, np.pi, (50, 3)):
        mine, ref = np.asarray(euler_xyz_to_quat_wxyz(e)), euler_to_quat(e, "xyz")
        assert np.allclose(mine, ref, atol=1e-12) or np.allclose(mine, -ref, atol=1e-12), e
    ''')
    b.test("test_euler_to_quat_batch", 1, r'''
    E = np.radians([[170, 80, 30], [0, 0, 0], [10, -20, 30]])
    Q = euler_xyz_to_quat_wxyz(E)
    assert np.shape(Q) == (3, 4), f"(N, 3) angles should give (N, 4) quaternions, got {np.shape(Q)}"
    ''', r'''
    E = np.random.default_rng(110).uniform(-np.pi, np.pi, (200, 3))
    Q = euler_xyz_to_quat_wxyz(E)
    assert (Q[:, 0] >= 0).all(), "return the quaternion with w >= 0"
    assert np.allclose(Q, euler_to_quat(E, "xyz"), atol=1e-12)
    assert np.allclose(np.linalg.norm(Q, axis=1), 1)
    ''')
    b.md(r'''
    ## 8. The sign slip of seed 001 §3.3.7 (1 point)

    The thesis prints the quaternion as $\{0.23, 0.723, 0.252, 0.601\}$; question 7 gives $z \approx -0.601$.
    Is this harmless? Two unit quaternions $q_1, q_2$ describe rotations that differ by the angle
    $2\arccos|\langle q_1, q_2\rangle|$ (the absolute value because $q$ and $-q$ are the same rotation).
    Set `slip_angle_deg` to the angle, in degrees, between the printed orientation (normalise it
    first) and the correct one (use labkit's `euler_to_quat` for the correct one).
    ''')
    b.answer("quat_sign_slip", r'''
    q_printed = np.array([0.23, 0.723, 0.252, 0.601])
    ### BEGIN SOLUTION
    q_true = euler_to_quat([170, 80, 30], "xyz", degrees=True)
    _dot = abs(q_true @ (q_printed / np.linalg.norm(q_printed)))
    slip_angle_deg = float(np.degrees(2 * np.arccos(min(_dot, 1.0))))
    ### END SOLUTION
    print(f"the printed quaternion is {slip_angle_deg:.1f} deg away from the intended orientation")
    print("it would turn the hand to the fixed-axis Euler angles", quat_to_euler(q_printed, "xyz", degrees=True), "deg")
    ''')
    b.test("test_quat_sign_slip", 1, r'''
    assert np.ndim(slip_angle_deg) == 0 and 0 <= slip_angle_deg <= 180, "an angle between 0 and 180 degrees"
    ''', r'''
    _qt = euler_to_quat([170, 80, 30], "xyz", degrees=True)
    _qp = np.array([0.23, 0.723, 0.252, 0.601]) / np.linalg.norm([0.23, 0.723, 0.252, 0.601])
    _ref = np.degrees(2 * np.arccos(abs(_qt @ _qp)))
    assert np.isclose(slip_angle_deg, _ref, atol=0.2), (slip_angle_deg, _ref)
    ''')
    b.md(r'''
    ## 9. Reflection (2 points, graded by hand)

    In three to five sentences: the Panda's table is published in modified DH. What changes —
    physically, in where the frames sit — between the two conventions, and why does feeding an MDH
    table to a standard-DH routine (as eq 3.5 invites) not merely "shift" the result but put the
    flange somewhere else entirely? Name one check you would run before trusting a DH table or a
    quaternion copied from a paper.
    ''')
    b.written("reflection", 2, r'''
    In standard DH frame $i$ sits at the far end of link $i$ (on joint $i+1$'s axis) and a row's $a_i, \alpha_i$
    describe the link *after* the joint; in modified DH frame $i$ sits on joint $i$'s own axis and a row's
    $a_{i-1}, \alpha_{i-1}$ describe the link *before* it. A standard-DH routine therefore applies each twist
    and length one joint too late and in the other order relative to the joint rotation: the twists end up
    about differently rotated axes, so the error compounds along the chain instead of being a constant offset
    (about 0.76 m at the Panda's ready pose, far more than any single link). Checks: compare
    FK at a few configurations with a known pose (q = 0, a photo or CAD, the vendor's own FK), check that
    link lengths add up at a stretched pose, and for orientations convert the quaternion back to Euler
    angles/matrix (or recompute it from the formula) and compare.
    ''')
    return b


#: notebook path (relative to the repository root) -> builder
LABS = {
    "notebooks/01_frames_and_dh.ipynb": tutorial_01,
    "solutions/lab01_frames_dh.ipynb": lab_01,
}


def build_all():
    """{relative path: notebook} for the six notebooks."""
    return {path: fn().notebook() for path, fn in LABS.items()}


def _dumps(nb):
    text = nbformat.writes(nb, version=4)
    return text if text.endswith("\n") else text + "\n"


def main(argv):
    out = {path: _dumps(nb) for path, nb in build_all().items()}
    if argv and argv[0] == "--check":
        stale = [p for p, text in out.items()
                 if not (ROOT / p).exists() or (ROOT / p).read_text(encoding="utf-8") != text]
        for p in stale:
            print(f"out of date: {p} (run python tools/make_labs.py)")
        return 1 if stale else 0
    base = Path(argv[0]) if argv else ROOT
    for p, text in out.items():
        dest = base / p
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_text(text, encoding="utf-8")
        print(f"wrote {dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
