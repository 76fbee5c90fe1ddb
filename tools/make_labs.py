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
    ## The two arms in 3-D

    `labkit.viz.Viewer` draws a chain from its own DH table: a cylinder per link, the joint axes, and
    (with `frames=True`) a triad at every frame that `fkine_all` returns — the same frames you drew above.
    In a local Jupyter it streams from a meshcat server it starts; here (CI, JupyterHub, Colab) it
    embeds a self-contained page: drag to orbit, scroll to zoom.
    ''')
    b.code(r'''
    from labkit.viz import Viewer

    view = Viewer(height=360)
    view.show(arm, np.radians([30, 45, 75, -30]), frames=True)
    view
    ''')
    b.code(r'''
    view = Viewer(height=360)
    view.show(robot, robot.qr, frames=True)
    view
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
    ### See your forward kinematics in 3-D

    The viewer draws the arm from labkit's model; the red marker is where *your* `fk` puts the gripper.
    If the two disagree you will see it at once.
    ''')
    b.code(r'''
    from labkit.viz import Viewer

    q_show = np.radians([30, 45, 75, -30])
    view = Viewer(height=320)
    view.show(arm, q_show, frames=True)
    try:
        view.target(fk(DESKTOP_DH, q_show, dh_transform)[:3, 3], name="your_fk")
    except Exception as exc:  # an unanswered question must not stop the notebook
        print("fk not ready yet:", type(exc).__name__)
    view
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


# ---------------------------------------------------------------------------------------------
# 02 inverse kinematics: tutorial
# ---------------------------------------------------------------------------------------------
def tutorial_02():
    b = Builder("t02", graded=False)
    b.md(r'''
    # 02 — Inverse kinematics: geometric for the desktop arm, numerical for the Panda

    **What you will learn**

    - the desktop arm's geometric IK of seed 000 §5 (eqs 8–15), step by step, and why eq 11 must be
      an arccos where the paper prints arctan;
    - the two elbow solutions, unreachable targets and joint limits — and how labkit reports them
      (`UnreachableError`, `JointLimitError` naming the joint, or a per-target mask);
    - numerical IK for the 7-joint Panda: the pose error, the Jacobian and the damped-least-squares
      (Levenberg–Marquardt) step that `Chain.ikine` iterates;
    - why an IK result's `success` must be *verified* (FK and joint limits after solving), never taken
      from the solver's own bookkeeping.

    **The robots:** the desktop arm of seed 000 (`000_5b62f0e223a446df.txt`, Table 3, eqs 8–15) and the
    Panda of seed 001 (`001_7cf8bce9db3b297d.txt`, modified DH). The graded lab is
    `solutions/lab02_inverse_kinematics.ipynb`.
    ''')
    b.code(r'''
    %matplotlib inline
    import numpy as np
    import matplotlib.pyplot as plt

    from labkit.errors import JointLimitError, UnreachableError
    from labkit.kinematics import make_pose, pose_error, rotx, transl
    from labkit.robots import desktop_arm, panda

    np.set_printoptions(precision=4, suppress=True)
    arm = desktop_arm()
    robot = panda()
    ''')
    b.md(r'''
    ## 1. The desktop arm, one target, step by step (seed 000 eqs 8–15)

    The paper's IK treats the arm as a planar two-link arm (upper arm $L_2 = a_1 = 0.140$ m, forearm
    $L_3 = a_2 = 0.160$ m — the text's "b2") that turns about the vertical base axis, with the gripper
    link ($a_3 = 0.070$ m) held horizontal by the last joint. Take a target $p = (x, y, z)$ for the
    gripper centre:

    **Top view (eqs 8–9).** The base angle is the direction of the target: $\theta_1 = \arctan(y/x)$ in the
    paper; written with `atan2(y, x)` so that targets with $x < 0$ land in the right quadrant.
    ''')
    b.code(r'''
    p = np.array([0.25, 0.12, 0.20])
    x, y, z = p
    theta1 = np.arctan2(y, x)
    print(f"theta1 = {np.degrees(theta1):.2f} deg;  arctan(y/x) = {np.degrees(np.arctan(y / x)):.2f} deg (same here, x > 0)")
    print(f"for the mirrored target (-x, -y): atan2 gives {np.degrees(np.arctan2(-y, -x)):.1f} deg, arctan(y/x) still {np.degrees(np.arctan(y / x)):.1f} deg")
    ''')
    b.md(r'''
    **Side view (Fig 13b).** In the vertical plane through the arm, the gripper link is horizontal, so
    the *wrist point* A — where the forearm ends — sits $a_3$ behind the target, and the shoulder O sits
    $d_1$ above the base:

    $$x_1 = \sqrt{x^2 + y^2} - a_3, \qquad z_1 = z - d_1 .$$

    The triangle O (shoulder) – B (elbow) – A (wrist) has sides $L_2$, $L_3$ and $D = \sqrt{x_1^2 + z_1^2}$.

    - eq 10: $\theta_{AOC} = \operatorname{atan2}(z_1, x_1)$, the elevation of the wrist seen from the shoulder;
    - eq 11: $\theta_{BOA} = \arccos\dfrac{L_2^2 + D^2 - L_3^2}{2 L_2 D}$, the triangle's angle at the shoulder (law of cosines);
    - eq 12: $\theta_{OBA} = \arccos\dfrac{L_2^2 + L_3^2 - D^2}{2 L_2 L_3}$, the angle at the elbow;
    - eqs 13–15: $\theta_2 = \pi/2 - \theta_{AOC} - \theta_{BOA}$ (measured from the vertical), $\theta_3 = \pi - \theta_{OBA}$,
      $\theta_4 = \pi/2 - \theta_2 - \theta_3$ (keeps the gripper link horizontal).
    ''')
    b.code(r'''
    L2, L3 = arm.a1, arm.a2
    x1 = np.hypot(x, y) - arm.a3
    z1 = z - arm.d1
    D = np.hypot(x1, z1)
    th_aoc = np.arctan2(z1, x1)                                        # eq 10
    th_boa = np.arccos((L2**2 + D**2 - L3**2) / (2 * L2 * D))          # eq 11 (arccos)
    th_oba = np.arccos((L2**2 + L3**2 - D**2) / (2 * L2 * L3))         # eq 12
    theta2 = np.pi / 2 - th_aoc - th_boa                               # eq 13
    theta3 = np.pi - th_oba                                            # eq 14
    theta4 = np.pi / 2 - theta2 - theta3                               # eq 15
    q = np.array([theta1, theta2, theta3, theta4])
    print("by hand:          ", q)
    print("arm.ikine_geometric:", arm.ikine_geometric(p))
    print("FK of the answer: ", arm.fkine(q)[:3, 3], " target:", p)
    ''')
    b.code(r'''
    def side_view(ax, q, style, label):
        """The arm in its vertical plane: horizontal axis = distance from the base axis."""
        F = arm.fkine_all(q)
        r = np.hypot(F[:, 0, 3], F[:, 1, 3])
        ax.plot(r, F[:, 2, 3], style, lw=2, ms=5, label=label)

    # the other folding of the triangle: +theta_BOA and a negative elbow angle
    t2d, t3d = np.pi / 2 - th_aoc + th_boa, -(np.pi - th_oba)
    q_down = np.array([theta1, t2d, t3d, np.pi / 2 - t2d - t3d])
    print("elbow down:", np.round(np.degrees(q_down), 1), "deg -- inside Table 3's ranges?", arm.within_limits(q_down))

    fig, ax = plt.subplots(figsize=(5, 4))
    side_view(ax, q, "o-", "elbow up (the paper's)")
    side_view(ax, q_down, "s--", "elbow down")
    ax.plot([np.hypot(x, y)], [z], "r*", ms=12, label="target")
    ax.plot([x1], [z1 + arm.d1], "kx", ms=8, label="wrist point A")
    ax.set_aspect("equal"); ax.set(xlabel="distance from base axis (m)", ylabel="z (m)")
    ax.legend(fontsize=8); plt.show()
    ''')
    b.md(r'''
    ## 2. The slip in eq 11: arctan instead of arccos

    Seed 000 eq 11 prints $\theta_{BOA} = \arctan\frac{L_2^2 + x_1^2 + z_1^2 - L_3^2}{2 L_2 \sqrt{x_1^2+z_1^2}}$,
    although the sentence before says "the cosine formula": the fraction *is* the cosine of the angle
    (law of cosines), so the angle is its arccos. The two are not even close:
    ''')
    b.code(r'''
    ratio = (L2**2 + D**2 - L3**2) / (2 * L2 * D)
    th_boa_paper = np.arctan(ratio)
    q_paper = q.copy()
    q_paper[1] = np.pi / 2 - th_aoc - th_boa_paper
    q_paper[3] = np.pi / 2 - q_paper[1] - q_paper[2]
    print(f"cos(theta_BOA) = {ratio:.4f}:  arccos -> {np.degrees(th_boa):.2f} deg,  arctan -> {np.degrees(th_boa_paper):.2f} deg")
    miss = np.linalg.norm(arm.fkine(q_paper)[:3, 3] - p)
    print(f"with the printed arctan the gripper misses the target by {100 * miss:.1f} cm")
    ''')
    b.md(r'''
    ## 3. Two elbows, unreachable targets, joint limits

    Every reachable wrist point has two triangles — elbow up ($\theta_3 > 0$, the paper's eq 13) and
    elbow down (mirror the triangle: $+\theta_{BOA}$, $\theta_3 < 0$). Table 3's ranges decide which ones the
    arm can actually take. labkit reports failures by raising — with a message that names the reason —
    or, for batches, with a mask:
    ''')
    b.code(r'''
    for target in ([0.50, 0.0, 0.10], [-0.20, 0.0, 0.20]):
        try:
            arm.ikine_geometric(target)
        except (UnreachableError, JointLimitError) as exc:
            print(f"{type(exc).__name__}: {exc}")
    exc = None
    try:
        arm.ikine_geometric([-0.20, 0.0, 0.20])
    except JointLimitError as e:
        exc = e
    print("the exception carries the joint (0-based), the value and the range:", exc.joint, round(exc.value, 4), exc.qlim)
    ''')
    b.code(r'''
    P = arm.sample_workspace(2000, seed=0)
    Q_up, ok_up = arm.ikine_geometric(P, elbow="up", errors="mask")
    Q_dn, ok_dn = arm.ikine_geometric(P, elbow="down", errors="mask")
    print(f"of 2000 reachable points: elbow up within limits {ok_up.mean():.0%}, elbow down {ok_dn.mean():.0%}, "
          f"either {(ok_up | ok_dn).mean():.0%}")
    err = np.linalg.norm(arm.fkine(Q_up[ok_up])[:, :3, 3] - P[ok_up], axis=1)
    print("largest FK round-trip error:", err.max(), "m")
    ''')
    b.md(r'''
    ## 4. The Panda: numerical IK

    Seven joints for a six-dimensional pose: no closed form to copy from a paper, and infinitely many
    solutions for most targets. Numerical IK starts from a guess $q$ and repeats:

    1. the pose error $e = (p_t - p,\ \text{rotvec}(R_t R^\top)) \in \mathbb{R}^6$ (`pose_error`, metres and radians);
    2. the geometric Jacobian $J(q)$ (6×7, `jacob0`): $\dot x = J \dot q$;
    3. a step that reduces $e$. The pseudo-inverse $J^+ e$ explodes near singular poses; the **damped
       least-squares** step (Nakamura & Hanafusa 1986; Wampler 1986) trades a little accuracy for a bounded step:

    $$\Delta q = J^\top (J J^\top + \lambda^2 I)^{-1} e = (J^\top J + \lambda^2 I)^{-1} J^\top e .$$
    ''')
    b.code(r'''
    T_goal = robot.fkine(robot.qr) @ transl(0.05, -0.03, 0.02) @ make_pose(rotx(0.2))
    qk = robot.qr.copy()
    lam = 0.05
    history = []
    for k in range(15):
        e = pose_error(T_goal, robot.fkine(qk))
        history.append(np.linalg.norm(e))
        J = robot.jacob0(qk)
        qk = qk + J.T @ np.linalg.solve(J @ J.T + lam**2 * np.eye(6), e)
    print("pose error by iteration:", np.array(history[:6]), "...", history[-1])
    plt.figure(figsize=(5, 3)); plt.semilogy(history, "o-")
    plt.xlabel("DLS step"); plt.ylabel("|e|"); plt.title("damped least squares on the Panda"); plt.show()
    ''')
    b.md(r'''
    `Chain.ikine` does this for you, vectorised over targets, with an error-dependent damping
    (Levenberg–Marquardt in Sugihara's form), joint limits enforced by projection after each step, and
    random restarts when a start stalls. It returns an `IKResult`:
    ''')
    b.code(r'''
    res = robot.ikine(T_goal, q0=robot.qr, seed=0)
    print(res)
    print("FK at the answer matches:", np.allclose(robot.fkine(res.q), T_goal, atol=1e-6),
          "| inside qlim:", robot.within_limits(res.q))
    targets = robot.fkine(robot.random_q(50, seed=1))
    batch = robot.ikine(targets, seed=2)
    print(f"50 random reachable poses: {batch.success.sum()} solved, mean {batch.searches.mean():.1f} starts each")
    ''')
    b.md(r'''
    ## 5. Why `success` is verified, never assumed

    A solver knows what *it* did, not what the robot will do. Two common ways its own "converged" lies:

    - it converged *before* the joint limits were applied, and clipping afterwards moved the answer;
    - it judged convergence by a number that is not the pose error (a step size, an energy with some
      components masked, a stale value from before the last step).

    Here is a naive solver with the first bug: plain DLS without limits, declares success from its own
    residual, then clips to `qlim` "to be safe". The target is the pose of the ready configuration with
    the elbow (joint 4) straightened to 0 rad — outside joint 4's range, although other
    configurations reach the same pose inside the ranges:
    ''')
    b.code(r'''
    def naive_ik(robot, T, q0, lam=0.05, steps=100, tol=1e-10):
        q = np.array(q0, dtype=float)
        converged = False
        for _ in range(steps):
            e = pose_error(T, robot.fkine(q))
            if e @ e < tol:
                converged = True
                break
            J = robot.jacob0(q)
            q = q + J.T @ np.linalg.solve(J @ J.T + lam**2 * np.eye(6), e)
        print("  naive solver's unclipped answer:", q)
        q = np.clip(q, robot.qlim[0], robot.qlim[1])       # "to be safe" -- after deciding success
        return q, converged

    q_out = robot.qr.copy(); q_out[3] = 0.0                # joint 4 range is [-3.07, -0.07]
    T_out = robot.fkine(q_out)
    q_naive, ok_naive = naive_ik(robot, T_out, robot.qr)
    print("naive solver says converged:", ok_naive)
    print(f"...but after clipping its answer misses by {np.linalg.norm(pose_error(T_out, robot.fkine(q_naive))):.2f} (m and rad)")
    res = robot.ikine(T_out, q0=robot.qr, seed=0)
    print("labkit:", res.success, "-", res.reason, f"(residual {res.residual:.3g}); inside qlim:", robot.within_limits(res.q))
    ''')
    b.md(r'''
    ## Watch the geometric IK in 3-D

    The gripper centre follows a horizontal circle; every frame is `ikine_geometric` of a point on it, and the
    gripper link stays level (eq 15) while joints 2 and 3 trade off.
    ''')
    b.code(r'''
    from labkit.viz import Viewer

    s_ = np.linspace(0, 2 * np.pi, 61)
    circle = np.column_stack([0.30 + 0.04 * np.cos(s_), 0.07 * np.sin(s_), np.full_like(s_, 0.20)])
    view = Viewer(height=360)
    view.animate(arm, arm.ikine_geometric(circle), dt=0.1, trace=True)
    view.polyline(circle, name="circle")
    view
    ''')
    b.md(r'''
    labkit's `ikine` decides `success` *after* solving, by calling the public `fkine` at the returned
    `q`, comparing with the target within `ptol`/`rtol`, and checking `qlim`. Do the same with any
    solver you write or borrow: **verify = FK matches and the joints are inside their ranges.** The
    graded lab has you write that check.

    ## Summary

    - Desktop arm: $\theta_1 = \operatorname{atan2}(y, x)$; wrist point $x_1 = \sqrt{x^2+y^2} - a_3$, $z_1 = z - d_1$;
      law of cosines for the triangle (eq 11 is an **arccos**); eqs 13–15 for the joints.
    - Failures are explicit: `UnreachableError` (distance and reach in the message), `JointLimitError`
      (joint, value, range), or `errors="mask"` for batches.
    - The Panda needs numerical IK: DLS steps $\Delta q = J^\top (JJ^\top + \lambda^2 I)^{-1} e$, restarts, and a
      verification that does not trust the solver.
    ''')
    return b


# ---------------------------------------------------------------------------------------------
# lab 02 inverse kinematics: graded
# ---------------------------------------------------------------------------------------------
def lab_02():
    b = Builder("lab02", graded=True)
    b.md(r'''
    # Lab 02 — Inverse kinematics

    **Learning objectives.** After this lab you can

    1. compute the desktop arm's wrist point and base angle (seed 000 eqs 8–10);
    2. write the arm's geometric IK (seed 000 eqs 8–15) and show why eq 11 must be an arccos;
    3. check a configuration against joint limits with an error that names the joint;
    4. take one damped-least-squares step for the Panda;
    5. verify an IK answer — FK and limits — instead of trusting a solver's `success`.

    **Robots.** The desktop arm of seed 000 (`000_5b62f0e223a446df.txt`, Table 3, §5 eqs 8–15) and the
    Panda of seed 001 (`001_7cf8bce9db3b297d.txt`). Read `notebooks/02_inverse_kinematics.ipynb` first.

    **Grading.** 17 points. Later questions use labkit's reference functions as input, so an early
    mistake does not cost you the rest; hidden checks run at grading time on other inputs and edge cases.

    | question | points |
    |---|---|
    | 1 wrist point and base angle | 2 |
    | 2 geometric IK: values, edge cases | 2 + 1 |
    | 3 the arctan slip of eq 11 | 2 |
    | 4 joint-limit check | 2 |
    | 5 damped least squares: the step, its behaviour | 2 + 1 |
    | 6 verifying an IK answer: pose, limits | 2 + 1 |
    | 7 reflection | 2 |
    ''')
    b.code(join(r'''
    import numpy as np
    import matplotlib.pyplot as plt

    from labkit.errors import JointLimitError, UnreachableError
    from labkit.kinematics import make_pose, pose_error, rotx, rotz, transl
    from labkit.robots import desktop_arm, panda

    np.set_printoptions(precision=4, suppress=True)
    arm = desktop_arm()        # seed 000: arm.d1, arm.a1, arm.a2, arm.a3 in metres
    robot = panda()            # seed 001
    D1, A1, A2, A3 = arm.d1, arm.a1, arm.a2, arm.a3
    ''', RAISES_HELPER))
    b.md(r'''
    ## 1. Wrist point and base angle (2 points)

    Seed 000 eq 9 gives the base angle as $\theta_1 = \arctan(y/x)$; use `np.arctan2(y, x)`, which is right
    in all four quadrants. The gripper link is horizontal, so the wrist point A sits $a_3$ closer to the
    base axis than the target, and the shoulder sits $d_1$ above the base:
    $x_1 = \sqrt{x^2+y^2} - a_3$, $z_1 = z - d_1$.

    Write `wrist_point(p, d1, a3)` returning `(theta1, x1, z1)`. `p` has shape (3,) — or (N, 3), in which
    case each of the three results has shape (N,): index with `p[..., 0]` rather than unpacking.
    ''')
    b.answer("wrist_point", r'''
    def wrist_point(p, d1, a3):
        """Base angle theta1 (eq 9, with atan2) and wrist point (x1, z1) for gripper target(s) p."""
        ### BEGIN SOLUTION
        p = np.asarray(p, dtype=float)
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        return np.arctan2(y, x), np.hypot(x, y) - a3, z - d1
        ### END SOLUTION
    ''')
    b.test("test_wrist_point", 2, r'''
    t1, x1, z1 = wrist_point([0.3, 0.0, 0.2], D1, A3)
    assert np.allclose([t1, x1, z1], [0.0, 0.23, 0.097]), (t1, x1, z1)
    t1, x1, z1 = wrist_point([0.1, 0.1, 0.103], D1, A3)
    assert np.isclose(t1, np.pi / 4) and np.isclose(x1, np.sqrt(0.02) - 0.07) and np.isclose(z1, 0.0)
    ''', r'''
    # behind the robot (x < 0): arctan(y/x) would be off by pi here
    t1, x1, z1 = wrist_point([-0.2, 0.1, 0.3], D1, A3)
    assert np.isclose(t1, np.arctan2(0.1, -0.2)), "use atan2: the target is behind the base (x < 0)"
    assert np.isclose(x1, np.hypot(-0.2, 0.1) - A3) and np.isclose(z1, 0.3 - D1)
    t1, _, _ = wrist_point([-0.2, -0.1, 0.3], D1, A3)
    assert np.isclose(t1, np.arctan2(-0.1, -0.2))
    P = np.random.default_rng(201).uniform(-0.3, 0.3, (40, 3))
    T1, X1, Z1 = wrist_point(P, D1, A3)
    assert np.shape(T1) == np.shape(X1) == np.shape(Z1) == (40,), "a batch (N, 3) gives three arrays (N,)"
    assert np.allclose(T1, np.arctan2(P[:, 1], P[:, 0]))
    assert np.allclose(X1, np.hypot(P[:, 0], P[:, 1]) - A3) and np.allclose(Z1, P[:, 2] - D1)
    ''')
    b.md(r'''
    ## 2. The geometric IK (2 + 1 points)

    Seed 000 eqs 10–15 with $L_2 = a_1$, $L_3 = a_2$ and $D^2 = x_1^2 + z_1^2$:

    $$\theta_{AOC} = \operatorname{atan2}(z_1, x_1)\ (10),\qquad
    \theta_{BOA} = \arccos\frac{L_2^2 + D^2 - L_3^2}{2 L_2 D}\ (11),\qquad
    \theta_{OBA} = \arccos\frac{L_2^2 + L_3^2 - D^2}{2 L_2 L_3}\ (12),$$
    $$\theta_2 = \pi/2 - \theta_{AOC} - \theta_{BOA}\ (13),\qquad \theta_3 = \pi - \theta_{OBA}\ (14),\qquad
    \theta_4 = \pi/2 - \theta_2 - \theta_3\ (15).$$

    Write `geometric_ik(p, d1, a1, a2, a3)` for **one** target `p` (shape (3,)), returning
    `q = [theta1, theta2, theta3, theta4]` (the paper's elbow-up solution). It does not check joint
    limits (question 4 does), but it must raise `labkit.errors.UnreachableError` when the wrist point is
    farther than $a_1 + a_2$ or nearer than $|a_1 - a_2|$ from the shoulder. At exactly full reach round-off
    can push the cosine a hair past 1: accept distances within `1e-9` m of the limits and clip the
    cosines to [−1, 1].
    ''')
    b.answer("geometric_ik", r'''
    def geometric_ik(p, d1, a1, a2, a3):
        """Elbow-up joint angles (4,) putting the desktop arm's gripper centre at p (seed 000 eqs 8-15)."""
        ### BEGIN SOLUTION
        p = np.asarray(p, dtype=float)
        theta1 = np.arctan2(p[1], p[0])                                     # eq 9
        x1, z1 = np.hypot(p[0], p[1]) - a3, p[2] - d1
        D2 = x1 ** 2 + z1 ** 2
        D = np.sqrt(D2)
        if D > a1 + a2 + 1e-9 or D < abs(a1 - a2) - 1e-9:
            raise UnreachableError(f"wrist point {D:.4f} m from the shoulder; reach is "
                                   f"{abs(a1 - a2):.3f} to {a1 + a2:.3f} m")
        th_aoc = np.arctan2(z1, x1)                                         # eq 10
        th_boa = np.arccos(np.clip((a1 ** 2 + D2 - a2 ** 2) / (2 * a1 * D), -1, 1))   # eq 11, arccos
        th_oba = np.arccos(np.clip((a1 ** 2 + a2 ** 2 - D2) / (2 * a1 * a2), -1, 1))  # eq 12
        th2 = np.pi / 2 - th_aoc - th_boa                                   # eq 13
        th3 = np.pi - th_oba                                                # eq 14
        return np.array([theta1, th2, th3, np.pi / 2 - th2 - th3])          # eq 15
        ### END SOLUTION
    ''')
    b.test("test_geometric_ik", 2, r'''
    p_r = arm.fkine(arm.qr)[:3, 3]
    q = geometric_ik(p_r, D1, A1, A2, A3)
    assert np.shape(q) == (4,), f"expected 4 joint angles, got shape {np.shape(q)}"
    assert np.allclose(q, arm.qr), f"the ready pose's target should give arm.qr = {arm.qr}, got {q}"
    p = np.array([0.25, 0.12, 0.20])
    assert np.allclose(geometric_ik(p, D1, A1, A2, A3), arm.ikine_geometric(p, errors="mask")[0])
    ''', r'''
    P = arm.sample_workspace(200, seed=202)
    Q_ref, ok = arm.ikine_geometric(P, elbow="up", errors="mask")
    assert ok.sum() > 50
    for p, q_ref in zip(P[ok][:40], Q_ref[ok][:40]):
        q = geometric_ik(p, D1, A1, A2, A3)
        assert np.allclose(q, q_ref, atol=1e-9), (p, q, q_ref)
        T = arm.fkine(q)
        assert np.allclose(T[:3, 3], p, atol=1e-9) and abs(T[2, 0]) < 1e-9, "FK round trip, gripper horizontal"
    ''')
    b.test("test_geometric_ik_edges", 1, r'''
    expect_raises(UnreachableError, geometric_ik, [0.5, 0.0, 0.1], D1, A1, A2, A3)
    ''', r'''
    # too close to the shoulder: wrist point 1 cm away, minimum is |a1 - a2| = 2 cm
    expect_raises(UnreachableError, geometric_ik, [A3 + 0.01, 0.0, D1], D1, A1, A2, A3)
    expect_raises(UnreachableError, geometric_ik, [0.0, 0.0, 1.0], D1, A1, A2, A3)
    # exactly at full reach (forearm in line with the upper arm): finite, no error
    q_str = np.array([0.3, 0.5, 0.0, np.pi / 2 - 0.5])
    p_str = arm.fkine(q_str)[:3, 3]
    q = geometric_ik(p_str, D1, A1, A2, A3)
    assert np.isfinite(q).all(), "at full reach clip the cosine to [-1, 1]"
    assert np.allclose(arm.fkine(q)[:3, 3], p_str, atol=1e-6)
    ''')
    b.md(r'''
    ## 3. The slip in eq 11 (2 points)

    Seed 000 eq 11 prints $\theta_{BOA} = \arctan\frac{L_2^2 + x_1^2 + z_1^2 - L_3^2}{2L_2\sqrt{x_1^2+z_1^2}}$. Show with a
    number why it must be arccos. For the target `p0` below (the wrist point is given), compute

    - `theta_boa_arctan`: eq 11 as printed, and `theta_boa_arccos`: the law of cosines (rad);
    - `tip_error_arctan_m`: how far (m) the gripper ends from `p0` when the joints are built from the
      printed arctan — use the helper `q_from_angles` (eqs 13–15) and `arm.fkine`.
    ''')
    b.code(r'''
    p0 = arm.fkine(np.radians([20.0, 10.0, 60.0, 20.0]))[:3, 3]
    theta1_0 = np.arctan2(p0[1], p0[0])
    x1_0, z1_0 = np.hypot(p0[0], p0[1]) - A3, p0[2] - D1
    th_aoc_0 = np.arctan2(z1_0, x1_0)
    th_oba_0 = np.arccos((A1**2 + A2**2 - x1_0**2 - z1_0**2) / (2 * A1 * A2))


    def q_from_angles(theta1, th_aoc, th_boa, th_oba):
        """Joint angles from the triangle angles, seed 000 eqs 13-15."""
        th2 = np.pi / 2 - th_aoc - th_boa
        th3 = np.pi - th_oba
        return np.array([theta1, th2, th3, np.pi / 2 - th2 - th3])


    print("target p0 =", p0, " wrist point (x1, z1) =", (round(x1_0, 4), round(z1_0, 4)))
    ''')
    b.answer("arctan_slip", r'''
    ### BEGIN SOLUTION
    _ratio = (A1**2 + x1_0**2 + z1_0**2 - A2**2) / (2 * A1 * np.hypot(x1_0, z1_0))
    theta_boa_arctan = float(np.arctan(_ratio))
    theta_boa_arccos = float(np.arccos(_ratio))
    _q_bad = q_from_angles(theta1_0, th_aoc_0, theta_boa_arctan, th_oba_0)
    tip_error_arctan_m = float(np.linalg.norm(arm.fkine(_q_bad)[:3, 3] - p0))
    ### END SOLUTION
    print(f"arctan: {np.degrees(theta_boa_arctan):.2f} deg, arccos: {np.degrees(theta_boa_arccos):.2f} deg, "
          f"the printed formula misses by {100 * tip_error_arctan_m:.1f} cm")
    ''')
    b.test("test_arctan_slip", 2, r'''
    assert 0 <= theta_boa_arccos <= np.pi and 0 <= theta_boa_arctan < np.pi / 2
    assert tip_error_arctan_m > 0.001, "the printed formula should miss the target"
    q_ok = q_from_angles(theta1_0, th_aoc_0, theta_boa_arccos, th_oba_0)
    assert np.allclose(arm.fkine(q_ok)[:3, 3], p0), "with the arccos the gripper should reach p0"
    ''', r'''
    _D = np.hypot(x1_0, z1_0)
    _c = (A1**2 + _D**2 - A2**2) / (2 * A1 * _D)
    assert np.isclose(theta_boa_arctan, np.arctan(_c)) and np.isclose(theta_boa_arccos, np.arccos(_c))
    _qb = q_from_angles(theta1_0, th_aoc_0, np.arctan(_c), th_oba_0)
    assert np.isclose(tip_error_arctan_m, np.linalg.norm(arm.fkine(_qb)[:3, 3] - p0), atol=1e-9)
    ''')
    b.md(r'''
    ## 4. Joint limits, naming the joint (2 points)

    The IK above happily returns angles the arm cannot take (Table 3: θ1 −135…135°, θ2 −15…80°,
    θ3 −20…95°, θ4 −90…90°). Write `check_limits(q, qlim, names)`:

    - `q` shape (n,), `qlim` shape (2, n) (row 0 low, row 1 high, as `arm.qlim`), `names` n strings;
    - return `None` when every joint lies inside its range (the bounds themselves are allowed);
    - otherwise raise `labkit.errors.JointLimitError` for the **first** offending joint `j`, with a
      message that contains `names[j]`, and the keyword arguments `joint=j`, `value=q[j]`,
      `qlim=(low, high)` (see `help(JointLimitError)`).
    ''')
    b.code(r'''
    ARM_NAMES = [l.name for l in arm.links]
    print(ARM_NAMES)
    print(np.degrees(arm.qlim))
    ''')
    b.answer("check_limits", r'''
    def check_limits(q, qlim, names):
        """None if q lies inside qlim (bounds included); else JointLimitError for the first joint outside."""
        ### BEGIN SOLUTION
        q = np.asarray(q, dtype=float)
        qlim = np.asarray(qlim, dtype=float)
        for j, (v, lo, hi) in enumerate(zip(q, qlim[0], qlim[1])):
            if v < lo or v > hi:
                raise JointLimitError(
                    f"joint {j + 1} ({names[j]}) is {v:.4f} rad ({np.degrees(v):.1f} deg), outside "
                    f"[{lo:.4f}, {hi:.4f}] rad", joint=j, value=float(v), qlim=(float(lo), float(hi)))
        return None
        ### END SOLUTION
    ''')
    b.test("test_check_limits", 2, r'''
    assert check_limits(arm.qr, arm.qlim, ARM_NAMES) is None
    q_bad = np.array([np.pi, 0.5, 0.5, 0.0])
    exc = expect_raises(JointLimitError, check_limits, q_bad, arm.qlim, ARM_NAMES)
    assert exc.joint == 0 and "base" in str(exc), f"name the joint: got joint={exc.joint!r}, message {exc}"
    ''', r'''
    lo, hi = arm.qlim
    assert check_limits(lo, arm.qlim, ARM_NAMES) is None and check_limits(hi, arm.qlim, ARM_NAMES) is None, \
        "the bounds themselves are inside the range"
    for j in range(4):
        for v in (lo[j] - 1e-3, hi[j] + 1e-3):
            q = (lo + hi) / 2
            q[j] = v
            exc = expect_raises(JointLimitError, check_limits, q, arm.qlim, ARM_NAMES)
            assert exc.joint == j and ARM_NAMES[j] in str(exc), (j, str(exc))
            assert np.isclose(exc.value, v) and np.allclose(exc.qlim, (lo[j], hi[j]))
    q = (lo + hi) / 2
    q[1], q[3] = hi[1] + 0.1, hi[3] + 0.1
    assert expect_raises(JointLimitError, check_limits, q, arm.qlim, ARM_NAMES).joint == 1, "report the first joint"
    names7 = [l.name for l in robot.links]
    q7 = robot.qr.copy()
    q7[5] = -0.5
    exc = expect_raises(JointLimitError, check_limits, q7, robot.qlim, names7)
    assert exc.joint == 5 and "panda_joint6" in str(exc)
    ''')
    b.md(r'''
    With your IK and your limit check together, a target behind the arm is refused with a clear
    reason (this cell only prints):
    ''')
    b.code(r'''
    for target in ([0.25, 0.10, 0.15], [-0.20, 0.05, 0.20], [0.60, 0.0, 0.10]):
        try:
            q = geometric_ik(target, D1, A1, A2, A3)
            check_limits(q, arm.qlim, ARM_NAMES)
            print(target, "->", np.round(np.degrees(q), 1), "deg: OK")
        except Exception as exc:
            print(target, "->", type(exc).__name__, exc)
    ''')
    b.md(r'''
    ## 5. One damped-least-squares step (2 + 1 points)

    The Panda has no closed-form IK here: we iterate. Given the Jacobian $J$ (6×n, `robot.jacob0(q)`)
    and the pose error $e$ (6,, `pose_error(T_target, robot.fkine(q))`), the damped-least-squares step is

    $$\Delta q = J^\top\,(J J^\top + \lambda^2 I)^{-1}\, e ,$$

    which equals $(J^\top J + \lambda^2 I)^{-1} J^\top e$. Write `dls_step(J, e, lam)` for any shape (m, n) of
    $J$ and (m,) of $e$, returning (n,). Use `np.linalg.solve`, not an explicit inverse. (Note the
    square: $\lambda$ has the units of $J$'s entries.)
    ''')
    b.answer("dls_step", r'''
    def dls_step(J, e, lam):
        """Damped-least-squares joint step J^T (J J^T + lam^2 I)^-1 e."""
        ### BEGIN SOLUTION
        J = np.asarray(J, dtype=float)
        e = np.asarray(e, dtype=float)
        return J.T @ np.linalg.solve(J @ J.T + lam ** 2 * np.eye(J.shape[0]), e)
        ### END SOLUTION
    ''')
    b.test("test_dls_step", 2, r'''
    J = np.array([[1.0, 0.0, 2.0], [0.0, 1.0, 1.0]])
    e = np.array([0.1, -0.2])
    dq = dls_step(J, e, 0.5)
    assert np.shape(dq) == (3,), f"one value per joint: expected shape (3,), got {np.shape(dq)}"
    assert np.allclose(dq, J.T @ np.linalg.solve(J @ J.T + 0.25 * np.eye(2), e)), "check the formula (lam squared)"
    assert np.shape(dls_step(robot.jacob0(robot.qr), np.ones(6), 0.1)) == (7,)
    ''', r'''
    rng = np.random.default_rng(203)
    for m, n in ((6, 7), (3, 4), (6, 6), (2, 7)):
        J, e, lam = rng.normal(size=(m, n)), rng.normal(size=m), rng.uniform(0.01, 1)
        ref = np.linalg.solve(J.T @ J + lam**2 * np.eye(n), J.T @ e)
        Jc, ec = J.copy(), e.copy()
        assert np.allclose(dls_step(J, e, lam), ref, atol=1e-10), (m, n)
        assert np.array_equal(J, Jc) and np.array_equal(e, ec), "dls_step must not modify its inputs"
        assert np.allclose(dls_step(J, e, 0.0), np.linalg.pinv(J) @ e, atol=1e-8), "lam = 0: the pseudo-inverse step"
    ''')
    b.test("test_dls_behaviour", 1, r'''
    T_goal = robot.fkine(robot.qr) @ transl(0.02, 0.01, -0.01)
    e0 = pose_error(T_goal, robot.fkine(robot.qr))
    q1 = robot.qr + dls_step(robot.jacob0(robot.qr), e0, 0.01)
    e1 = pose_error(T_goal, robot.fkine(q1))
    assert np.linalg.norm(e1) < 0.1 * np.linalg.norm(e0), "one step should cut the error of a nearby target"
    ''', r'''
    # at a singular pose (q = 0: joint axes 1, 3, 5, 7 line up) J J^T cannot be inverted; damping still gives a finite step
    Js = robot.jacob0(robot.qz)
    assert np.linalg.matrix_rank(Js) < 6
    dq = dls_step(Js, np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.1]), 0.05)
    assert np.isfinite(dq).all() and np.linalg.norm(dq) < 10
    # heavy damping: a small step along J^T e / lam^2 (gradient descent)
    J, e = robot.jacob0(robot.qr), np.random.default_rng(204).normal(size=6) * 0.01
    assert np.allclose(dls_step(J, e, 100.0), J.T @ e / 100.0**2, rtol=1e-3)
    ''')
    b.md(r'''
    Your step, iterated from the ready pose (this cell only plots):
    ''')
    b.code(r'''
    T_goal = robot.fkine(robot.qr) @ transl(0.05, -0.03, 0.02) @ make_pose(rotx(0.2))
    qk, errs = robot.qr.copy(), []
    try:
        for _ in range(12):
            e = pose_error(T_goal, robot.fkine(qk))
            errs.append(np.linalg.norm(e))
            qk = qk + dls_step(robot.jacob0(qk), e, 0.05)
        plt.figure(figsize=(5, 3)); plt.semilogy(errs, "o-"); plt.xlabel("step"); plt.ylabel("|e|"); plt.show()
    except NotImplementedError:
        print("dls_step is not written yet")
    ''')
    b.md(r'''
    ## 6. Verify an IK answer (2 + 1 points)

    A solver's "converged" is a claim about its own iterations. Before a robot moves, check the
    answer itself. Write `verify(robot, q, T, tol=1e-6)` that returns `True` exactly when

    - the position of `robot.fkine(q)` is within `tol` metres of `T`'s position, **and**
    - the rotation between them is smaller than `tol` radians (the angle of $R_T^\top R$; `pose_error`'s last
      three components are that rotation as a rotation vector), **and**
    - every joint of `q` lies inside `robot.qlim` (bounds included).

    It must work for any labkit `Chain` (the Panda and the desktop arm).
    ''')
    b.answer("verify", r'''
    def verify(robot, q, T, tol=1e-6):
        """True iff FK at q matches pose T within tol (m and rad) and q lies inside robot.qlim."""
        ### BEGIN SOLUTION
        q = np.asarray(q, dtype=float)
        e = pose_error(np.asarray(T, dtype=float), robot.fkine(q))
        lo, hi = robot.qlim
        return bool(np.linalg.norm(e[:3]) <= tol and np.linalg.norm(e[3:]) <= tol
                    and np.all(q >= lo) and np.all(q <= hi))
        ### END SOLUTION
    ''')
    b.test("test_verify", 2, r'''
    T_goal = robot.fkine(robot.qr) @ transl(0.03, 0.02, -0.02)
    res = robot.ikine(T_goal, q0=robot.qr, seed=0)
    assert res.success
    assert verify(robot, res.q, T_goal), "labkit's verified solution should pass"
    assert not verify(robot, res.q + 1e-3, T_goal), "a q that misses the pose should fail"
    ''', r'''
    for q in robot.random_q(20, seed=205):
        T = robot.fkine(q)
        assert verify(robot, q, T)
        assert not verify(robot, q, T @ transl(0, 0, 2e-6)), "2 micrometres off is more than tol = 1e-6"
        assert verify(robot, q, T @ transl(0, 0, 2e-6), tol=1e-5)
    assert verify(arm, arm.qr, arm.fkine(arm.qr)), "works for any Chain"
    assert not verify(arm, arm.qr, arm.fkine(arm.qr) @ transl(0.01, 0, 0))
    ''')
    b.test("test_verify_limits_and_orientation", 1, r'''
    q_out = robot.qr.copy()
    q_out[3] = 0.1                       # joint 4 range is [-3.0718, -0.0698]
    assert not verify(robot, q_out, robot.fkine(q_out)), "FK matches, but joint 4 is outside its range"
    ''', r'''
    # same FK, but joint 1 turned a full circle: outside [-2.9, 2.9]
    q = robot.qr.copy()
    q[0] += 2 * np.pi
    assert np.allclose(robot.fkine(q), robot.fkine(robot.qr))
    assert not verify(robot, q, robot.fkine(robot.qr)), "q wrapped by 2 pi is outside qlim"
    # right position, wrong orientation: joint 7 spins the flange about its own axis
    q7 = robot.qr.copy()
    q7[6] += 0.5
    assert np.allclose(robot.fkine(q7)[:3, 3], robot.fkine(robot.qr)[:3, 3])
    assert not verify(robot, q7, robot.fkine(robot.qr)), "the orientation must match too"
    lo, hi = robot.qlim
    q_edge = np.where(np.arange(7) == 3, hi, robot.qr)
    assert verify(robot, q_edge, robot.fkine(q_edge)), "the bounds themselves are allowed"
    ''')
    b.md(r'''
    ### See your IK in 3-D

    Your `geometric_ik`, point by point, drives the arm along a straight line in front of it (drawn in yellow).
    ''')
    b.code(r'''
    from labkit.viz import Viewer

    line = np.column_stack([np.linspace(0.26, 0.33, 30), np.linspace(-0.08, 0.08, 30), np.full(30, 0.15)])
    view = Viewer(height=320)
    try:
        view.animate(arm, np.array([geometric_ik(p, D1, A1, A2, A3) for p in line]), dt=0.1, trace=True)
    except Exception as exc:
        print("geometric_ik not ready yet:", type(exc).__name__)
        view.show(arm, arm.qr)
    view.polyline(line, name="line")
    view
    ''')
    b.md(r'''
    ## 7. Reflection (2 points, graded by hand)

    In three to five sentences: the desktop arm has at most two IK solutions for a target, the Panda
    infinitely many. Why? And give two different ways a numerical solver can report "converged" for
    an answer that `verify` rejects.
    ''')
    b.written("reflection", 2, r'''
    The desktop arm's position target fixes three numbers and the arm has three free joints (the fourth is
    tied by eq 15): the base angle is fixed by the direction of the target and the shoulder–elbow triangle
    has exactly two foldings, elbow up and elbow down (one at the boundary of reach, none beyond it). The
    Panda has seven joints for a six-number pose, so the solutions form a one-dimensional family (the
    "elbow" can swing around the shoulder–wrist line) and which one a solver returns depends on its
    start. A numerical solver can claim convergence wrongly when (1) it enforces joint limits only after
    deciding it converged (clipping moves the answer, or the answer it converged to is outside the
    limits), (2) it judges convergence by the step size or a stale/masked residual instead of the full
    pose error at the returned q, or (3) it wraps angles by 2π into a range that is then outside qlim.
    ''')
    return b

# ---------------------------------------------------------------------------------------------
# 03 parallel SCARA: tutorial
# ---------------------------------------------------------------------------------------------
DRAW_SCARA = r'''
def draw_scara(ax, s, phi, color="C0", label=None):
    """The five-bar seen from above: motors O_L, O_R, elbows A_L, A_R, and the TCP."""
    AL, AR = s.elbows(phi)
    P = s.fkine(phi)
    xs = [-s.e, AL[0], P[0], AR[0], s.e]
    ys = [0.0, AL[1], P[1], AR[1], 0.0]
    ax.plot(xs, ys, "-", color=color, lw=3, alpha=0.8, label=label)
    ax.plot([AL[0], AR[0]], [AL[1], AR[1]], "o", color=color, ms=6)
    ax.plot([-s.e, s.e], [0, 0], "ks", ms=8)
    ax.plot(*P, "*", color=color, ms=12)
    ax.set_aspect("equal")
'''


def tutorial_03():
    b = Builder("t03", graded=False)
    b.md(r'''
    # 03 — The parallel SCARA: a five-bar linkage

    **What you will learn**

    - the closed-form inverse kinematics of a five-bar (seed 002 eq 1) and why its "cos" is an arccos;
    - forward kinematics as the intersection of two circles, and how it relates to the paper's eqs 2–3;
    - the workspace: reach, motor ranges and the collision margins between the arms (seed 002 §2, Fig 3),
      re-derived because the operators were lost in the extracted text;
    - singular poses: where the Jacobian loses rank (an arm stretched or folded) or blows up (the two
      distal arms in line), and what the condition number shows as you approach them.

    **The robot** (seed 002, `002_4a2ea1cc99514bbb.txt`, Fig 2): two motors at $O_L = (-e, 0)$ and
    $O_R = (e, 0)$, $e = 22.5$ mm, turn proximal arms of length $l_1 = 75$ mm to angles $\varphi_L, \varphi_R$; distal
    arms of length $l_2 = 95$ mm join the elbows $A_L, A_R$ to the tool centre point (TCP), where an
    electromagnet picks parts. The graded lab is `solutions/lab03_parallel_scara.ipynb`.
    ''')
    b.code(join(r'''
    %matplotlib inline
    import numpy as np
    import matplotlib.pyplot as plt

    from labkit.errors import UnreachableError
    from labkit.robots import ParallelScara

    np.set_printoptions(precision=4, suppress=True)
    s = ParallelScara()
    print(s, " home TCP:", s.home, " motor ranges (rad):", s.qlim.T.tolist())
    ''', DRAW_SCARA))
    b.md(r'''
    ## 1. Inverse kinematics (seed 002 eq 1)

    Each side is a two-link arm on its own: the TCP lies at distance $r_R = |P - O_R|$ from the right
    motor, and the triangle $O_R A_R P$ has sides $l_1, l_2, r_R$. So the right motor angle is the direction
    of the TCP minus the triangle's angle at $O_R$ (law of cosines), and the left one plus its angle:

    $$\varphi_R = \operatorname{atan2}(y, x - e) - \arccos\frac{(x-e)^2 + y^2 + l_1^2 - l_2^2}{2 l_1 \sqrt{(x-e)^2 + y^2}},\qquad
    \varphi_L = \operatorname{atan2}(y, x + e) + \arccos\frac{(x+e)^2 + y^2 + l_1^2 - l_2^2}{2 l_1 \sqrt{(x+e)^2 + y^2}} .$$

    The extracted eq 1 prints "cos" in front of the fractions; the fraction is a cosine, so the angle
    is its arccos. The signs choose the elbows *outside* the TCP (branch `"out"`, the paper's robot).
    ''')
    b.code(r'''
    x, y = s.home
    l1, l2, e = s.l1, s.l2, s.e
    rR, rL = np.hypot(x - e, y), np.hypot(x + e, y)
    cR = (rR**2 + l1**2 - l2**2) / (2 * l1 * rR)
    cL = (rL**2 + l1**2 - l2**2) / (2 * l1 * rL)
    phi = np.array([np.arctan2(y, x + e) + np.arccos(cL), np.arctan2(y, x - e) - np.arccos(cR)])
    print("by hand:", phi, " labkit:", s.ikine(s.home))
    phi_cos = np.array([np.arctan2(y, x + e) + np.cos(cL), np.arctan2(y, x - e) - np.cos(cR)])
    AL, AR = s.elbows(phi_cos)
    print("with the printed 'cos' the distal arms would have to be", np.linalg.norm(AL - s.home).round(4),
          "and", np.linalg.norm(AR - s.home).round(4), "m long, not l2 =", l2)
    ''')
    b.code(r'''
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    for ax, branch in zip(axs, ("out", "in")):
        for p, c in ((s.home, "C0"), ((0.05, 0.11), "C1"), ((-0.07, 0.09), "C2")):
            try:
                ph = s.ikine(p, branch=branch, check_workspace=False)
                AL, AR = s.elbows(ph)
                ax.plot([-e, AL[0], p[0], AR[0], e], [0, AL[1], p[1], AR[1], 0], "-o", color=c, lw=2)
            except UnreachableError as exc:
                print(branch, exc)
        ax.plot([-e, e], [0, 0], "ks", ms=8); ax.set_aspect("equal")
        ax.set_title(f'branch "{branch}"' + (" (the paper's)" if branch == "out" else ""))
    plt.show()
    ''')
    b.md(r'''
    ## 2. Forward kinematics: two circles

    Given the motor angles, the elbows are known: $A_L = O_L + l_1(\cos\varphi_L, \sin\varphi_L)$,
    $A_R = O_R + l_1(\cos\varphi_R, \sin\varphi_R)$. The TCP lies on both circles of radius $l_2$ around
    them. With $d = |A_R - A_L|$ (the arms close only if $d \le 2 l_2$), the midpoint $M$ and the unit
    normal $n$ to $A_L \to A_R$ (turned +90°),

    $$P = M \pm h\,n,\qquad h = \sqrt{l_2^2 - (d/2)^2}.$$

    The `+` sign keeps the TCP on the far side of the elbows from the motors — the working mode of the
    paper's robot. Seed 002 writes the same closure as eqs 2–3 with distal-arm angles $\gamma_L, \gamma_R$:
    $x = -e + l_1\cos\varphi_L + l_2\cos\gamma_L = e + l_1\cos\varphi_R - l_2\cos\gamma_R$ and
    $y = l_1\sin\varphi_L + l_2\sin\gamma_L = l_1\sin\varphi_R + l_2\sin\gamma_R$. Reading them carefully: $\gamma_L$ is
    the left distal arm's angle from the $+x$ axis, but $\gamma_R$ is measured from the $-x$ axis (the
    right arm points back towards the middle), and the "$\varphi_P$" and "$\gamma_T, \gamma_P$" of the text
    are $\varphi_R$ and $\gamma_L, \gamma_R$ — extraction slips. Checked numerically:
    ''')
    b.code(r'''
    phi = s.ikine((0.03, 0.10))
    P = s.fkine(phi)
    AL, AR = s.elbows(phi)
    gL = np.arctan2(P[1] - AL[1], P[0] - AL[0])          # from +x
    gR = np.arctan2(P[1] - AR[1], -(P[0] - AR[0]))       # from -x
    print("x:", P[0], -e + l1 * np.cos(phi[0]) + l2 * np.cos(gL), e + l1 * np.cos(phi[1]) - l2 * np.cos(gR))
    print("y:", P[1], l1 * np.sin(phi[0]) + l2 * np.sin(gL), l1 * np.sin(phi[1]) + l2 * np.sin(gR))
    Q = s.sample_workspace(5000, seed=0)
    print("FK(IK(p)) = p over 5000 workspace points:", np.abs(s.fkine(s.ikine(Q)) - Q).max(), "m")
    ''')
    b.md(r'''
    ## 3. The workspace and its collision margins

    Seed 002 lists three kinds of limits (the operators between the symbols were lost in extraction;
    here they are re-derived from the five-bar, as in `ParallelScara.arm_angles`):

    - the motors' ranges keep the proximal arms off the body: $\varphi_L \in [0.62, 3.87]$, $\varphi_R \in [-0.73, 2.51]$ rad;
    - the two distal arms must not close onto each other: the angle between them at the TCP,
      $\pi - \gamma_L - \gamma_R \ge 0.51$ rad;
    - each distal arm must not fold onto its proximal arm: the angles at the elbows,
      $\gamma_R + \varphi_R \ge 0.37$ and $\gamma_L + \pi - \varphi_L \ge 0.37$ rad.

    Adding the constraints one at a time shows what each one removes:
    ''')
    b.code(join(r'''
    X, Y, inside = s.workspace_map(xlim=(-0.19, 0.19), ylim=(-0.06, 0.18), resolution=0.002)
    Pg = np.stack([X, Y], axis=-1).reshape(-1, 2)
    phi_g, reach = s.ikine(Pg, errors="mask", check_workspace=False)
    ph = np.where(reach[:, None], phi_g, 0.0)
    in_range = reach & ((ph >= s.qlim[0]) & (ph <= s.qlim[1])).all(axis=1)
    level = reach.astype(int) + in_range + inside.reshape(-1)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.contourf(X, Y, level.reshape(X.shape), levels=[0.5, 1.5, 2.5, 3.5], colors=["#ddd", "#9cf", "#36c"])
    ax.plot([], [], "s", color="#ddd", label="reachable (both sides)")
    ax.plot([], [], "s", color="#9cf", label="+ motor ranges")
    ax.plot([], [], "s", color="#36c", label="+ collision margins = workspace")
    draw_scara(ax, s, s.ikine(s.home), "k", "home")
    ax.set(xlabel="x (m)", ylabel="y (m)", title="parallel SCARA workspace (cf. seed 002 Fig 3)")
    ax.legend(loc="lower right", fontsize=8); plt.show()
    print(f"workspace area: {inside.sum() * 0.002**2 * 1e4:.0f} cm^2")
    '''))
    b.md(r'''
    The paper's home pose, TCP at (0, 29.3 mm), sits right on the elbow margin: both elbow angles are
    0.37008 rad against a limit of 0.37 — the home position was clearly chosen as the lowest point the
    arms allow on the centre line. Anything rounding the home position down by a few tenths of a
    millimetre leaves the workspace:
    ''')
    b.code(r'''
    print({k: round(float(v), 5) for k, v in s.arm_angles(s.ikine(s.home)).items()})
    for y in (0.0293, 0.0292, 0.0290):
        print(f"(0, {1000 * y:.1f} mm) in workspace: {s.in_workspace((0.0, y))}")
    ''')
    b.md(r'''
    ## 4. Singular poses

    Differentiating the two loop constraints $|P - A_k|^2 = l_2^2$ gives $A\,\dot P = B\,\dot\varphi$ with

    $$A = \begin{bmatrix} (P - A_L)^\top \\ (P - A_R)^\top \end{bmatrix},\qquad
    B = \operatorname{diag}\big((P - A_L)\cdot \tfrac{\partial A_L}{\partial\varphi_L},\ (P - A_R)\cdot \tfrac{\partial A_R}{\partial\varphi_R}\big),$$

    so the Jacobian is $J = A^{-1}B$ (`s.jacobian`). It fails in two ways (Gosselin & Angeles 1990):

    - **$\det B = 0$** — a proximal and a distal arm are in line (stretched or folded): the TCP is on the
      boundary of what that side can reach, and it cannot move outwards however the motors turn.
      $J$ loses rank, $\det J \to 0$.
    - **$\det A = 0$** — the two distal arms are in line: the motors no longer hold the TCP, which can move
      perpendicular to the arms with the motors locked. $\det J \to \infty$ — and the FK's two circle
      intersections merge, so the robot could snap into the other working mode.

    In both, the condition number $\kappa(J) = \sigma_\max/\sigma_\min$ blows up: a small motor step gives a
    huge TCP step in one direction (or a huge motor step is needed for a small TCP step).
    First, check `s.jacobian` against finite differences of the FK:
    ''')
    b.code(r'''
    phi0 = s.ikine((0.02, 0.09))
    h = 1e-6
    J_fd = np.column_stack([(s.fkine(phi0 + h * d) - s.fkine(phi0 - h * d)) / (2 * h) for d in np.eye(2)])
    print(s.jacobian(phi0)); print(J_fd)
    ''')
    b.code(r'''
    l1, l2, e = s.l1, s.l2, s.e
    delta = np.logspace(-1.4, -7, 40)                         # distance to the singular point (m)
    y_reach = np.sqrt((l1 + l2)**2 - (0.05 + e)**2)           # left side fully stretched at x = 0.05
    y_align = np.sqrt(l1**2 - (l2 - e)**2)                    # distal arms in line at x = 0
    paths = {"x = 0.05, up to the reach boundary (det B -> 0)": np.column_stack([np.full_like(delta, 0.05), y_reach - delta]),
             "x = 0, down to the distal arms aligned (det A -> 0)": np.column_stack([np.zeros_like(delta), y_align + delta])}
    fig, axs = plt.subplots(1, 2, figsize=(11, 3.8))
    for (label, P), c in zip(paths.items(), ("C0", "C3")):
        J = s.jacobian(s.ikine(P, check_workspace=False))
        axs[0].loglog(delta, np.linalg.cond(J), "-", color=c, label=label)
        axs[1].loglog(delta, np.abs(np.linalg.det(J)), "-", color=c, label=label)
    axs[0].set(xlabel="distance to the singular point (m)", ylabel="condition number of J")
    axs[1].set(xlabel="distance to the singular point (m)", ylabel="|det J| (m^2/rad^2)")
    for ax in axs:
        ax.invert_xaxis(); ax.legend(fontsize=7)
    plt.tight_layout(); plt.show()
    ''')
    b.md(r'''
    Over the whole workspace, the condition number is small in the middle and grows towards the outer
    boundary (reach) and towards the bottom, where the home pose sits close to the distal arms lining up
    (the distal angle at home is 2.96 rad, against π for alignment):
    ''')
    b.code(join(r'''
    X, Y, inside = s.workspace_map(xlim=(-0.19, 0.19), ylim=(-0.06, 0.18), resolution=0.002)
    kappa = np.full(X.shape, np.nan)
    kappa[inside] = np.linalg.cond(s.jacobian(s.ikine(np.stack([X[inside], Y[inside]], axis=-1))))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    m = ax.pcolormesh(X, Y, np.log10(kappa), shading="auto", cmap="viridis")
    fig.colorbar(m, label="log10 condition number")
    draw_scara(ax, s, s.ikine(s.home), "w", "home")
    ax.set(xlabel="x (m)", ylabel="y (m)", title="how well conditioned the SCARA is"); plt.show()
    ''', ))
    b.md(r'''
    ## The five-bar in 3-D

    The viewer draws the closed chain from the same `elbows` and `fkine` you used: both distal arms end at
    the TCP in every frame. Here the TCP sweeps a line across the workspace, from the home pose upwards.
    ''')
    b.code(r'''
    from labkit.viz import Viewer

    path = np.column_stack([np.zeros(41), np.linspace(s.home[1] + 0.001, 0.16, 41)])
    view = Viewer(height=360)
    view.animate(s, s.ikine(path), dt=0.1, trace=True)
    view
    ''')
    b.md(r'''
    ## Summary

    - IK (seed 002 eq 1): each side is a two-link arm, $\varphi = \operatorname{atan2} \mp \arccos(\ldots)$ — not "cos".
    - FK: intersect two circles of radius $l_2$ around the elbows, choosing the working mode; eqs 2–3 hold
      with $\gamma_R$ measured from the $-x$ axis.
    - The workspace is reach ∩ motor ranges ∩ collision margins; home sits on the 0.37 rad elbow margin.
    - $J = A^{-1}B$: $\det B \to 0$ at the reach boundary (an arm in line), $\det A \to 0$ when the distal arms
      align. Keep clear of both: the condition number tells you how close you are.
    ''')
    return b


# ---------------------------------------------------------------------------------------------
# lab 03 parallel SCARA: graded
# ---------------------------------------------------------------------------------------------
def lab_03():
    b = Builder("lab03", graded=True)
    b.md(r'''
    # Lab 03 — Parallel kinematics: the five-bar SCARA

    **Learning objectives.** After this lab you can

    1. solve the five-bar's inverse kinematics in closed form (seed 002 eq 1) and show why its "cos" is an arccos;
    2. compute its forward kinematics as the intersection of two circles, choosing the working mode;
    3. read the paper's eqs 2–3 and its collision margins correctly, and build the workspace from them;
    4. find the singular poses from the loop-closure matrices and watch the condition number near them.

    **Robot.** The parallel SCARA of seed 002 (`002_4a2ea1cc99514bbb.txt`, Fig 2): motors at $(\pm e, 0)$,
    $e$ = 22.5 mm; proximal arms $l_1$ = 75 mm at angles $\varphi_L, \varphi_R$; distal arms $l_2$ = 95 mm meeting
    at the TCP. Read `notebooks/03_parallel_scara.ipynb` first.

    **Grading.** 18 points; later questions take labkit's reference functions as input, and hidden
    checks run at grading time on other inputs and edge cases.

    | question | points |
    |---|---|
    | 1 inverse kinematics (eq 1): values, edge cases | 2 + 1 |
    | 2 the "cos" slip of eq 1 | 1 |
    | 3 forward kinematics by circle intersection: values, edge cases | 2 + 1 |
    | 4 distal-arm angles of eqs 2–3 | 2 |
    | 5 collision margins | 2 |
    | 6 the workspace | 2 |
    | 7 loop-closure matrices and the Jacobian | 2 |
    | 8 conditioning near singular poses | 1 |
    | 9 reflection | 2 |
    ''')
    b.code(join(r'''
    import numpy as np
    import matplotlib.pyplot as plt

    from labkit.errors import UnreachableError
    from labkit.robots import ParallelScara

    np.set_printoptions(precision=4, suppress=True)
    s = ParallelScara()                 # seed 002: s.l1, s.l2, s.e in metres, s.qlim (2, 2) rad
    L1, L2, E = s.l1, s.l2, s.e
    HOME = s.home                       # TCP (0, 29.3 mm)


    def wrap_close(a, b):
        """True where angles a and b agree up to a multiple of 2 pi."""
        return np.allclose(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))), 0, atol=1e-9)
    ''', RAISES_HELPER))
    b.md(r'''
    ## 1. Inverse kinematics, seed 002 eq 1 (2 + 1 points)

    Each side of the five-bar is a two-link arm: the triangle $O_R A_R P$ has sides $l_1$, $l_2$ and
    $r_R = |P - O_R|$, so (law of cosines, elbows outside the TCP as on the paper's robot)

    $$\varphi_R = \operatorname{atan2}(y, x - e) - \arccos\frac{(x-e)^2 + y^2 + l_1^2 - l_2^2}{2 l_1 \sqrt{(x-e)^2 + y^2}},\qquad
    \varphi_L = \operatorname{atan2}(y, x + e) + \arccos\frac{(x+e)^2 + y^2 + l_1^2 - l_2^2}{2 l_1 \sqrt{(x+e)^2 + y^2}} .$$

    Write `scara_ik(p, l1=L1, l2=L2, e=E)` returning `[phi_L, phi_R]`: `p` of shape (2,) gives (2,), shape
    (N, 2) gives (N, 2). Raise `UnreachableError` if the TCP is farther than $l_1 + l_2$ or nearer than
    $|l_1 - l_2|$ from either motor axis (allow `1e-12` m of round-off). Your angles may differ from
    labkit's by multiples of $2\pi$ (labkit wraps them into the motor ranges); the tests allow that.
    ''')
    b.answer("scara_ik", r'''
    def scara_ik(p, l1=L1, l2=L2, e=E):
        """Motor angles [phi_L, phi_R] putting the TCP at p (seed 002 eq 1, arccos, elbows outside)."""
        ### BEGIN SOLUTION
        p = np.asarray(p, dtype=float)
        x, y = p[..., 0], p[..., 1]
        rR, rL = np.hypot(x - e, y), np.hypot(x + e, y)
        for r in (rL, rR):
            if np.any(r > l1 + l2 + 1e-12) or np.any(r < abs(l1 - l2) - 1e-12):
                raise UnreachableError(f"TCP {p.tolist()} is out of reach: {np.round(r, 4)} m from a motor axis, "
                                       f"reach {abs(l1 - l2):.3f} to {l1 + l2:.3f} m")
        cR = np.clip((rR ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rR), -1, 1)
        cL = np.clip((rL ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rL), -1, 1)
        return np.stack([np.arctan2(y, x + e) + np.arccos(cL), np.arctan2(y, x - e) - np.arccos(cR)], axis=-1)
        ### END SOLUTION
    ''')
    b.test("test_scara_ik", 2, r'''
    phi = scara_ik(HOME)
    assert np.shape(phi) == (2,), f"expected [phi_L, phi_R], got shape {np.shape(phi)}"
    assert wrap_close(phi, s.ikine(HOME)), f"home: got {phi}, labkit {s.ikine(HOME)}"
    assert wrap_close(scara_ik([0.03, 0.10]), s.ikine([0.03, 0.10]))
    ''', r'''
    P = s.sample_workspace(300, seed=301)
    for p in P[:60]:
        phi = scara_ik(p)
        assert wrap_close(phi, s.ikine(p)), (p, phi)
        assert np.allclose(s.fkine(phi), p, atol=1e-9), "FK of your angles should return the TCP"
    # outside the workspace but reachable: eq 1 still applies
    assert wrap_close(scara_ik([0.12, 0.02]), s.ikine([0.12, 0.02], check_workspace=False))
    ''')
    b.test("test_scara_ik_edges", 1, r'''
    expect_raises(UnreachableError, scara_ik, [0.0, 0.25])
    ''', r'''
    expect_raises(UnreachableError, scara_ik, [E + 0.01, 0.0])       # 1 cm from the right motor: |l1 - l2| = 2 cm
    expect_raises(UnreachableError, scara_ik, [-0.19, 0.0])          # beyond the left arm's reach
    P = s.sample_workspace(50, seed=302)
    Phi = scara_ik(P)
    assert np.shape(Phi) == (50, 2), "a batch (N, 2) gives (N, 2) angles"
    assert wrap_close(Phi, s.ikine(P))
    expect_raises(UnreachableError, scara_ik, np.vstack([P[:3], [[0.0, 0.3]]]))
    ''')
    b.md(r'''
    ## 2. The "cos" of eq 1 (1 point)

    The extracted eq 1 reads "atan2(…) − cos(fraction)". Show numerically that this cannot be right:
    compute `phi_cos`, the angles at `HOME` with `np.cos` in place of `np.arccos` (everything else as in
    eq 1), then `distal_lengths_m`: the distances from the two elbows `s.elbows(phi_cos)` to `HOME` —
    the lengths the distal arms would need for that "solution" to close the loop (they are $l_2$ = 0.095 m
    for a real solution).
    ''')
    b.answer("cos_slip", r'''
    ### BEGIN SOLUTION
    _x, _y = HOME
    _rR, _rL = np.hypot(_x - E, _y), np.hypot(_x + E, _y)
    _cR = (_rR**2 + L1**2 - L2**2) / (2 * L1 * _rR)
    _cL = (_rL**2 + L1**2 - L2**2) / (2 * L1 * _rL)
    phi_cos = np.array([np.arctan2(_y, _x + E) + np.cos(_cL), np.arctan2(_y, _x - E) - np.cos(_cR)])
    distal_lengths_m = np.array([np.linalg.norm(A - HOME) for A in s.elbows(phi_cos)])
    ### END SOLUTION
    print("with 'cos' the distal arms would have to be", distal_lengths_m, "m long; they are", L2)
    ''')
    b.test("test_cos_slip", 1, r'''
    assert np.shape(phi_cos) == (2,) and np.shape(distal_lengths_m) == (2,)
    assert np.abs(np.asarray(distal_lengths_m) - L2).max() > 0.01, "the 'cos' version should not close the loop"
    ''', r'''
    _ref = np.array([np.arctan2(HOME[1], HOME[0] + E), np.arctan2(HOME[1], HOME[0] - E)])
    _cc = [(r**2 + L1**2 - L2**2) / (2 * L1 * r) for r in (np.hypot(HOME[0] + E, HOME[1]), np.hypot(HOME[0] - E, HOME[1]))]
    _ref = _ref + np.array([np.cos(_cc[0]), -np.cos(_cc[1])])
    assert wrap_close(phi_cos, _ref)
    assert np.allclose(distal_lengths_m, [np.linalg.norm(A - HOME) for A in s.elbows(_ref)], atol=1e-9)
    ''')
    b.md(r'''
    ## 3. Forward kinematics by circle intersection (2 + 1 points)

    The elbows are $A_L = (-e, 0) + l_1(\cos\varphi_L, \sin\varphi_L)$ and $A_R = (e, 0) + l_1(\cos\varphi_R, \sin\varphi_R)$.
    The TCP lies on both circles of radius $l_2$ around them: with $u = A_R - A_L$, $d = |u|$, the midpoint
    $M = (A_L + A_R)/2$, $h = \sqrt{l_2^2 - (d/2)^2}$ and $n = (-u_y, u_x)/d$ (u turned by +90°),

    $$P = M + h\,n$$

    — the intersection to the left of $A_L \to A_R$, on the far side from the motors (the paper's working
    mode; $M - h\,n$ is the other). Write `scara_fk(phi, l1=L1, l2=L2, e=E)`: `phi` (2,) gives the TCP (2,),
    (N, 2) gives (N, 2). Raise `UnreachableError` if the elbows are more than $2 l_2$ apart (the distal arms
    cannot meet).
    ''')
    b.answer("scara_fk", r'''
    def scara_fk(phi, l1=L1, l2=L2, e=E):
        """TCP (x, y) for motor angles [phi_L, phi_R]: intersection of the distal-arm circles, working mode."""
        ### BEGIN SOLUTION
        phi = np.asarray(phi, dtype=float)
        AL = np.stack([-e + l1 * np.cos(phi[..., 0]), l1 * np.sin(phi[..., 0])], axis=-1)
        AR = np.stack([e + l1 * np.cos(phi[..., 1]), l1 * np.sin(phi[..., 1])], axis=-1)
        u = AR - AL
        d = np.linalg.norm(u, axis=-1)
        if np.any(d > 2 * l2 + 1e-12):
            raise UnreachableError(f"the elbows are {np.round(d, 4)} m apart; the distal arms meet only up to {2 * l2} m")
        h = np.sqrt(np.maximum(l2 ** 2 - (d / 2) ** 2, 0.0))
        n = np.stack([-u[..., 1], u[..., 0]], axis=-1) / d[..., None]
        return (AL + AR) / 2 + h[..., None] * n
        ### END SOLUTION
    ''')
    b.test("test_scara_fk", 2, r'''
    P = scara_fk(s.ikine(HOME))
    assert np.shape(P) == (2,)
    assert np.allclose(P, HOME), f"FK of the home angles should be {HOME}, got {P}"
    phi = s.ikine([0.03, 0.10])
    assert np.allclose(scara_fk(phi), [0.03, 0.10])
    ''', r'''
    Phi = s.ikine(s.sample_workspace(200, seed=303))
    for phi in Phi[:60]:
        assert np.allclose(scara_fk(phi), s.fkine(phi), atol=1e-12), phi
    # any motor angles where the arms close, not only IK outputs
    rng = np.random.default_rng(304)
    R = rng.uniform(s.qlim[0], s.qlim[1], (400, 2))
    AL, AR = s.elbows(R)
    ok = np.linalg.norm(AR - AL, axis=1) < 2 * L2 - 1e-6
    for phi in R[ok][:40]:
        assert np.allclose(scara_fk(phi), s.fkine(phi), atol=1e-12), "choose the intersection left of A_L -> A_R"
    ''')
    b.test("test_scara_fk_edges", 1, r'''
    expect_raises(UnreachableError, scara_fk, [np.pi, 0.0])     # both arms pointing outwards: elbows 0.195 m apart
    ''', r'''
    Phi = s.ikine(s.sample_workspace(100, seed=305))
    Pb = scara_fk(Phi)
    assert np.shape(Pb) == (100, 2), "a batch (N, 2) gives (N, 2) positions"
    assert np.allclose(Pb, s.fkine(Phi), atol=1e-12)
    # exactly closing (elbows 2 l2 apart, h = 0): the TCP is the midpoint
    phi_c = s.ikine([0.0, np.sqrt(L1**2 - (L2 - E)**2)], check_workspace=False)
    assert np.allclose(scara_fk(phi_c), s.fkine(phi_c), atol=1e-6)
    ''')
    b.md(r'''
    ## 4. The distal-arm angles of eqs 2–3 (2 points)

    Seed 002 writes the loop closure as (eq 3, with the extraction's "$\varphi_P$" read as $\varphi_R$)

    $$x = -e + l_1\cos\varphi_L + l_2\cos\gamma_L = e + l_1\cos\varphi_R - l_2\cos\gamma_R,\qquad
    y = l_1\sin\varphi_L + l_2\sin\gamma_L = l_1\sin\varphi_R + l_2\sin\gamma_R .$$

    Work out from these equations how each $\gamma$ is measured (from which axis, in which sense), then write
    `distal_angles(phi)` returning `(gamma_L, gamma_R)` in $(-\pi, \pi]$ for motor angles `phi` (2,) — or
    (N, 2), giving two arrays (N,). Use labkit's `s.elbows(phi)` and `s.fkine(phi)` for the elbows and the TCP.
    ''')
    b.answer("distal_angles", r'''
    def distal_angles(phi):
        """(gamma_L, gamma_R) of seed 002 eqs 2-3: gamma_L from +x, gamma_R from -x (the right arm points back)."""
        ### BEGIN SOLUTION
        AL, AR = s.elbows(phi)
        P = s.fkine(phi)
        gL = np.arctan2(P[..., 1] - AL[..., 1], P[..., 0] - AL[..., 0])
        gR = np.arctan2(P[..., 1] - AR[..., 1], -(P[..., 0] - AR[..., 0]))
        return gL, gR
        ### END SOLUTION
    ''')
    b.test("test_distal_angles", 2, r'''
    phi = s.ikine(HOME)
    gL, gR = distal_angles(phi)
    x, y = HOME
    assert np.isclose(-E + L1 * np.cos(phi[0]) + L2 * np.cos(gL), x) and np.isclose(L1 * np.sin(phi[0]) + L2 * np.sin(gL), y), \
        "the left half of eq 3 does not hold"
    assert np.isclose(E + L1 * np.cos(phi[1]) - L2 * np.cos(gR), x) and np.isclose(L1 * np.sin(phi[1]) + L2 * np.sin(gR), y), \
        "the right half of eq 3 does not hold: from which axis is gamma_R measured?"
    ''', r'''
    P = s.sample_workspace(200, seed=306)
    Phi = s.ikine(P)
    for phi, p in zip(Phi[:40], P[:40]):
        gL, gR = distal_angles(phi)
        assert np.allclose([-E + L1 * np.cos(phi[0]) + L2 * np.cos(gL), L1 * np.sin(phi[0]) + L2 * np.sin(gL)], p)
        assert np.allclose([E + L1 * np.cos(phi[1]) - L2 * np.cos(gR), L1 * np.sin(phi[1]) + L2 * np.sin(gR)], p)
        assert -np.pi < gL <= np.pi and -np.pi < gR <= np.pi
    GL, GR = distal_angles(Phi)
    assert np.shape(GL) == np.shape(GR) == (200,), "a batch gives two arrays (N,)"
    assert np.allclose(E + L1 * np.cos(Phi[:, 1]) - L2 * np.cos(GR), P[:, 0])
    ''')
    b.md(r'''
    ## 5. The collision margins (2 points)

    Seed 002 lists the limits "avoiding collision of the second pair of arms (π φL φR ≥ 0.51 rad)" and
    "avoiding collision of arm l1 with l2 (ϒR + φR ≥ 0.37 rad and ϒL + π φL ≥ 0.37 rad)" — the operators were
    lost in extraction, and the first one's symbols too. Drawn out with the conventions of question 4:

    - angle between the two distal arms at the TCP: $\pi - \gamma_L - \gamma_R$ (must be ≥ 0.51 rad);
    - angle between proximal and distal arm at the right elbow: $\gamma_R + \varphi_R$ (≥ 0.37 rad);
    - at the left elbow: $\gamma_L + \pi - \varphi_L$ (≥ 0.37 rad).

    Write `margins(phi, gamma_L, gamma_R)` returning a dict with keys `"distal"`, `"elbow_L"`, `"elbow_R"`
    (the three angles, rad; `phi` (2,) or (N, 2) with matching gammas). The tests feed labkit's gammas.
    ''')
    b.answer("margins", r'''
    def margins(phi, gamma_L, gamma_R):
        """The three angles the collision margins limit (seed 002 §2, re-derived), rad."""
        ### BEGIN SOLUTION
        phi = np.asarray(phi, dtype=float)
        return {"distal": np.pi - gamma_L - gamma_R,
                "elbow_L": gamma_L + np.pi - phi[..., 0],
                "elbow_R": gamma_R + phi[..., 1]}
        ### END SOLUTION
    ''')
    b.code(r'''
    def ref_gammas(phi):
        """labkit-based (gamma_L, gamma_R), the input the margin tests use."""
        AL, AR = s.elbows(phi)
        P = s.fkine(phi)
        return (np.arctan2(P[..., 1] - AL[..., 1], P[..., 0] - AL[..., 0]),
                np.arctan2(P[..., 1] - AR[..., 1], -(P[..., 0] - AR[..., 0])))
    ''')
    b.test("test_margins", 2, r'''
    phi = s.ikine(HOME)
    m = margins(phi, *ref_gammas(phi))
    print({k: round(float(v), 5) for k, v in m.items()})
    assert set(m) == {"distal", "elbow_L", "elbow_R"}
    assert np.isclose(m["elbow_L"], 0.37008, atol=1e-5) and np.isclose(m["elbow_R"], 0.37008, atol=1e-5), \
        "at home both elbow angles sit on the 0.37 rad margin"
    assert np.isclose(m["distal"], 2.95900, atol=1e-5)
    ''', r'''
    Phi = s.ikine(s.sample_workspace(500, seed=307))
    m = margins(Phi, *ref_gammas(Phi))
    ref = s.arm_angles(Phi)
    for k in ("distal", "elbow_L", "elbow_R"):
        assert np.allclose(m[k], ref[k], atol=1e-9), k
    ''')
    b.md(r'''
    The home pose clears the elbow margin by less than a ten-thousandth of a radian:
    ''')
    b.code(r'''
    print(f"home: elbow angle - 0.37 rad = {s.arm_angles(s.ikine(HOME))['elbow_L'] - 0.37:.2e} rad")
    ''')
    b.md(r'''
    ## 6. The workspace (2 points)

    A TCP position `p` is in the workspace when **all** of these hold:

    1. both motors reach it (IK succeeds);
    2. both angles lie inside the motor ranges `s.qlim` (shape (2, 2): row 0 low, row 1 high; columns L, R);
    3. the three margins hold: distal ≥ `s.min_distal_angle` (0.51), both elbows ≥ `s.min_elbow_angle` (0.37);
    4. the robot is in its working mode: the TCP lies to the left of $A_L \to A_R$, i.e. the cross product
       $(A_R - A_L) \times (p - A_L) > 0$;
    5. the TCP is in front of the motor axes, $y > $ `s.min_y` (0 m): behind them is the robot's body.
       (Without this, conditions 1–4 admit a small island below the axis line, around (0, −0.035) m.)

    Write `in_workspace(p)` for `p` of shape (N, 2), returning a boolean array (N,). So that this answer does not
    depend on the earlier ones, use labkit: `phi, ok = s.ikine(p, errors="mask", check_workspace=False)`
    gives the angles already wrapped into the motor ranges where possible (NaN where unreachable), and
    `s.arm_angles(phi)` the three margin angles. Replace NaN angles (e.g. by 0) before using them.
    ''')
    b.answer("in_workspace", r'''
    def in_workspace(p):
        """Boolean (N,): reachable, inside the motor ranges, clear of the collision margins, in the working mode."""
        ### BEGIN SOLUTION
        p = np.asarray(p, dtype=float)
        phi, ok = s.ikine(p, errors="mask", check_workspace=False)
        phi = np.where(ok[..., None], phi, 0.0)
        ok = ok & np.all((phi >= s.qlim[0]) & (phi <= s.qlim[1]), axis=-1)
        ang = s.arm_angles(phi)
        ok &= (ang["distal"] >= s.min_distal_angle) & (ang["elbow_L"] >= s.min_elbow_angle) \
            & (ang["elbow_R"] >= s.min_elbow_angle)
        AL, AR = s.elbows(phi)
        u, v = AR - AL, p - AL
        return ok & (u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0] > 0) & (p[..., 1] > s.min_y)
        ### END SOLUTION
    ''')
    b.test("test_in_workspace", 2, r'''
    pts = np.array([HOME, [0.0, 0.10], [0.0, 0.17], [0.16, 0.0], [0.0, 0.025], [0.10, -0.03]])
    got = np.asarray(in_workspace(pts))
    assert got.shape == (6,) and got.dtype == bool, f"expected 6 booleans, got {got!r}"
    assert got[0] and got[1], "home and (0, 0.10) are in the workspace"
    assert np.array_equal(got, s.in_workspace(pts)), f"got {got}, labkit {s.in_workspace(pts)}"
    ''', r'''
    rng = np.random.default_rng(308)
    P = np.column_stack([rng.uniform(-0.18, 0.18, 5000), rng.uniform(-0.06, 0.18, 5000)])
    mine, ref = np.asarray(in_workspace(P)), s.in_workspace(P)
    assert (mine != ref).sum() <= 5, f"{(mine != ref).sum()} of 5000 random points disagree with labkit"
    # points that pass reach, ranges and margins but put the TCP on the motors' side of the elbows
    phi, ok = s.ikine(P, errors="mask", check_workspace=False)
    phi = np.where(ok[:, None], phi, 0.0)
    ang = s.arm_angles(phi)
    pre = ok & np.all((phi >= s.qlim[0]) & (phi <= s.qlim[1]), axis=1) & (ang["distal"] >= 0.51) \
        & (ang["elbow_L"] >= 0.37) & (ang["elbow_R"] >= 0.37)
    AL, AR = s.elbows(phi)
    wrong_mode = pre & ((AR - AL)[:, 0] * (P - AL)[:, 1] - (AR - AL)[:, 1] * (P - AL)[:, 0] <= 0)
    assert wrong_mode.sum() >= 3
    assert not np.asarray(in_workspace(P[wrong_mode])).any(), "check the working mode (condition 4)"
    ''')
    b.md(r'''
    Your workspace map (it should look like the tutorial's and seed 002 Fig 3):
    ''')
    b.code(r'''
    xs, ys = np.arange(-0.19, 0.19, 0.003), np.arange(-0.06, 0.18, 0.003)
    X, Y = np.meshgrid(xs, ys)
    try:
        W = np.asarray(in_workspace(np.column_stack([X.ravel(), Y.ravel()]))).reshape(X.shape)
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.contourf(X, Y, W.astype(float), levels=[0.5, 1.5], colors=["#36c"])
        ax.plot([-E, E], [0, 0], "ks"); ax.plot(*HOME, "k*", ms=10)
        ax.set_aspect("equal"); ax.set(xlabel="x (m)", ylabel="y (m)", title=f"workspace, {W.sum() * 9e-6 * 1e4:.0f} cm^2")
        plt.show()
    except NotImplementedError:
        print("in_workspace is not written yet")
    ''')
    b.md(r'''
    ## 7. Loop-closure matrices and the Jacobian (2 points)

    Differentiate the two closure constraints $|P - A_L|^2 = l_2^2$ and $|P - A_R|^2 = l_2^2$ in time:
    $(P - A_k)\cdot\dot P = (P - A_k)\cdot\dot A_k$ with $\dot A_k = l_1(-\sin\varphi_k, \cos\varphi_k)\,\dot\varphi_k$. Stacked,
    $A\,\dot P = B\,\dot\varphi$ with

    $$A = \begin{bmatrix} (P - A_L)^\top \\ (P - A_R)^\top \end{bmatrix},\qquad
    B = \begin{bmatrix} (P - A_L)\cdot l_1(-\sin\varphi_L, \cos\varphi_L) & 0 \\ 0 & (P - A_R)\cdot l_1(-\sin\varphi_R, \cos\varphi_R)\end{bmatrix},$$

    so $J = A^{-1}B$ wherever $A$ is invertible. Write `loop_matrices(phi)` returning `(A, B)`, both (2, 2),
    for one `phi` (2,). Use `s.elbows(phi)` and `s.fkine(phi)`.
    ''')
    b.answer("loop_matrices", r'''
    def loop_matrices(phi):
        """(A, B) of the differentiated loop closure A dP = B dphi, each (2, 2)."""
        ### BEGIN SOLUTION
        phi = np.asarray(phi, dtype=float)
        AL, AR = s.elbows(phi)
        P = s.fkine(phi)
        uL, uR = P - AL, P - AR
        dAL = L1 * np.array([-np.sin(phi[0]), np.cos(phi[0])])
        dAR = L1 * np.array([-np.sin(phi[1]), np.cos(phi[1])])
        return np.array([uL, uR]), np.diag([uL @ dAL, uR @ dAR])
        ### END SOLUTION
    ''')
    b.test("test_loop_matrices", 2, r'''
    phi = s.ikine([0.02, 0.09])
    A, B = loop_matrices(phi)
    assert np.shape(A) == (2, 2) and np.shape(B) == (2, 2)
    assert np.allclose(np.linalg.solve(A, B), s.jacobian(phi)), "A^-1 B should be the Jacobian"
    ''', r'''
    for phi in s.ikine(s.sample_workspace(100, seed=309))[:40]:
        A, B = loop_matrices(phi)
        assert np.allclose(np.linalg.solve(A, B), s.jacobian(phi), atol=1e-10)
        assert np.allclose(B, np.diag(np.diag(B))), "B is diagonal: each motor moves only its own elbow"
    # distal arms in line (x = 0, y = sqrt(l1^2 - (l2 - e)^2)): A is singular
    A, _ = loop_matrices(s.ikine([0.0, np.sqrt(L1**2 - (L2 - E)**2) + 1e-9], check_workspace=False))
    assert abs(np.linalg.det(A)) < 1e-6
    # left arm stretched (TCP at l1 + l2 from the left motor): B is singular
    _, B = loop_matrices(s.ikine([0.05, np.sqrt((L1 + L2)**2 - (0.05 + E)**2) - 1e-12], check_workspace=False))
    assert abs(np.linalg.det(B)) < 1e-6
    ''')
    b.md(r'''
    ## 8. Conditioning near singular poses (1 point)

    `PATH_REACH` walks the TCP (at x = 0.05 m) up to the point where the left arm is fully stretched;
    `PATH_ALIGN` walks it (at x = 0) down to the point where the two distal arms line up. `DELTA` is the
    distance left to the singular point. Using labkit (`s.ikine(..., check_workspace=False)` and
    `s.jacobian`), set `cond_reach` and `cond_align` to the condition numbers of the Jacobian along each path
    (arrays of the paths' length; `np.linalg.cond` takes a batch of matrices).
    ''')
    b.code(r'''
    DELTA = np.logspace(-1.4, -7, 30)
    PATH_REACH = np.column_stack([np.full_like(DELTA, 0.05), np.sqrt((L1 + L2)**2 - (0.05 + E)**2) - DELTA])
    PATH_ALIGN = np.column_stack([np.zeros_like(DELTA), np.sqrt(L1**2 - (L2 - E)**2) + DELTA])
    ''')
    b.answer("conditioning", r'''
    ### BEGIN SOLUTION
    cond_reach = np.linalg.cond(s.jacobian(s.ikine(PATH_REACH, check_workspace=False)))
    cond_align = np.linalg.cond(s.jacobian(s.ikine(PATH_ALIGN, check_workspace=False)))
    ### END SOLUTION
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.loglog(DELTA, cond_reach, label="to the reach boundary (det B -> 0)")
    ax.loglog(DELTA, cond_align, label="to the distal arms aligned (det A -> 0)")
    ax.invert_xaxis(); ax.set(xlabel="distance to the singular point (m)", ylabel="cond(J)"); ax.legend(fontsize=8)
    plt.show()
    ''')
    b.test("test_conditioning", 1, r'''
    assert np.shape(cond_reach) == np.shape(cond_align) == (30,)
    assert cond_reach[-1] > 10 * cond_reach[0] and cond_align[-1] > 10 * cond_align[0], "both should blow up"
    ''', r'''
    _ref_r = np.linalg.cond(s.jacobian(s.ikine(PATH_REACH, check_workspace=False)))
    _ref_a = np.linalg.cond(s.jacobian(s.ikine(PATH_ALIGN, check_workspace=False)))
    assert np.allclose(cond_reach, _ref_r, rtol=1e-6) and np.allclose(cond_align, _ref_a, rtol=1e-6)
    ''')
    b.md(r'''
    ### See your IK drive the five-bar

    The TCP follows a small circle; the angles come from your `scara_ik`, the drawing from labkit's model.
    ''')
    b.code(r'''
    from labkit.viz import Viewer

    t_ = np.linspace(0, 2 * np.pi, 40)
    circle = np.column_stack([0.03 * np.cos(t_), 0.11 + 0.03 * np.sin(t_)])
    view = Viewer(height=320)
    try:
        view.animate(s, scara_ik(circle), dt=0.1, trace=True)
    except Exception as exc:
        print("scara_ik not ready yet:", type(exc).__name__)
        view.show(s, s.ikine(s.home))
    view
    ''')
    b.md(r'''
    ## 9. Reflection (2 points, graded by hand)

    In three to five sentences: what does the robot *do* physically at each of the two kinds of singular
    pose of question 8 (think of the motors held still, and of the motors turning)? Why do you think the
    paper keeps the distal arms at least 0.51 rad apart, and what does it mean for a pick-and-place task
    that the home pose sits where it does?
    ''')
    b.written("reflection", 2, r'''
    At the reach boundary (det B = 0) one side's proximal and distal arms are in line: the TCP cannot
    move outward along that arm whatever the motors do, so the Jacobian loses rank — the robot loses a
    direction of motion and needs ever larger motor rates to move near it. When the distal arms are in line
    (det A = 0) the motors no longer constrain the TCP perpendicular to the arms: with the motors held still
    the TCP can wobble (stiffness drops to zero, position error from backlash is amplified enormously) and
    it can flip into the other working mode, after which the FK no longer describes the robot. The 0.51 rad
    margin keeps the distal arms away from lining up (and from hitting each other), with some margin for the
    cheap 28BYJ-48 gearing's backlash. Home sits on the elbow margin and close to the aligned pose (distal
    angle 2.96 rad vs π), so it is a poorly conditioned pose: fine as a parking position, but picks should be
    done higher up in the middle of the workspace, where the condition number is near 1.
    ''')
    return b

#: notebook path (relative to the repository root) -> builder
LABS = {
    "notebooks/01_frames_and_dh.ipynb": tutorial_01,
    "solutions/lab01_frames_dh.ipynb": lab_01,
    "notebooks/02_inverse_kinematics.ipynb": tutorial_02,
    "solutions/lab02_inverse_kinematics.ipynb": lab_02,
    "notebooks/03_parallel_scara.ipynb": tutorial_03,
    "solutions/lab03_parallel_scara.ipynb": lab_03,
}


def build_all():
    """{relative path: notebook} for the six notebooks."""
    return {path: fn().notebook() for path, fn in LABS.items()}


def _dumps(nb):
    text = nbformat.writes(nb, version=4)
    return text if text.endswith("\n") else text + "\n"


def write_or_check(labs, argv, script):
    """The generators' command line: write ``{relative path: function}`` (returning a Builder or a
    notebook) into the
    repository (or into the folder ``argv[0]``), or with ``--check`` exit 1 naming every
    committed notebook that differs from what the builder writes."""
    built = {path: fn() for path, fn in labs.items()}  # a Builder, or a finished notebook
    out = {path: _dumps(b.notebook() if hasattr(b, "notebook") else b) for path, b in built.items()}
    if argv and argv[0] == "--check":
        stale = [p for p, text in out.items()
                 if not (ROOT / p).exists() or (ROOT / p).read_text(encoding="utf-8") != text]
        for p in stale:
            print(f"out of date: {p} (run python tools/{script})")
        return 1 if stale else 0
    base = Path(argv[0]) if argv else ROOT
    for p, text in out.items():
        dest = base / p
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_text(text, encoding="utf-8")
        print(f"wrote {dest}")
    return 0


def main(argv):
    return write_or_check(LABS, argv, "make_labs.py")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
